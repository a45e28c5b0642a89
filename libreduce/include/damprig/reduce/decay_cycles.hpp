// Per-cycle amplitude, natural frequency and damping of a free decay that hold up to its edges: the
// first cycle after the release and the last cycles before the decay sinks into the noise (or, for
// a Coulomb-like damper, sticks).
//
// Two estimators, both local in time, so that neither borrows signal from before the release or
// after the end:
//   - local_fit_cycles: a damped sinusoid e^{-sigma t}(a cos omega_d t + b sin omega_d t) + c
//   fitted
//     by least squares (viscous_decay_fit.hpp, Ceres) over a window of `window_cycles` periods that
//     steps one local period at a time from the release. Each window gives one point: the envelope
//     at the window's centre, omega_n = sqrt(omega_d^2 + sigma^2) and zeta = sigma / omega_n. For a
//     Coulomb decay the envelope falls linearly, by 4 F / k a cycle, and the exponential fitted
//     over one cycle has sigma = (4 F / k) f / A: zeta = 2 F / (pi k A), the equivalent viscous
//     law.
//   - crest_cycles: crests between zero crossings (parabolic refinement), the swing between two
//     successive crests (offset-free), the half-cycle log decrement delta = ln(s_j / s_j+1) and
//     zeta = delta / sqrt(pi^2 + delta^2); the damped period from crests two apart.
// docs/algorithms.md compares them with FREEVIB on decays of known zeta(A) and f_n(A).
#pragma once

#include <cstddef>
#include <limits>
#include <span>
#include <vector>

namespace damprig::reduce {

struct DecayCycle {
  std::size_t cycle = 0;              // cycle number after the release (0: the first full cycle)
  double time_s = 0.0;                // mid-cycle time [s]
  double amplitude = 0.0;             // envelope at mid-cycle [unit]
  double natural_frequency_hz = 0.0;  // [Hz]
  double damping_ratio = 0.0;         // [-]
  // Standard errors from the noise (local_fit_cycles: the window fit's linearised covariance with
  // the record's noise, viscous_decay_fit.hpp); NaN where the estimator gives none.
  double natural_frequency_std_error_hz = std::numeric_limits<double>::quiet_NaN();  // [Hz]
  double damping_ratio_std_error = std::numeric_limits<double>::quiet_NaN();         // [-]
};

struct LocalFitOptions {
  double window_cycles = 1.0;  // window length in local periods (one to two)
  double min_amplitude = 0.0;  // stop at the first window whose envelope ends below this [unit]
  // The record's white-noise standard deviation [unit] for the points' standard errors; 0: each
  // window's residual rms.
  double noise_std = 0.0;
};

// x starts at the release (sample 0) and is free of offset drift and rotation lines as far as
// possible; frequency_hz is the decay's frequency [Hz] as a first guess. Times are relative to the
// first sample.
std::vector<DecayCycle> local_fit_cycles(std::span<const double> x,
                                         double sample_rate_hz,
                                         double frequency_hz,
                                         const LocalFitOptions& options = {});

// Same input; crests lower than min_amplitude [unit] end the analysis.
std::vector<DecayCycle> crest_cycles(std::span<const double> x,
                                     double sample_rate_hz,
                                     double frequency_hz,
                                     double min_amplitude = 0.0);

// The release of a decay that starts after a hold (the tip held still by the cam) or at the first
// sample. The hold level is the median of the samples of the first 1/32 period from `from`; the
// signal leaves it at the passages through threshold, 4 and 16 x threshold, which near the release
// grow as a power of the time since it (A (1 - cos omega t) from rest, A sin omega t after an
// impact): the release is the origin of that geometric progression, or, where the passages do not
// allow it, the first passage moved back by acos(1 - threshold / A) / omega. Returns `from` when x
// is not at the hold level at `from` (a record that starts at its release, or one not still there).
std::size_t locate_release(std::span<const double> x,
                           double sample_rate_hz,
                           double frequency_hz,
                           double amplitude,
                           double threshold,
                           std::size_t from);

}  // namespace damprig::reduce
