#include "damprig/reduce/freevib.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "damprig/core/error.hpp"
#include "damprig/reduce/zero_phase_filter.hpp"

namespace damprig::reduce {
namespace {

// Central differences (one-sided at the ends) of a uniformly sampled curve.
std::vector<double> derivative(std::span<const double> y, double dt) {
  const std::size_t n = y.size();
  std::vector<double> d(n, 0.0);
  if (n < 2) return d;
  d[0] = (y[1] - y[0]) / dt;
  d[n - 1] = (y[n - 1] - y[n - 2]) / dt;
  for (std::size_t k = 1; k + 1 < n; ++k) d[k] = (y[k + 1] - y[k - 1]) / (2.0 * dt);
  return d;
}

}  // namespace

FreevibCurves freevib(std::span<const double> amplitude,
                      std::span<const double> frequency_hz,
                      double sample_rate_hz,
                      const FreevibOptions& options) {
  DAMPRIG_CHECK(amplitude.size() == frequency_hz.size(),
                "amplitude and frequency curves of ",
                amplitude.size(),
                " and ",
                frequency_hz.size(),
                " samples");
  DAMPRIG_CHECK(sample_rate_hz > 0.0, "sample rate ", sample_rate_hz, " Hz must be positive");
  const std::size_t n = amplitude.size();
  FreevibCurves out;
  if (n < 3) return out;

  double cutoff = options.smoothing_cutoff_hz;
  if (cutoff <= 0.0) {
    std::vector<double> f(frequency_hz.begin(), frequency_hz.end());
    auto middle = f.begin() + static_cast<std::ptrdiff_t>(n / 2);
    std::nth_element(f.begin(), middle, f.end());
    cutoff = 0.25 * std::abs(*middle);
  }
  cutoff = std::clamp(cutoff, 1e-6 * sample_rate_hz, 0.45 * sample_rate_hz);

  const double tiny = 1e-300;
  std::vector<double> log_amplitude(n), omega(n);
  for (std::size_t k = 0; k < n; ++k) {
    log_amplitude[k] = std::log(std::max(amplitude[k], tiny));
    omega[k] = 2.0 * std::numbers::pi * frequency_hz[k];
  }
  log_amplitude = zero_phase_lowpass(log_amplitude, cutoff, sample_rate_hz);
  omega = zero_phase_lowpass(omega, cutoff, sample_rate_hz);

  const double dt = 1.0 / sample_rate_hz;
  const auto l1 = derivative(log_amplitude, dt);
  const auto l2 = derivative(l1, dt);
  const auto w1 = derivative(omega, dt);

  out.natural_frequency_hz.resize(n);
  out.damping_1_s.resize(n);
  out.damping_ratio.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double w = omega[k];
    const double h = -l1[k] - w1[k] / (2.0 * w);
    const double w0_squared = w * w - l2[k] + l1[k] * l1[k] + l1[k] * w1[k] / w;
    const double w0 = std::sqrt(std::max(w0_squared, 0.0));
    out.natural_frequency_hz[k] = w0 / (2.0 * std::numbers::pi);
    out.damping_1_s[k] = h;
    out.damping_ratio[k] = w0 > 0.0 ? h / w0 : 0.0;
  }
  return out;
}

}  // namespace damprig::reduce
