#include "damprig/rig/strain_calibration.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "damprig/core/error.hpp"
#include "damprig/reduce/signal_table.hpp"
#include "damprig/reduce/unit_scale.hpp"

namespace damprig::rig {
namespace {

using damprig::detail::message;

// Voltage of a branch at displacement y by linear interpolation; NaN outside it.
double branch_voltage(const std::vector<std::pair<double, double>>& branch, double y) {
  for (std::size_t i = 1; i < branch.size(); ++i) {
    const auto [y0, v0] = branch[i - 1];
    const auto [y1, v1] = branch[i];
    if ((y - y0) * (y - y1) <= 0.0 && y1 != y0) return v0 + (v1 - v0) * (y - y0) / (y1 - y0);
  }
  return std::nan("");
}

// The fit of points whose largest displacement and voltage are of order one
// (fit_static_calibration below).
StaticCalibration fit_unit_points(std::span<const double> y, std::span<const double> v) {
  const auto n = static_cast<Eigen::Index>(y.size());
  const auto [v_min, v_max] = std::minmax_element(v.begin(), v.end());

  Eigen::MatrixXd design(n, 2);
  Eigen::VectorXd target(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    design(i, 0) = v[static_cast<std::size_t>(i)];
    design(i, 1) = 1.0;
    target(i) = y[static_cast<std::size_t>(i)];
  }
  const Eigen::Vector2d line = design.colPivHouseholderQr().solve(target);
  const Eigen::VectorXd residual = target - design * line;
  StaticCalibration c;
  c.points = static_cast<std::size_t>(n);
  c.gain_m_per_v = line(0);
  c.offset_m = line(1);
  const double dof = static_cast<double>(n - 2);
  const double variance = dof > 0 ? residual.squaredNorm() / dof : 0.0;
  const Eigen::Matrix2d covariance = variance * (design.transpose() * design).inverse();
  c.gain_standard_error_m_per_v = std::sqrt(covariance(0, 0));
  c.offset_standard_error_m = std::sqrt(covariance(1, 1));
  c.residual_std_m = std::sqrt(variance);
  const double mean = target.mean();
  const double total = (target.array() - mean).square().sum();
  c.r_squared = total > 0.0 ? 1.0 - residual.squaredNorm() / total : 1.0;

  // Quadratic term at full scale.
  if (n >= 4) {
    Eigen::MatrixXd quadratic(n, 3);
    quadratic << design.col(0).array().square().matrix(), design;
    const Eigen::Vector3d q = quadratic.colPivHouseholderQr().solve(target);
    const double span_v = *v_max - *v_min;
    const double span_y = std::abs(c.gain_m_per_v) * span_v;
    c.nonlinearity_fraction = span_y > 0.0 ? std::abs(q(0)) * span_v * span_v / 4.0 / span_y : 0.0;
    c.nonlinear = c.nonlinearity_fraction > 0.01;
    if (c.nonlinear) {
      c.warnings.push_back(message("the response is not linear: the quadratic term is ",
                                   100.0 * c.nonlinearity_fraction,
                                   " % of full scale"));
    }
  }

  // Loading runs up to the largest displacement, unloading from there back (the usual 0 -> max -> 0
  // sequence); the turning point belongs to both branches.
  const auto turn = static_cast<std::size_t>(std::max_element(y.begin(), y.end()) - y.begin());
  std::vector<std::pair<double, double>> loading, unloading;
  for (std::size_t i = 0; i < y.size(); ++i) {
    if (i <= turn) loading.push_back({y[i], v[i]});
    if (i >= turn && turn + 1 < y.size()) unloading.push_back({y[i], v[i]});
  }
  if (!unloading.empty()) {
    double worst = 0.0;
    for (const auto& [yi, vi] : unloading) {
      const double other = branch_voltage(loading, yi);
      if (std::isfinite(other)) worst = std::max(worst, std::abs(vi - other));
    }
    c.hysteresis_fraction = worst / (*v_max - *v_min);
    if (c.hysteresis_fraction > 0.02) {
      c.warnings.push_back(message(
          "loading/unloading hysteresis of ", 100.0 * c.hysteresis_fraction, " % of full scale"));
    }
  }
  if (c.r_squared < 0.999) c.warnings.push_back(message("R^2 = ", c.r_squared, " is below 0.999"));
  return c;
}

}  // namespace

StaticCalibration fit_static_calibration(std::span<const double> y,
                                         std::span<const double> v,
                                         const std::string& source) {
  DAMPRIG_CHECK(y.size() == v.size(), "columns of ", y.size(), " and ", v.size(), " points");
  const auto n = static_cast<Eigen::Index>(y.size());
  if (n < 3) throw Error(message(source, ": ", n, " calibration points; at least 3 are needed"));
  const auto [v_min, v_max] = std::minmax_element(v.begin(), v.end());
  if (*v_max - *v_min <= 0.0) throw Error(message(source, ": the bridge voltage does not change"));
  const auto [y_min, y_max] = std::minmax_element(y.begin(), y.end());
  if (*y_max - *y_min <= 0.0) {
    throw Error(message(source,
                        ": the tip displacement does not change (",
                        *y_min,
                        " m at every point): no gain to fit"));
  }
  // The least squares square the columns: points in units far from one (1e300 m, 1e-300 V) gave
  // NaN gains. They are fitted scaled by powers of two (exact) and the results scaled back.
  const int ey = reduce::unit_exponent(y), ev = reduce::unit_exponent(v);
  StaticCalibration c = fit_unit_points(reduce::scaled_by_power_of_two(y, -ey),
                                        reduce::scaled_by_power_of_two(v, -ev));
  c.gain_m_per_v = std::ldexp(c.gain_m_per_v, ey - ev);
  c.gain_standard_error_m_per_v = std::ldexp(c.gain_standard_error_m_per_v, ey - ev);
  c.offset_m = std::ldexp(c.offset_m, ey);
  c.offset_standard_error_m = std::ldexp(c.offset_standard_error_m, ey);
  c.residual_std_m = std::ldexp(c.residual_std_m, ey);
  if (!std::isfinite(c.gain_m_per_v) || !std::isfinite(c.offset_m) || c.gain_m_per_v == 0.0) {
    throw Error(message(source,
                        ": the gain ",
                        c.gain_m_per_v,
                        " m/V and offset ",
                        c.offset_m,
                        " m are outside the range of a double: check the columns' units (m, V)"));
  }
  return c;
}

StaticCalibration calibrate_from_file(const std::filesystem::path& csv) {
  const auto table = reduce::read_signal_table(csv);
  const auto column = [&](const std::string& name) -> const std::vector<double>& {
    const auto found = std::find(table.column_names.begin(), table.column_names.end(), name);
    if (found == table.column_names.end()) {
      throw Error(message(csv.string(),
                          ": no column '",
                          name,
                          "' (a calibration file has columns "
                          "tip_displacement_m,bridge_voltage_v)"));
    }
    return table.columns[static_cast<std::size_t>(found - table.column_names.begin())];
  };
  return fit_static_calibration(
      column("tip_displacement_m"), column("bridge_voltage_v"), csv.string());
}

StaticCalibration read_calibration_json(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw Error(message(path.string(), ": cannot open the calibration file"));
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw Error(message(path.string(), ": not valid JSON (", e.what(), ")"));
  }
  StaticCalibration c;
  for (const char* key : {"gain_m_per_v", "offset_m"}) {
    if (!j.contains(key) || !j[key].is_number()) {
      throw Error(message(path.string(), ": key '", key, "' is missing or not a number"));
    }
  }
  c.gain_m_per_v = j["gain_m_per_v"];
  c.offset_m = j["offset_m"];
  c.r_squared = j.value("r_squared", 0.0);
  if (!(c.gain_m_per_v != 0.0 && std::isfinite(c.gain_m_per_v))) {
    throw Error(message(path.string(), ": gain_m_per_v = ", c.gain_m_per_v, " m/V is not usable"));
  }
  return c;
}

StaticCalibration load_calibration(const std::filesystem::path& path) {
  return path.extension() == ".json" ? read_calibration_json(path) : calibrate_from_file(path);
}

}  // namespace damprig::rig
