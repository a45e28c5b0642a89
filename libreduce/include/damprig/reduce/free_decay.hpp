// Analysis of one free decay: where it starts and ends, its dominant component, and its natural
// frequency and damping by three independent estimators.
//
// Steps, on a record x sampled at fs:
//   1. rotation-synchronous lines (orders 1..k of a given rotation speed) are fitted and removed;
//   2. the decay's frequency f0 is the largest peak of the Welch PSD (rotation lines excluded);
//   3. the envelope of x band-passed to [f0/2, 3 f0/2] locates the decay: it starts at the
//   envelope's
//      maximum (after a release or an impact the amplitude must then decrease) and ends where the
//      envelope falls below noise_floor_factor times the noise floor (white noise estimated from
//      the median absolute second difference), or at the end of the record;
//   4. on [start, end]: the whole-waveform viscous fit (viscous_decay_fit.hpp, Ceres) with the
//   rotation
//      lines estimated jointly; its offset and lines are then subtracted, the segment is extended
//      at both ends by the fitted model, low-passed at 1.6 f0 (higher modes out) and its dominant
//      component is taken by HVD (hvd.hpp);
//   5. FREEVIB (freevib.hpp) on the component gives omega0(t) and zeta(t), averaged per cycle (one
//      cycle = 2 pi of the component's phase): the backbone f_n(A) and the damping curve zeta(A);
//   6. the peak-based log decrement (log_decrement.hpp) on the cleaned segment.
// The scalar FREEVIB estimates are the A^2-weighted means of the per-cycle values.
//
// Known limits: one dominant mode; the first and last trim_cycles cycles are dropped from the
// curves (end effects). For a strongly nonlinear decay the next few cycles after the release still
// carry the ringing of the low-pass filters over the joint between the (linear) model extension and
// the record: about 2 % in f_n for a Duffing decay with a 14 % frequency shift, 0.5 % after five
// cycles. A decay shorter than min_cycles cycles is reported, not analysed.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "damprig/reduce/decay_cycles.hpp"
#include "damprig/reduce/log_decrement.hpp"
#include "damprig/reduce/viscous_decay_fit.hpp"

namespace damprig::reduce {

// Estimator of the per-cycle curves (decay_cycles.hpp; the comparison is in docs/algorithms.md).
enum class CycleMethod {
  kLocalFit,  // damped sinusoid fitted over a sliding window of one to two periods (the default)
  kCrests,    // per-half-cycle crests and swings
  kFreevib,   // FREEVIB on the HVD component, averaged per cycle, trim_cycles dropped at each end
};

// What the record measures: the analysed mode is the dominant one of the displacement, so a
// velocity or acceleration record's spectrum is weighted by 1/omega^2 or 1/omega^4 to choose it.
enum class SignalQuantity { kDisplacement, kVelocity, kAcceleration };

struct FreeDecayOptions {
  double rotation_speed_rev_s = 0.0;  // rotation speed [rev/s]; 0 removes no lines
  int rotation_orders = 2;            // orders 1..k removed when a rotation speed is given
  double noise_floor_factor = 3.0;    // the decay ends below this multiple of the noise floor
  double min_frequency_hz = 0.0;      // lower edge of the search for f0 [Hz]; 0: 3 / record length
  double max_frequency_hz = 0.0;      // upper edge [Hz]; 0: 0.45 fs
  double hvd_cutoff_hz = 0.0;         // HVD low-pass cut-off [Hz]; 0: f0 / 4
  int trim_cycles = 3;  // FREEVIB curves only: cycles dropped at each end (end effects)
  int min_cycles = 5;   // fewer cycles in the decay give kTooFewCycles
  CycleMethod cycle_method = CycleMethod::kLocalFit;        // estimator of the per-cycle curves
  SignalQuantity quantity = SignalQuantity::kDisplacement;  // what x measures (choice of the mode)
  double window_cycles = 2.0;  // kLocalFit: window length [periods] (docs/algorithms.md)
};

// Meaning of each outcome (numerical outcomes are results, not exceptions).
enum class DecayStatus {
  kOk,            // all estimates valid
  kTooShort,      // fewer than 16 samples
  kNoDecayFound,  // no peak in the spectrum, no vibration above noise, or amplitude not decreasing
  kTooFewCycles,  // the decay lasts fewer than min_cycles (+ trimmed) cycles
  kFitNotConverged,  // the least-squares fit did not converge; its estimates are the last iterate
};

// Stable lower-case name of a status for files and JSON: "ok", "too_short", ...
const char* to_string(DecayStatus status);

struct FreeDecayResult {
  DecayStatus status = DecayStatus::kTooShort;
  std::string message;                 // why, when status is not kOk
  double start_time_s = 0.0;           // decay start [s] on the record's time base
  double end_time_s = 0.0;             // decay end [s]
  double dominant_frequency_hz = 0.0;  // f0 from the spectrum [Hz]
  double noise_floor = 0.0;            // in-band noise envelope level [unit]
  std::size_t cycles = 0;              // cycles between start and end
  double natural_frequency_hz = 0.0;   // least squares [Hz]
  double damping_ratio = 0.0;          // least squares [-]
  double natural_frequency_hz_logdec = 0.0;
  double damping_ratio_logdec = 0.0;
  double natural_frequency_hz_freevib = 0.0;
  double damping_ratio_freevib = 0.0;
  // Standard errors of the three damping ratios [-] (docs/algorithms.md), and the estimators'
  // spread: (largest - smallest) / least squares.
  double damping_ratio_std_error = 0.0;
  double damping_ratio_logdec_std_error = 0.0;
  double damping_ratio_freevib_std_error = 0.0;
  double estimator_spread = 0.0;
  // Two estimators that differ by more than three of their combined standard errors, named.
  std::vector<std::string> warnings;
  double initial_amplitude = 0.0;         // envelope at the start [unit]
  std::vector<double> line_frequency_hz;  // rotation lines removed [Hz]
  std::vector<DecayCycle> per_cycle;      // backbone and damping curve, in time order
  std::size_t clipped_samples = 0;        // samples of the record at its clipped extremes
  std::size_t clipped_cycles = 0;         // cycles left out of per_cycle for them
  ViscousDecayFit fit;
  PeakDecayEstimate peaks;
};

// The steps of analyze_free_decay, each testable on its own (sample indices into the record).

// Step 3a: x band-passed to [f0/2, 3 f0/2] and the Hilbert envelope of that, smoothed by a
// zero-phase low-pass at f0/4.
struct BandEnvelope {
  std::vector<double> band;
  std::vector<double> envelope;
};
BandEnvelope band_envelope(std::span<const double> x, double sample_rate_hz, double f0_hz);

// Step 3b: the coarse start, the band signal's largest excursion within two periods before and one
// after the envelope's peak.
std::size_t coarse_decay_start(std::span<const double> band,
                               double sample_rate_hz,
                               double f0_hz,
                               std::size_t envelope_peak);

// Step 3c: the first sample at or after `from` where the envelope is below `threshold` (the last
// sample when it never is).
std::size_t decay_end(std::span<const double> envelope, std::size_t from, double threshold);

// Step 3d: the release, searched 1.5 periods before the coarse start on x with the offset and the
// lines (line_frequency_hz) of a decay fit over the 20 periods after the coarse start removed
// (locate_release, threshold max(6 noise std, 0.02 amplitude)); the coarse start when that fit
// fails or x is not still before it.
std::size_t release_start(std::span<const double> x,
                          double sample_rate_hz,
                          double f0_hz,
                          std::span<const double> line_frequency_hz,
                          std::size_t coarse_start,
                          std::size_t end,
                          std::span<const double> envelope,
                          double amplitude,
                          double noise_std);

// Step 5a: the segment extended by `extension` samples at each end by the decay models of two fits
// (before: the model at negative times, after: beyond the last sample), without offset or lines.
std::vector<double> extend_by_models(std::span<const double> segment,
                                     double sample_rate_hz,
                                     const ViscousDecayFit& before,
                                     const ViscousDecayFit& after,
                                     std::size_t extension);

// Analyses x sampled at sample_rate_hz [Hz] whose first sample is at start_time_s [s].
// A sensor's saturation is told by its flat crests: the samples of runs of three or more, at most
// half a period long (a cam's hold is longer), flat to 1e-5 of the record's range (a smooth crest
// sampled finely is not) and within 0.1 % of the range of its largest or smallest value are
// clipped (analyze_free_decay leaves the cycles whose windows hold
// them out of the curves and counts both).
FreeDecayResult analyze_free_decay(std::span<const double> x,
                                   double sample_rate_hz,
                                   double start_time_s = 0.0,
                                   const FreeDecayOptions& options = {});

// The indices of the record's clipped samples (above), ascending; runs longer than `longest_run`
// samples are not clipping.
std::vector<std::size_t> clipped_samples(std::span<const double> x, std::size_t longest_run);

}  // namespace damprig::reduce
