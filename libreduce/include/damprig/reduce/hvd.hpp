// Hilbert vibration decomposition (Feldman, J. Sound Vib. 295:518-530, 2006).
//
// Splits a record into components of slowly varying amplitude and frequency, largest first. For
// each component, on the current residual x:
//   1. the instantaneous frequency F(t) of x's analytic signal X oscillates about the frequency of
//   the
//      largest component; a zero-phase low-pass at the cut-off f_p (below the spacing between
//      components) gives that frequency f_1(t);
//   2. synchronous demodulation at the reference phase phi_r = integral 2 pi f_1 dt:
//      Z = lowpass(X e^{-i phi_r}), i.e. the low-passed x cos phi_r + H[x] sin phi_r and
//      H[x] cos phi_r - x sin phi_r; |Z| is the envelope and arg Z the phase offset;
//   3. the component is Re(Z e^{i phi_r}); subtract it and repeat.
// It stops after max_components, when the residual holds less than min_residual_energy_fraction of
// the record's energy, or when a component is not in the record: the first holding more than 1.02 x
// the record's energy, a later one that removes no energy or makes the components together hold
// more than 1.02 x the energy they removed. The energy fractions thus sum to at most 1.02.
//
// Known limits: components closer in frequency than the cut-off are not separated; amplitude and
// frequency are distorted within about one period of 1/f_p at each end (end effects of the Hilbert
// transform and of the low-pass filter), so trim the ends before reading values.
#pragma once

#include <span>
#include <vector>

#include "damprig/reduce/analytic_signal.hpp"

namespace damprig::reduce {

// The highest low-pass cut-off the decomposition takes, as a fraction of the sample rate (a larger
// one, given or estimated, is held there).
inline constexpr double kHvdMaxCutoffFraction = 0.45;

struct HvdOptions {
  int max_components = 1;
  // Low-pass cut-off f_p [Hz] for the instantaneous frequency and the demodulation. 0 picks, for
  // each component, a quarter of the A^2-weighted mean instantaneous frequency of the current
  // residual.
  double cutoff_hz = 0.0;
  int filter_order = 4;                        // Butterworth order of each low-pass pass
  double min_residual_energy_fraction = 1e-6;  // stop when the residual's energy falls below this
  // End treatment of each analytic signal. The Hilbert kernel 1/(pi t) decays slowly, so the end
  // errors fall off only as one over the distance to the wrap: keep the default mirror of N/2.
  AnalyticSignalOptions analytic{EndTreatment::kMirror, 0};
};

struct HvdComponent {
  std::vector<double> signal;        // component [unit]
  std::vector<double> amplitude;     // envelope |Z| [unit]
  std::vector<double> phase_rad;     // unwrapped phase phi_r + arg Z [rad]
  std::vector<double> frequency_hz;  // instantaneous frequency [Hz]
  double mean_frequency_hz = 0.0;    // mean frequency weighted by amplitude^2 [Hz]
  double energy_fraction = 0.0;      // sum(component^2) / sum(record^2)
  double cutoff_hz = 0.0;            // the cut-off f_p used [Hz]
};

struct HvdResult {
  std::vector<HvdComponent> components;  // in extraction order (largest first)
  std::vector<double> residual;          // record minus all components [unit]
};

// Decomposes x (sampled at sample_rate_hz [Hz], at least 16 samples).
HvdResult hvd(std::span<const double> x, double sample_rate_hz, const HvdOptions& options = {});

}  // namespace damprig::reduce
