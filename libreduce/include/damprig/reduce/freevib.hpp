// FREEVIB: instantaneous natural frequency and damping of a free vibration (Feldman, MSSP
// 8:119-127, 1994).
//
// For the model x'' + 2 h(t) x' + omega0(t)^2 x = 0 with x = A cos(theta), omega = theta':
//   h        = -A'/A - omega'/(2 omega)
//   omega0^2 = omega^2 - A''/A + 2 (A'/A)^2 + A' omega' / (A omega)
//   zeta     = h / omega0.
// With L = ln A (so A'/A = L' and A''/A = L'' + L'^2) this reads
//   omega0^2 = omega^2 - L'' + L'^2 + L' omega'/omega,
// which is what is evaluated: ln A and omega are smoothed by a zero-phase low-pass and
// differentiated by central differences. For a linear decay A = A0 e^{-sigma t}, omega = omega_d it
// gives h = sigma and omega0^2 = omega_d^2 + sigma^2 exactly.
//
// Known limits: the derivatives amplify noise and the end effects of the envelope; average per
// cycle (free_decay.hpp does) and discard the first and last cycles.
#pragma once

#include <span>
#include <vector>

namespace damprig::reduce {

struct FreevibOptions {
  // Cut-off [Hz] of the low-pass applied to ln A and omega before differentiation; 0 means a
  // quarter of the median frequency.
  double smoothing_cutoff_hz = 0.0;
};

struct FreevibCurves {
  std::vector<double> natural_frequency_hz;  // omega0 / 2 pi [Hz]
  std::vector<double> damping_1_s;           // h [1/s]
  std::vector<double> damping_ratio;         // zeta = h / omega0 [-]
};

// Curves from an envelope A > 0 [unit] and an instantaneous frequency [Hz] sampled at
// sample_rate_hz.
FreevibCurves freevib(std::span<const double> amplitude,
                      std::span<const double> frequency_hz,
                      double sample_rate_hz,
                      const FreevibOptions& options = {});

}  // namespace damprig::reduce
