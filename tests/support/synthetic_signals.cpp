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

std::vector<double> tone(
    double sample_rate_hz, std::size_t n, double frequency_hz, double amplitude, double phase_rad) {
  std::vector<double> x(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / sample_rate_hz;
    x[k] = amplitude * std::cos(2.0 * std::numbers::pi * frequency_hz * t + phase_rad);
  }
  return x;
}

std::vector<double> sdof_release(double sample_rate_hz,
                                 std::size_t n,
                                 double natural_frequency_hz,
                                 double damping_ratio,
                                 double x0) {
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

std::vector<double> integrate_oscillator(double sample_rate_hz,
                                         std::size_t n,
                                         double x0,
                                         double v0,
                                         const std::function<double(double, double)>& acceleration,
                                         int substeps) {
  std::vector<double> out(n);
  const double h = 1.0 / (sample_rate_hz * substeps);
  double x = x0, v = v0;
  for (std::size_t k = 0; k < n; ++k) {
    out[k] = x;
    for (int s = 0; s < substeps; ++s) {
      const double k1x = v, k1v = acceleration(x, v);
      const double k2x = v + 0.5 * h * k1v,
                   k2v = acceleration(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
      const double k3x = v + 0.5 * h * k2v,
                   k3v = acceleration(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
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

KnownDecay known_decay(const KnownDecaySetup& s) {
  const double w0 = 2.0 * std::numbers::pi * s.frequency_hz;
  const auto factor = [&s](double a) { return s.frequency_factor ? s.frequency_factor(a) : 1.0; };
  const double eps = 1e-4 * w0 * s.x0;  // tanh smoothing of sign(x') [unit/s]
  const auto accel = [&](double x, double v) {
    const double a = std::sqrt(x * x + (v / w0) * (v / w0));
    const double w = w0 * factor(a);
    return -2.0 * s.viscous_damping_ratio(a) * w * v - w * w * x -
           w0 * w0 * s.friction_over_stiffness * std::tanh(v / eps);
  };
  const auto n = static_cast<std::size_t>(s.duration_s * s.sample_rate_hz);
  const auto hold = static_cast<std::size_t>(s.hold_s * s.sample_rate_hz);
  KnownDecay d;
  d.sample_rate_hz = s.sample_rate_hz;
  d.release_time_s = static_cast<double>(hold) / s.sample_rate_hz;
  d.x.assign(hold, s.x0);
  const auto decay = integrate_oscillator(s.sample_rate_hz, n - hold, s.x0, 0.0, accel, 16);
  d.x.insert(d.x.end(), decay.begin(), decay.end());
  if (s.noise > 0.0) add_white_noise(d.x, s.noise, s.seed);
  const auto zeta = s.viscous_damping_ratio;
  const double fk = s.friction_over_stiffness;
  d.damping_ratio = [zeta, fk](double a) { return zeta(a) + 2.0 * fk / (std::numbers::pi * a); };
  const auto ff = s.frequency_factor;
  const double f0 = s.frequency_hz;
  d.natural_frequency_hz = [ff, f0](double a) { return f0 * (ff ? ff(a) : 1.0); };
  d.stick_amplitude = fk;
  return d;
}

KnownDecaySetup high_damping_zone_setup(
    double high, double low, double a_t, double w, double shift) {
  KnownDecaySetup s;
  const auto logistic = [a_t, w](double a) { return 1.0 / (1.0 + std::exp(-(a - a_t) / w)); };
  s.viscous_damping_ratio = [=](double a) { return low + (high - low) * logistic(a); };
  s.frequency_factor = [=](double a) { return 1.0 - shift * logistic(a); };
  return s;
}

double relative_error(double a, double b) { return std::abs(a - b) / std::abs(b); }

}  // namespace damprig::testing
