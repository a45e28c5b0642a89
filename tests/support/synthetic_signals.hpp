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
std::vector<double> tone(double sample_rate_hz, std::size_t n, double frequency_hz, double amplitude,
                         double phase_rad = 0.0);

// Free response of a linear SDOF released from x0 at rest:
//   x = x0 e^{-zeta wn t} (cos wd t + zeta wn / wd sin wd t).
std::vector<double> sdof_release(double sample_rate_hz, std::size_t n, double natural_frequency_hz,
                                 double damping_ratio, double x0);

// x'' = acceleration(x, x') from (x0, v0), RK4 with `substeps` steps per sample.
std::vector<double> integrate_oscillator(double sample_rate_hz, std::size_t n, double x0, double v0,
                                         const std::function<double(double, double)>& acceleration,
                                         int substeps = 8);

// Adds seeded Gaussian white noise of standard deviation `std_dev`.
void add_white_noise(std::vector<double>& x, double std_dev, std::uint64_t seed);

// Relative difference |a - b| / |b|.
double relative_error(double a, double b);

}  // namespace damprig::testing
