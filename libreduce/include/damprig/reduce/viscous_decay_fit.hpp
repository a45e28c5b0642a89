// Whole-waveform least-squares fit of the viscous free-decay model (Ceres, Levenberg-Marquardt):
//
//   y(t) = e^{-sigma t} (a cos omega_d t + b sin omega_d t) + c
//          + sum_j (p_j cos 2 pi f_j t + q_j sin 2 pi f_j t)
//
// with t measured from the first sample of the record. The optional lines at known frequencies f_j
// (rotation orders) are estimated jointly with the decay. The result gives
// omega_n = sqrt(omega_d^2 + sigma^2) and zeta = sigma / omega_n.
//
// The Jacobian is analytic: the model is evaluated in blocks of samples by phasor recurrences (a
// few multiplications per sample instead of exp, cos and sin), which makes a 100 000-sample fit
// take milliseconds. The tests check it against Ceres's numeric differentiation.
//
// Known limits: for amplitude-dependent damping the fit is the best single exponential, an average.
#pragma once

#include <span>
#include <string>
#include <vector>

namespace damprig::reduce {

enum class FitStatus {
  kConverged,     // Ceres reported convergence
  kNotConverged,  // iteration limit reached; estimates are the last iterate
  kFailed,        // Ceres failed (e.g. non-finite residuals); estimates are the initial guess
};

struct ViscousDecayGuess {
  double decay_rate_1_s = 0.0;       // sigma [1/s]
  double damped_frequency_hz = 0.0;  // omega_d / 2 pi [Hz]
};

struct ViscousDecayFit {
  FitStatus status = FitStatus::kFailed;
  std::string message;                                            // Ceres's brief report
  double decay_rate_1_s = 0.0;                                    // sigma [1/s]
  double damped_frequency_hz = 0.0;                               // omega_d / 2 pi [Hz]
  double natural_frequency_hz = 0.0;                              // omega_n / 2 pi [Hz]
  double damping_ratio = 0.0;                                     // zeta [-]
  double initial_amplitude = 0.0;                                 // sqrt(a^2 + b^2) [unit]
  double cosine_amplitude = 0.0;                                  // a [unit]
  double sine_amplitude = 0.0;                                    // b [unit]
  double offset = 0.0;                                            // c [unit]
  std::vector<double> line_frequency_hz, line_cosine, line_sine;  // f_j [Hz], p_j, q_j [unit]
  double rms_residual = 0.0;                                      // [unit]
  int iterations = 0;
};

// Fits x sampled at sample_rate_hz [Hz] from the given guess (at least 8 samples).
ViscousDecayFit fit_viscous_decay(std::span<const double> x,
                                  double sample_rate_hz,
                                  const ViscousDecayGuess& guess,
                                  std::span<const double> line_frequency_hz = {});

// The standard errors of a fit's damping ratio [-] and natural frequency [Hz] on the record x it
// was fitted to: the linearised covariance s^2 (J^T J)^-1 of all its parameters carried to
// zeta = sigma / omega_n and omega_n = sqrt(sigma^2 + omega_d^2), with s the record's measured
// noise [unit] (noise_std > 0), else the residuals' rms. With the measured noise it is what the
// noise allows: a model that misfits (another mode, a nonlinear envelope) does not widen it. Zeros
// for a failed fit.
struct ViscousDecayErrors {
  double damping_ratio = 0.0;         // [-]
  double natural_frequency_hz = 0.0;  // [Hz]
};
ViscousDecayErrors viscous_decay_std_errors(std::span<const double> x,
                                            double sample_rate_hz,
                                            const ViscousDecayFit& fit,
                                            double noise_std = 0.0);

// The model y(t_k) for the parameters of a fit, t_k = k / fs, k = 0..samples-1 (for residual plots
// and tests).
std::vector<double> viscous_decay_model(const ViscousDecayFit& fit,
                                        double sample_rate_hz,
                                        std::size_t samples);

}  // namespace damprig::reduce
