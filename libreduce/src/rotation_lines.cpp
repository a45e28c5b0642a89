#include "damprig/reduce/rotation_lines.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <numbers>

#include "damprig/core/error.hpp"

namespace damprig::reduce {
namespace {

// Calls visit(k, j, cos, sin) for every sample k and line j. The phase is advanced by a complex
// rotation per sample (no sin/cos per sample) and set exactly every kExactEvery samples, so
// rounding cannot accumulate beyond ~1e-13.
template <typename Visit>
void for_each_line_phase(std::size_t n,
                         double fs,
                         std::span<const double> frequency_hz,
                         Visit&& visit) {
  constexpr std::size_t kExactEvery = 1024;
  for (std::size_t j = 0; j < frequency_hz.size(); ++j) {
    const double w = 2.0 * std::numbers::pi * frequency_hz[j] / fs;
    const std::complex<double> step{std::cos(w), std::sin(w)};
    std::complex<double> z;
    for (std::size_t k = 0; k < n; ++k) {
      if (k % kExactEvery == 0)
        z = {std::cos(w * static_cast<double>(k)), std::sin(w * static_cast<double>(k))};
      visit(k, j, z.real(), z.imag());
      z *= step;
    }
  }
}

}  // namespace

std::vector<double> rotation_orders_hz(double rotation_speed_rev_s, int orders, double max_hz) {
  std::vector<double> lines;
  if (rotation_speed_rev_s <= 0.0) return lines;
  for (int n = 1; n <= orders; ++n) {
    const double f = n * rotation_speed_rev_s;
    if (f < max_hz) lines.push_back(f);
  }
  return lines;
}

LineFit fit_lines(std::span<const double> x,
                  double sample_rate_hz,
                  std::span<const double> frequency_hz) {
  DAMPRIG_CHECK(sample_rate_hz > 0.0, "sample rate ", sample_rate_hz, " Hz must be positive");
  const auto n = static_cast<Eigen::Index>(x.size());
  const auto lines = static_cast<Eigen::Index>(frequency_hz.size());
  DAMPRIG_CHECK(n > 2 * lines + 1, "record of ", n, " samples too short for ", lines, " lines");
  Eigen::MatrixXd design(n, 1 + 2 * lines);
  design.col(0).setOnes();
  for_each_line_phase(
      x.size(),
      sample_rate_hz,
      frequency_hz,
      [&](std::size_t k, std::size_t j, double c, double s) {
        design(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(1 + 2 * j)) = c;
        design(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(2 + 2 * j)) = s;
      });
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
  if (remove_offset) {
    for (double& v : out) v -= lines.offset;
  }
  for_each_line_phase(out.size(),
                      sample_rate_hz,
                      lines.frequency_hz,
                      [&](std::size_t k, std::size_t j, double c, double s) {
                        out[k] -= lines.cosine[j] * c + lines.sine[j] * s;
                      });
  return out;
}

}  // namespace damprig::reduce
