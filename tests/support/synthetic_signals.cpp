#include "support/synthetic_signals.hpp"

#include <cmath>
#include <numbers>
#include <random>

namespace damprig::testing {

std::vector<double> time_base(double sample_rate_hz, std::size_t n) {
  std::vector<double> t(n);
  for (std::size_t k = 0; k < n; ++k) t[k] = static_cast<double>(k) / sample_rate_hz;
  return t;
}

std::vector<double> tone(double sample_rate_hz, std::size_t n, double frequency_hz, double amplitude,
                         double phase_rad) {
  std::vector<double> x(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / sample_rate_hz;
    x[k] = amplitude * std::cos(2.0 * std::numbers::pi * frequency_hz * t + phase_rad);
  }
  return x;
}

std::vector<double> sdof_release(double sample_rate_hz, std::size_t n, double natural_frequency_hz,
                                 double damping_ratio, double x0) {
  const double wn = 2.0 * std::numbers::pi * natural_frequency_hz;
  const double wd = wn * std::sqrt(1.0 - damping_ratio * damping_ratio);
  const double sigma = damping_ratio * wn;
  std::vector<double> x(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / sample_rate_hz;
    x[k] = x0 * std::exp(-sigma * t) * (std::cos(wd * t) + sigma / wd * std::sin(wd * t));
  }
  return x;
}

std::vector<double> integrate_oscillator(double sample_rate_hz, std::size_t n, double x0, double v0,
                                         const std::function<double(double, double)>& acceleration,
                                         int substeps) {
  std::vector<double> out(n);
  const double h = 1.0 / (sample_rate_hz * substeps);
  double x = x0, v = v0;
  for (std::size_t k = 0; k < n; ++k) {
    out[k] = x;
    for (int s = 0; s < substeps; ++s) {
      const double k1x = v, k1v = acceleration(x, v);
      const double k2x = v + 0.5 * h * k1v, k2v = acceleration(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
      const double k3x = v + 0.5 * h * k2v, k3v = acceleration(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
      const double k4x = v + h * k3v, k4v = acceleration(x + h * k3x, v + h * k3v);
      x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
      v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    }
  }
  return out;
}

void add_white_noise(std::vector<double>& x, double std_dev, std::uint64_t seed) {
  std::mt19937_64 generator(seed);
  std::normal_distribution<double> normal(0.0, std_dev);
  for (double& v : x) v += normal(generator);
}

double relative_error(double a, double b) { return std::abs(a - b) / std::abs(b); }

}  // namespace damprig::testing
