#include "damprig/reduce/rotation_lines.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <numbers>

#include "damprig/reduce/error.hpp"

namespace damprig::reduce {

std::vector<double> rotation_orders_hz(double rotation_speed_rev_s, int orders, double max_hz) {
  std::vector<double> lines;
  if (rotation_speed_rev_s <= 0.0) return lines;
  for (int n = 1; n <= orders; ++n) {
    const double f = n * rotation_speed_rev_s;
    if (f < max_hz) lines.push_back(f);
  }
  return lines;
}

LineFit fit_lines(std::span<const double> x, double sample_rate_hz, std::span<const double> frequency_hz) {
  DAMPRIG_CHECK(sample_rate_hz > 0.0, "sample rate ", sample_rate_hz, " Hz must be positive");
  const auto n = static_cast<Eigen::Index>(x.size());
  const auto lines = static_cast<Eigen::Index>(frequency_hz.size());
  DAMPRIG_CHECK(n > 2 * lines + 1, "record of ", n, " samples too short for ", lines, " lines");
  Eigen::MatrixXd design(n, 1 + 2 * lines);
  for (Eigen::Index k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / sample_rate_hz;
    design(k, 0) = 1.0;
    for (Eigen::Index j = 0; j < lines; ++j) {
      const double phase = 2.0 * std::numbers::pi * frequency_hz[static_cast<std::size_t>(j)] * t;
      design(k, 1 + 2 * j) = std::cos(phase);
      design(k, 2 + 2 * j) = std::sin(phase);
    }
  }
  const Eigen::Map<const Eigen::VectorXd> y(x.data(), n);
  const Eigen::VectorXd coefficients = design.colPivHouseholderQr().solve(y);
  LineFit fit;
  fit.frequency_hz.assign(frequency_hz.begin(), frequency_hz.end());
  fit.offset = coefficients(0);
  for (Eigen::Index j = 0; j < lines; ++j) {
    fit.cosine.push_back(coefficients(1 + 2 * j));
    fit.sine.push_back(coefficients(2 + 2 * j));
  }
  return fit;
}

std::vector<double> subtract_lines(std::span<const double> x,
                                   double sample_rate_hz,
                                   const LineFit& lines,
                                   bool remove_offset) {
  std::vector<double> out(x.begin(), x.end());
  for (std::size_t k = 0; k < out.size(); ++k) {
    const double t = static_cast<double>(k) / sample_rate_hz;
    double value = remove_offset ? lines.offset : 0.0;
    for (std::size_t j = 0; j < lines.frequency_hz.size(); ++j) {
      const double phase = 2.0 * std::numbers::pi * lines.frequency_hz[j] * t;
      value += lines.cosine[j] * std::cos(phase) + lines.sine[j] * std::sin(phase);
    }
    out[k] -= value;
  }
  return out;
}

}  // namespace damprig::reduce
