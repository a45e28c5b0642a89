// Synthetic signals with known truth, written independently of the code under test: closed-form
// responses and a fixed-step RK4 integrator for nonlinear oscillators.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

namespace damprig::testing {

// t_k = k / fs for k = 0..n-1 [s].
std::vector<double> time_base(double sample_rate_hz, std::size_t n);

// A cos(2 pi f t + phase).
std::vector<double> tone(double sample_rate_hz,
                         std::size_t n,
                         double frequency_hz,
                         double amplitude,
                         double phase_rad = 0.0);

// Free response of a linear SDOF released from x0 at rest:
//   x = x0 e^{-zeta wn t} (cos wd t + zeta wn / wd sin wd t).
std::vector<double> sdof_release(double sample_rate_hz,
                                 std::size_t n,
                                 double natural_frequency_hz,
                                 double damping_ratio,
                                 double x0);

// x'' = acceleration(x, x') from (x0, v0), RK4 with `substeps` steps per sample.
std::vector<double> integrate_oscillator(double sample_rate_hz,
                                         std::size_t n,
                                         double x0,
                                         double v0,
                                         const std::function<double(double, double)>& acceleration,
                                         int substeps = 8);

// Adds seeded Gaussian white noise of standard deviation `std_dev`.
void add_white_noise(std::vector<double>& x, double std_dev, std::uint64_t seed);

// A free decay with known amplitude laws zeta(A) and f_n(A), released from rest after a hold:
//   x'' + 2 zeta(a) w(a) x' + w(a)^2 x + w0^2 (F/k) tanh(x' / eps) = 0,  a = sqrt(x^2 + (x'/w0)^2),
// held at x0 for hold_s, then integrated by RK4. For Coulomb friction F/k the equivalent damping is
// zeta(A) + 2 (F/k) / (pi A) (equations.md); `damping_ratio` includes that term.
struct KnownDecay {
  std::vector<double> x;
  double sample_rate_hz = 0.0;
  double release_time_s = 0.0;
  std::function<double(double)> damping_ratio;         // of the envelope A [-]
  std::function<double(double)> natural_frequency_hz;  // of the envelope A [Hz]
  double stick_amplitude = 0.0;  // Coulomb: below about this A the mass sticks
};

struct KnownDecaySetup {
  double sample_rate_hz = 5000.0;
  double duration_s = 4.0;
  double hold_s = 0.2;
  double x0 = 1.0;
  double frequency_hz = 20.0;                           // f_n at small amplitude [Hz]
  std::function<double(double)> viscous_damping_ratio;  // zeta(a) [-]
  std::function<double(double)> frequency_factor;       // w(a) / w0 [-]; empty: 1
  double friction_over_stiffness = 0.0;                 // F/k [unit]
  double noise = 0.0;                                   // white noise standard deviation [unit]
  std::uint64_t seed = 1;
};

KnownDecay known_decay(const KnownDecaySetup& setup);

// The particle-damper shape: zeta falls from `high` to `low` through a logistic transition at
// amplitude a_t of width w, and f_n is lower by `shift` (relative) above the transition.
KnownDecaySetup high_damping_zone_setup(double high = 0.04,
                                        double low = 0.006,
                                        double a_t = 0.45,
                                        double w = 0.05,
                                        double shift = 0.03);

// Relative difference |a - b| / |b|.
double relative_error(double a, double b);

}  // namespace damprig::testing
