// Peak-based damping of a free decay (logarithmic decrement; Els, AIP Conf. Proc. 1542:867, 2013).
//
// The record is first low-passed (zero phase, at twice the decay frequency) so that noise does not
// bias the crests upwards. Crests of y = A e^{-zeta omega_n t} cos(omega_d t + phi) + c are then
// found at least 0.6 of a period apart and refined by a parabola through the crest sample and its
// neighbours; ln(y_i - c) is regressed on t_i, weighted by (y_i - c)^2 so that crests near the
// noise floor count little. The slope is -sigma. The period T is the weighted slope of t_i against
// the cycle number, which is rounded from the frequency estimate so that a crest lost in noise does
// not shift the count. omega_n = sqrt((2 pi / T)^2 + sigma^2) and zeta = sigma / omega_n.
//
// Known limits: the estimate assumes a viscous (exponential) envelope; for amplitude-dependent
// damping it is an average over the crests used.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace damprig::reduce {

enum class PeakDecayStatus {
  kOk,           // estimate valid
  kTooFewPeaks,  // fewer than 3 usable crests above the offset
  kNotDecaying,  // crests do not decrease (sigma <= 0)
};

struct PeakDecayEstimate {
  PeakDecayStatus status = PeakDecayStatus::kTooFewPeaks;
  double decay_rate_1_s = 0.0;        // sigma [1/s]
  double damped_frequency_hz = 0.0;   // 1 / T [Hz]
  double natural_frequency_hz = 0.0;  // omega_n / 2 pi [Hz]
  double damping_ratio = 0.0;         // zeta [-]
  // Standard error of zeta [-]: the regression slope's, from the crests' own scatter about the
  // line (a sandwich estimate, valid for the weights used).
  double damping_ratio_std_error = 0.0;
  std::vector<double> peak_time_s;  // refined crest times [s], relative to the first sample
  std::vector<double> peak_value;   // refined crest heights above the offset [unit]
};

// Estimates from x sampled at sample_rate_hz [Hz]; `frequency_hz` is a rough estimate of the
// decay's frequency [Hz] (it sets the minimum crest spacing and the smoothing), `offset` the level
// the decay settles to [unit]; crests less than `min_peak` [unit] above the offset are not used
// (e.g. those within reach of the noise).
PeakDecayEstimate log_decrement(std::span<const double> x,
                                double sample_rate_hz,
                                double frequency_hz,
                                double offset = 0.0,
                                double min_peak = 0.0);

}  // namespace damprig::reduce
