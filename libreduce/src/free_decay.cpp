#include "damprig/reduce/free_decay.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "damprig/core/error.hpp"
#include "damprig/reduce/analytic_signal.hpp"
#include "damprig/reduce/decay_cycles.hpp"
#include "damprig/reduce/freevib.hpp"
#include "damprig/reduce/hvd.hpp"
#include "damprig/reduce/rotation_lines.hpp"
#include "damprig/reduce/spectrum.hpp"
#include "damprig/reduce/unit_scale.hpp"
#include "damprig/reduce/zero_phase_filter.hpp"

namespace damprig::reduce {
namespace {

// The release is looked for this many periods before the band signal's largest excursion.
constexpr double kReleaseSearchPeriods = 1.5;
// The signal has left the hold when it moved by this many noise standard deviations, or by this
// fraction of the decay's amplitude if that is more (rotation-line residue in the hold).
constexpr double kReleaseNoiseMultiple = 6.0;
constexpr double kReleaseAmplitudeFraction = 0.02;
// Periods after the coarse start over which the offset and lines near the release are fitted.
constexpr std::size_t kReleaseFitPeriods = 20;
// The band envelope is smoothed by a zero-phase low-pass at this fraction of f0 (a quarter period
// of ripple left at twice f0 is removed, a decay of a few percent per cycle kept).
constexpr double kEnvelopeSmoothing = 0.25;
// The band-pass and envelope end effects reach this many periods into the record: the envelope's
// maximum is looked for inside them.
constexpr double kEdgePeriods = 2.0;
// An envelope whose 10th percentile is above this fraction of its 90th is stationary vibration; a
// decay whose envelope never falls below this fraction of its peak is no decay (a cam may catch a
// lightly damped decay early, but it must have lost 15 %).
constexpr double kStationaryRatio = 0.85;
// The envelope's median in the periods before a decay, against its peak, above which the record is
// taken to vibrate already.
constexpr double kVibratingBeforeRatio = 0.2;
// The share of a decay segment's variance its damped sinusoid must explain.
constexpr double kMinExplainedVariance = 0.5;
// A run of this many samples within this share of the record's range of its extreme is clipping.
constexpr std::size_t kClipRun = 3;
constexpr double kClipBand = 1e-3;
constexpr double kClipFlatness = 1e-5;
// The backward model extension is a fit to this many first periods (a nonlinear decay joins it
// smoothly where the amplitude is largest).
constexpr double kHeadFitPeriods = 6.0;
// A higher mode is filtered out (8th-order low-pass at kHigherModeCut f0) when the spectrum holds a
// peak above that cut this many times over its octave's median, within 30 dB of the mode's level.
constexpr double kHigherModeCut = 1.6;
constexpr double kHigherModeProminence = 30.0;
constexpr double kHigherModeLevel = 1e-3;
// A lower motion (a strike's transient, a swing of the support) is filtered out (8th-order
// high-pass at f0 / kHigherModeCut) when the spectrum below that cut holds this share of the power
// of the mode's band [f0 / kHigherModeCut, kHigherModeCut f0].
constexpr double kLowerMotionShare = 0.05;
// Crests within this many noise floors are left out of the log decrement (ln of a noisy value).
constexpr double kCrestNoiseMultiple = 10.0;
// Cycles after the start left out of the scalar FREEVIB estimates (start-up of its filters).
constexpr std::size_t kFreevibStartCycles = 6;
// Cycles per block of the batch means that give the FREEVIB estimate's standard error.
constexpr std::size_t kFreevibBlockCycles = 8;
// Two estimators of zeta that differ by more than this many combined standard errors are named;
// each error is compared with a method floor of this share of its value added (the estimators
// agree to 1 % on known linear decays, not to their statistical errors of 0.05 %).
constexpr double kEstimatorDisagreement = 3.0;
constexpr double kEstimatorMethodFloor = 0.01;

// sigma from a weighted regression of ln(envelope) on time (weights envelope^2).
double envelope_decay_rate(std::span<const double> envelope, double fs) {
  double sw = 0, st = 0, sy = 0, stt = 0, sty = 0;
  for (std::size_t k = 0; k < envelope.size(); ++k) {
    if (envelope[k] <= 0.0) continue;
    const double w = envelope[k] * envelope[k];
    const double t = static_cast<double>(k) / fs;
    const double y = std::log(envelope[k]);
    sw += w;
    st += w * t;
    sy += w * y;
    stt += w * t * t;
    sty += w * t * y;
  }
  const double denominator = sw * stt - st * st;
  return denominator > 0.0 ? -(sw * sty - st * sy) / denominator : 0.0;
}

}  // namespace

const char* to_string(DecayStatus status) {
  switch (status) {
    case DecayStatus::kOk:
      return "ok";
    case DecayStatus::kTooShort:
      return "too_short";
    case DecayStatus::kNoDecayFound:
      return "no_decay_found";
    case DecayStatus::kTooFewCycles:
      return "too_few_cycles";
    case DecayStatus::kFitNotConverged:
      return "fit_not_converged";
  }
  return "unknown";
}

BandEnvelope band_envelope(std::span<const double> x, double fs, double f0) {
  BandEnvelope out;
  out.band = zero_phase_bandpass(x, 0.5 * f0, std::min(1.5 * f0, 0.45 * fs), fs);
  out.envelope = zero_phase_lowpass(
      instantaneous_amplitude(analytic_signal(out.band, {EndTreatment::kMirror, 0})),
      kEnvelopeSmoothing * f0,
      fs);
  return out;
}

std::size_t coarse_decay_start(std::span<const double> band,
                               double fs,
                               double f0,
                               std::size_t envelope_peak) {
  // The smoothed envelope peaks up to a few periods late: the largest excursion of the band-passed
  // signal within two periods before and one after.
  const auto period = static_cast<std::ptrdiff_t>(std::ceil(fs / f0));
  const auto peak = static_cast<std::ptrdiff_t>(envelope_peak);
  const std::ptrdiff_t from = std::max<std::ptrdiff_t>(0, peak - 2 * period);
  const std::ptrdiff_t to =
      std::min<std::ptrdiff_t>(static_cast<std::ptrdiff_t>(band.size()), peak + period);
  const auto largest =
      std::max_element(band.begin() + from, band.begin() + to, [](double a, double b) {
        return std::abs(a) < std::abs(b);
      });
  return static_cast<std::size_t>(largest - band.begin());
}

std::size_t decay_end(std::span<const double> envelope, std::size_t from, double threshold) {
  for (std::size_t k = from; k < envelope.size(); ++k) {
    if (envelope[k] < threshold) return k;
  }
  return envelope.empty() ? 0 : envelope.size() - 1;
}

std::size_t release_start(std::span<const double> x,
                          double fs,
                          double f0,
                          std::span<const double> line_frequency_hz,
                          std::size_t coarse_start,
                          std::size_t end,
                          std::span<const double> envelope,
                          double amplitude,
                          double noise_std) {
  const std::size_t n = x.size();
  const auto period = static_cast<std::size_t>(std::ceil(fs / f0));
  // The band-passed signal's largest excursion lies up to a period after a release from a hold (the
  // band-pass smears the kink). The release itself is where the signal leaves the hold level, once
  // the offset and the rotation lines are removed as a fit of the decay after that excursion sees
  // them (the lines over the hold are the same; over the whole record they are biased by the hold).
  const auto search_periods =
      static_cast<std::size_t>(kReleaseSearchPeriods * static_cast<double>(period));
  const std::size_t search_from = coarse_start > search_periods ? coarse_start - search_periods : 0;
  if (search_from >= coarse_start || end <= coarse_start + 16) return coarse_start;
  // The lines are needed near the release only: a fit over the first periods suffices, and costs a
  // fraction of one over the whole decay.
  const std::size_t fit_end = std::min(end, coarse_start + kReleaseFitPeriods * period);
  const ViscousDecayFit decay_fit = fit_viscous_decay(
      x.subspan(coarse_start, fit_end - coarse_start + 1),
      fs,
      {envelope_decay_rate(envelope.subspan(coarse_start, fit_end - coarse_start + 1), fs), f0},
      line_frequency_hz);
  if (decay_fit.status == FitStatus::kFailed) return coarse_start;
  const std::size_t to_k = std::min(n, coarse_start + period);
  std::vector<double> held(to_k - search_from);
  for (std::size_t k = search_from; k < to_k; ++k) {
    const double t = (static_cast<double>(k) - static_cast<double>(coarse_start)) / fs;
    double v = x[k] - decay_fit.offset;
    for (std::size_t j = 0; j < decay_fit.line_frequency_hz.size(); ++j) {
      const double phase = 2.0 * std::numbers::pi * decay_fit.line_frequency_hz[j] * t;
      v -= decay_fit.line_cosine[j] * std::cos(phase) + decay_fit.line_sine[j] * std::sin(phase);
    }
    held[k - search_from] = v;
  }
  const double threshold =
      std::max(kReleaseNoiseMultiple * noise_std, kReleaseAmplitudeFraction * amplitude);
  const std::size_t release = locate_release(held, fs, f0, amplitude, threshold, 0);
  return (release > 0 || search_from == 0) ? search_from + release : coarse_start;
}

std::vector<double> extend_by_models(std::span<const double> segment,
                                     double fs,
                                     const ViscousDecayFit& before,
                                     const ViscousDecayFit& after,
                                     std::size_t extension) {
  const auto model = [](const ViscousDecayFit& fit, double t) {
    const double omega = 2.0 * std::numbers::pi * fit.damped_frequency_hz;
    return std::exp(-fit.decay_rate_1_s * t) *
           (fit.cosine_amplitude * std::cos(omega * t) + fit.sine_amplitude * std::sin(omega * t));
  };
  std::vector<double> extended;
  extended.reserve(segment.size() + 2 * extension);
  for (std::size_t k = extension; k >= 1; --k)
    extended.push_back(model(before, -static_cast<double>(k) / fs));
  extended.insert(extended.end(), segment.begin(), segment.end());
  const double segment_s = static_cast<double>(segment.size()) / fs;
  for (std::size_t k = 0; k < extension; ++k)
    extended.push_back(model(after, segment_s + static_cast<double>(k) / fs));
  return extended;
}

namespace {

// The estimators' spread, and a warning for each pair that differs by more than
// kEstimatorDisagreement of their combined standard errors, method floors included.
void compare_estimators(FreeDecayResult& r) {
  struct Estimate {
    const char* name;
    double zeta, std_error;
  };
  std::vector<Estimate> estimates{{"least squares", r.damping_ratio, r.damping_ratio_std_error}};
  if (r.peaks.status == PeakDecayStatus::kOk)
    estimates.push_back(
        {"log decrement", r.damping_ratio_logdec, r.damping_ratio_logdec_std_error});
  if (r.damping_ratio_freevib != 0.0)
    estimates.push_back({"FREEVIB", r.damping_ratio_freevib, r.damping_ratio_freevib_std_error});
  double low = estimates.front().zeta, high = low;
  for (const Estimate& e : estimates) {
    low = std::min(low, e.zeta);
    high = std::max(high, e.zeta);
  }
  r.estimator_spread = r.damping_ratio != 0.0 ? (high - low) / std::abs(r.damping_ratio) : 0.0;
  for (std::size_t i = 0; i < estimates.size(); ++i) {
    for (std::size_t j = i + 1; j < estimates.size(); ++j) {
      const Estimate &a = estimates[i], &b = estimates[j];
      const double combined = std::sqrt(a.std_error * a.std_error + b.std_error * b.std_error +
                                        std::pow(kEstimatorMethodFloor * a.zeta, 2) +
                                        std::pow(kEstimatorMethodFloor * b.zeta, 2));
      if (!(combined > 0.0)) continue;
      const double apart = std::abs(a.zeta - b.zeta) / combined;
      if (apart > kEstimatorDisagreement) {
        r.warnings.push_back(detail::message(
            "the damping ratios by ",
            a.name,
            " (",
            a.zeta,
            " +- ",
            a.std_error,
            ") and by ",
            b.name,
            " (",
            b.zeta,
            " +- ",
            b.std_error,
            ") differ by ",
            std::round(10.0 * apart) / 10.0,
            " combined standard errors: amplitude-dependent damping, another mode or a transient"));
      }
    }
  }
}

// The analysis of a record whose largest sample is of order one: the record's own times 2^-e
// (analyze_free_decay below); the amplitudes its messages quote are given in the record's unit.
FreeDecayResult analyze_unit_record(std::span<const double> x,
                                    double sample_rate_hz,
                                    double start_time_s,
                                    const FreeDecayOptions& options,
                                    int e) {
  const auto in_unit = [e](double v) { return std::ldexp(v, e); };
  FreeDecayResult r;
  const double fs = sample_rate_hz;
  const std::size_t n = x.size();
  if (n < 16) {
    r.status = DecayStatus::kTooShort;
    r.message = detail::message("record of ", n, " samples; at least 16 are needed");
    return r;
  }
  const double duration_s = static_cast<double>(n) / fs;
  const double f_min = options.min_frequency_hz > 0.0 ? options.min_frequency_hz : 3.0 / duration_s;
  const double f_max = options.max_frequency_hz > 0.0 ? options.max_frequency_hz : 0.45 * fs;

  // 1. Rotation lines and offset, fitted over the whole record.
  r.line_frequency_hz =
      rotation_orders_hz(options.rotation_speed_rev_s, options.rotation_orders, f_max);
  const LineFit lines = fit_lines(x, fs, r.line_frequency_hz);
  const std::vector<double> cleaned = subtract_lines(x, fs, lines, true);

  // 2. Dominant frequency.
  // One untapered periodogram of the whole record: a Hann taper would hide a decay that starts at
  // the first sample, and averaging buys nothing for a transient.
  // Its length is the largest fast FFT length that fits (at most 1/8 of the record is left out).
  std::size_t psd_length = n;
  while (psd_length > 8 * n / 9 && fast_fft_length(psd_length) != psd_length) --psd_length;
  const PowerSpectrum psd = welch_psd(cleaned, fs, psd_length, 0.0, SpectralWindow::kRectangular);
  const double weight = options.quantity == SignalQuantity::kAcceleration ? 4.0
                        : options.quantity == SignalQuantity::kVelocity   ? 2.0
                                                                          : 0.0;
  const double f0 =
      prominent_peak_hz(psd, f_min, f_max, r.line_frequency_hz, 2.0 * psd.resolution_hz, weight);
  r.dominant_frequency_hz = f0;
  if (f0 <= 0.0) {
    r.status = DecayStatus::kNoDecayFound;
    if (!(f_min < f_max)) {
      r.message =
          detail::message("the search band from ",
                          f_min,
                          " Hz to ",
                          f_max,
                          " Hz is empty; its upper edge is 0.45 of the sample rate unless given");
    } else if (f_min >= 0.5 * fs) {
      // A band given above the record's Nyquist frequency holds no spectrum at all.
      r.message = detail::message("the search band from ",
                                  f_min,
                                  " Hz to ",
                                  f_max,
                                  " Hz lies above the Nyquist frequency (",
                                  0.5 * fs,
                                  " Hz at a sample rate of ",
                                  fs,
                                  " Hz)");
    } else {
      r.message = detail::message("no spectral peak between ", f_min, " Hz and ", f_max, " Hz");
      // A mode on a rotation order is removed with the line (the two cannot be told apart).
      if (!r.line_frequency_hz.empty()) {
        r.message += " once the rotation orders at ";
        for (std::size_t k = 0; k < r.line_frequency_hz.size(); ++k) {
          r.message += detail::message(k > 0 ? ", " : "", r.line_frequency_hz[k]);
        }
        r.message += " Hz were removed; a mode on one of them goes with it";
      }
    }
    return r;
  }

  // 3. Envelope in the band around f0, noise floor, start and end.
  const double band_low = 0.5 * f0;
  const double band_high = std::min(1.5 * f0, 0.45 * fs);
  BandEnvelope banded = band_envelope(cleaned, fs, f0);
  const std::vector<double>& band = banded.band;
  std::vector<double>& envelope = banded.envelope;
  const double noise_std = white_noise_std(x);
  r.noise_floor =
      noise_std * std::sqrt(2.0 * (band_high - band_low) / fs) * std::sqrt(std::numbers::pi / 2.0);

  // The band-pass and envelope end effects can lift the first and last two periods; the maximum is
  // looked for between them (the refinement below can still move the start back to the first
  // sample).
  const auto edge = std::min(static_cast<std::ptrdiff_t>(n) / 4,
                             static_cast<std::ptrdiff_t>(kEdgePeriods * fs / f0));
  const auto peak_it = std::max_element(envelope.begin() + edge, envelope.end() - edge);
  // A record whose envelope hardly changes between its edges holds stationary vibration, not a
  // decay (checked only when the interior spans at least four periods).
  if (static_cast<double>(n - 2 * static_cast<std::size_t>(edge)) >= 4.0 * fs / f0) {
    // 10th and 90th percentiles: robust to the end effects that remain inside the edges.
    std::vector<double> interior(envelope.begin() + edge, envelope.end() - edge);
    const auto at = [&interior](double q) {
      auto k = interior.begin() +
               static_cast<std::ptrdiff_t>(q * static_cast<double>(interior.size() - 1));
      std::nth_element(interior.begin(), k, interior.end());
      return *k;
    };
    const double low = at(0.1), high = at(0.9);
    if (low > kStationaryRatio * high) {
      r.status = DecayStatus::kNoDecayFound;
      r.message = detail::message("the amplitude never decreases (envelope percentiles 10 %: ",
                                  in_unit(low),
                                  ", 90 %: ",
                                  in_unit(high),
                                  "): stationary vibration, not a decay");
      return r;
    }
  }
  const double peak_envelope = *peak_it;
  if (peak_envelope <= options.noise_floor_factor * r.noise_floor) {
    r.status = DecayStatus::kNoDecayFound;
    r.message = detail::message("largest envelope ",
                                in_unit(peak_envelope),
                                " is not above ",
                                options.noise_floor_factor,
                                " x the noise floor ",
                                in_unit(r.noise_floor));
    return r;
  }
  const auto period = static_cast<std::ptrdiff_t>(std::ceil(fs / f0));
  const std::size_t coarse_start =
      coarse_decay_start(band, fs, f0, static_cast<std::size_t>(peak_it - envelope.begin()));
  // A hold before the release biases the lines fitted over the whole record: refit them after the
  // start and find the end on that envelope.
  if (!r.line_frequency_hz.empty() && n - coarse_start > 2 * r.line_frequency_hz.size() + 8) {
    const auto after = x.subspan(coarse_start);
    const LineFit tail_lines = fit_lines(after, fs, r.line_frequency_hz);
    const auto tail = band_envelope(subtract_lines(after, fs, tail_lines, true), fs, f0);
    std::copy(tail.envelope.begin(),
              tail.envelope.end(),
              envelope.begin() + static_cast<std::ptrdiff_t>(coarse_start));
  }
  // The first periods after the start still carry the band-pass filter's start-up at the cut.
  const std::size_t end =
      decay_end(envelope,
                std::min(n - 1, coarse_start + 2 * static_cast<std::size_t>(period)),
                options.noise_floor_factor * r.noise_floor);
  const std::size_t start = release_start(
      x, fs, f0, r.line_frequency_hz, coarse_start, end, envelope, peak_envelope, noise_std);
  r.start_time_s = start_time_s + static_cast<double>(start) / fs;
  r.end_time_s = start_time_s + static_cast<double>(end) / fs;
  r.initial_amplitude = peak_envelope;  // refined below from the cleaned segment
  // A free decay starts from rest (a cam's hold) or from quiet (an impact): the record already
  // vibrating at a good part of the decay's amplitude in the ten periods before it (three periods
  // of margin for the band-pass's spread) is a steady or random vibration whose envelope peaked.
  {
    const auto p = static_cast<std::size_t>(period);
    if (start > 13 * p) {
      std::vector<double> before(envelope.begin() + static_cast<std::ptrdiff_t>(start - 13 * p),
                                 envelope.begin() + static_cast<std::ptrdiff_t>(start - 3 * p));
      std::nth_element(before.begin(),
                       before.begin() + static_cast<std::ptrdiff_t>(before.size() / 2),
                       before.end());
      const double level = before[before.size() / 2];
      if (level > kVibratingBeforeRatio * peak_envelope) {
        r.status = DecayStatus::kNoDecayFound;
        r.message = detail::message("the record vibrates at ",
                                    std::round(100.0 * level / peak_envelope),
                                    " % of the largest amplitude in the ten periods before ",
                                    r.start_time_s,
                                    " s: a steady or random vibration, not a free decay");
        return r;
      }
    }
  }
  const double cycles = static_cast<double>(end - start) / fs * f0;
  r.cycles = static_cast<std::size_t>(std::max(0.0, std::floor(cycles)));
  if (cycles < options.min_cycles + 2 * options.trim_cycles) {
    r.status = DecayStatus::kTooFewCycles;
    r.message = detail::message("decay of ",
                                cycles,
                                " cycles from ",
                                r.start_time_s,
                                " s to ",
                                r.end_time_s,
                                " s; at least ",
                                options.min_cycles + 2 * options.trim_cycles,
                                " are needed");
    return r;
  }

  // A decay must lose at least 15 % of its amplitude (a cam may catch a lightly damped decay
  // early); the record's last periods are left out of this check because the envelope's end effects
  // live there.
  {
    const std::size_t p = static_cast<std::size_t>(period);
    const std::size_t from_k = std::min(end, start + 2 * p);
    const std::size_t to_k = std::max(from_k, std::min(end, n > 2 * p ? n - 2 * p : 0));
    double lowest = peak_envelope;
    for (std::size_t k = from_k; k <= to_k; ++k) lowest = std::min(lowest, envelope[k]);
    if (lowest > kStationaryRatio * peak_envelope && end == n - 1) {
      r.status = DecayStatus::kNoDecayFound;
      r.message = detail::message("amplitude does not decrease after ",
                                  r.start_time_s,
                                  " s (envelope stays above ",
                                  in_unit(lowest),
                                  " against ",
                                  in_unit(peak_envelope),
                                  " at the start)");
      return r;
    }
  }
  // 4. Viscous fit on the decay with the lines estimated jointly.
  const std::span<const double> segment = x.subspan(start, end - start + 1);
  const ViscousDecayGuess guess{
      envelope_decay_rate(std::span<const double>(envelope).subspan(start, end - start + 1), fs),
      f0};
  r.fit = fit_viscous_decay(segment, fs, guess, r.line_frequency_hz);
  r.natural_frequency_hz = r.fit.natural_frequency_hz;
  r.damping_ratio = r.fit.damping_ratio;
  // A free decay of one mode is what the damped sinusoid describes: a record whose fitted damping
  // is not positive grows or holds its amplitude, and one the model explains less than half of in
  // the mode's band (a steady random vibration, a machine running) has no decay to report,
  // whatever its spectrum's peak. (In the band: other modes, which a search band leaves out, are
  // no misfit.)
  if (r.fit.status != FitStatus::kFailed) {
    const std::vector<double> model = viscous_decay_model(r.fit, fs, segment.size());
    std::vector<double> residual(segment.size());
    for (std::size_t k = 0; k < segment.size(); ++k) residual[k] = segment[k] - model[k];
    const double high = std::min(1.5 * f0, 0.45 * fs);
    // The filter's start-up and run-out at the segment's ends (strong where a larger mode outside
    // the band starts abruptly) are left out: three periods at each end.
    const auto ends = static_cast<std::size_t>(3 * period);
    const auto in_band = [&](std::span<const double> v) {
      const std::vector<double> b = zero_phase_bandpass(v, 0.5 * f0, high, fs);
      const std::size_t from = b.size() > 4 * ends ? ends : 0;
      double s = 0.0;
      for (std::size_t k = from; k < b.size() - from; ++k) s += b[k] * b[k];
      return s;
    };
    const double total = segment.size() >= 16 ? in_band(segment) : 0.0;
    const double explained = total > 0.0 ? 1.0 - in_band(residual) / total : 1.0;
    if (!(r.fit.damping_ratio > 0.0)) {
      r.status = DecayStatus::kNoDecayFound;
      r.message = detail::message("the least-squares damping ratio is ",
                                  r.fit.damping_ratio,
                                  " from ",
                                  r.start_time_s,
                                  " s: the amplitude does not decay");
      return r;
    }
    if (explained < kMinExplainedVariance) {
      r.status = DecayStatus::kNoDecayFound;
      r.message = detail::message("a damped sinusoid (",
                                  r.fit.natural_frequency_hz,
                                  " Hz, zeta ",
                                  r.fit.damping_ratio,
                                  ") explains ",
                                  std::round(100.0 * explained),
                                  " % of the record's variance in the mode's band from ",
                                  r.start_time_s,
                                  " s to ",
                                  r.end_time_s,
                                  " s: no free decay of one mode (a steady or random vibration)");
      return r;
    }
  }

  LineFit fitted_lines;
  fitted_lines.frequency_hz = r.fit.line_frequency_hz;
  fitted_lines.cosine = r.fit.line_cosine;
  fitted_lines.sine = r.fit.line_sine;
  fitted_lines.offset = r.fit.offset;
  const std::vector<double> clean_segment = subtract_lines(segment, fs, fitted_lines, true);
  // The amplitude at the release: the first crest (the release itself when released from rest, a
  // quarter period later after an impact) about the fitted offset.
  {
    const std::size_t half_period =
        std::min(clean_segment.size(), static_cast<std::size_t>(period) / 2 + 1);
    double crest = 0.0;
    for (std::size_t k = 0; k < half_period; ++k)
      crest = std::max(crest, std::abs(clean_segment[k]));
    r.initial_amplitude = crest;
  }

  // 5. Dominant component by HVD. The segment is extended at both ends by the fitted decay model
  // (model-based extension): the envelope then has no kink at the release for the low-pass to
  // smear.
  HvdOptions hvd_options;
  hvd_options.max_components = 1;
  hvd_options.cutoff_hz = options.hvd_cutoff_hz > 0.0 ? options.hvd_cutoff_hz : 0.25 * f0;
  const std::size_t extension =
      static_cast<std::size_t>(std::ceil(2.0 * fs / hvd_options.cutoff_hz));
  // Backwards, the model is a fit to the first cycles only: with amplitude-dependent frequency or
  // damping the whole-decay fit would not join the record smoothly where the amplitude is largest.
  const std::size_t head = std::min(clean_segment.size(),
                                    static_cast<std::size_t>(std::ceil(kHeadFitPeriods * fs / f0)));
  const ViscousDecayFit head_fit =
      fit_viscous_decay(std::span<const double>(clean_segment).first(head),
                        fs,
                        {r.fit.decay_rate_1_s, r.fit.damped_frequency_hz});
  std::vector<double> extended =
      extend_by_models(clean_segment,
                       fs,
                       head_fit.status == FitStatus::kFailed ? r.fit : head_fit,
                       r.fit,
                       extension);
  // Only the mode at f0 is wanted: a higher mode (an accelerometer favours them) would win HVD's
  // "largest component" wherever it is stronger. A sharp low-pass at 1.6 f0 (8th order: -0.02 dB at
  // 1.15 f0, -30 dB at 2 f0, as in a 1:2 internal resonance) removes them; a band-pass would
  // also do, but its high-pass edge near f0 rings over the first cycles. Lines below f0 are already
  // removed. It runs on the extended record, so its start-up lands in the extensions.
  // The filter's own start-up costs accuracy on strongly damped decays, so it runs only when the
  // spectrum holds a real peak above 1.6 f0: 30 times above the median level of its octave (noise
  // and leakage are not) and within 30 dB of the mode's.
  // The higher modes are looked for up to 0.45 fs whatever the search band for f_n: a band that
  // stops below them leaves them in the record all the same.
  if (kHigherModeCut * f0 < 0.4 * fs) {
    const double higher_hz = prominent_peak_hz(
        psd, kHigherModeCut * f0, 0.45 * fs, r.line_frequency_hz, 2.0 * psd.resolution_hz);
    const auto level_at = [&](double f) {
      const auto k = static_cast<std::size_t>(std::lround(f / psd.resolution_hz));
      return psd.psd[std::min(k, psd.psd.size() - 1)];
    };
    if (higher_hz > 0.0 && peak_prominence(psd, higher_hz) > kHigherModeProminence &&
        level_at(higher_hz) > kHigherModeLevel * level_at(f0)) {
      extended = zero_phase_lowpass(extended, kHigherModeCut * f0, fs, 8);
    }
  }
  // A lower motion than the mode (a strike's transient) would hold the first windows of the
  // per-cycle curves and the first crests; a high-pass at f0 / 1.6 removes it where the spectrum
  // of the decay below the cut holds a good share of the mode band's power. The spectrum is that
  // of the extended segment: a hold before the release is not in it, and the decay's own start is
  // continued by the model, not cut. Its start-up, too, lands in the extensions.
  bool lower_motion_removed = false;
  {
    const double cut = f0 / kHigherModeCut;
    std::size_t length = extended.size();
    while (length > 8 * extended.size() / 9 && fast_fft_length(length) != length) --length;
    const PowerSpectrum decay_psd =
        welch_psd(extended, fs, length, 0.0, SpectralWindow::kRectangular);
    double below = 0.0, around = 0.0;
    for (std::size_t k = 0; k < decay_psd.psd.size(); ++k) {
      const double f = decay_psd.frequency_hz[k];
      if (f >= f_min && f < cut) below += decay_psd.psd[k];
      if (f >= cut && f <= kHigherModeCut * f0) around += decay_psd.psd[k];
    }
    if (cut > f_min && around > 0.0 && below > kLowerMotionShare * around) {
      extended = filtfilt(butterworth_highpass(8, cut, fs), extended);
      lower_motion_removed = true;
    }
  }
  // The model extensions already keep the Hilbert wrap away from the record: a short mirror
  // suffices.
  hvd_options.analytic.mirror_samples = extension;
  HvdResult decomposition = hvd(extended, fs, hvd_options);
  for (HvdComponent& c : decomposition.components) {
    const auto first = static_cast<std::ptrdiff_t>(extension);
    const auto last = static_cast<std::ptrdiff_t>(extension + clean_segment.size());
    c.amplitude = {c.amplitude.begin() + first, c.amplitude.begin() + last};
    c.frequency_hz = {c.frequency_hz.begin() + first, c.frequency_hz.begin() + last};
    c.phase_rad = {c.phase_rad.begin() + first, c.phase_rad.begin() + last};
    c.signal = {c.signal.begin() + first, c.signal.begin() + last};
  }
  if (!decomposition.components.empty()) {
    const HvdComponent& c = decomposition.components.front();
    const FreevibCurves curves = freevib(c.amplitude, c.frequency_hz, fs, {hvd_options.cutoff_hz});
    const double phase0 = c.phase_rad.front();
    std::vector<DecayCycle> cycles_all;
    double sum_t = 0, sum_a = 0, sum_f = 0, sum_h = 0, sum_w0 = 0;
    std::size_t count = 0;
    long current = 0;
    for (std::size_t k = 0; k < clean_segment.size(); ++k) {
      const long index =
          static_cast<long>(std::floor((c.phase_rad[k] - phase0) / (2.0 * std::numbers::pi)));
      if (index != current && count > 0) {
        const double m = static_cast<double>(count);
        cycles_all.push_back({cycles_all.size(),
                              r.start_time_s + sum_t / m,
                              sum_a / m,
                              sum_f / m,
                              sum_w0 > 0.0 ? sum_h / sum_w0 : 0.0});
        sum_t = sum_a = sum_f = sum_h = sum_w0 = 0.0;
        count = 0;
      }
      current = index;
      sum_t += static_cast<double>(k) / fs;
      sum_a += c.amplitude[k];
      sum_f += curves.natural_frequency_hz[k];
      sum_h += curves.damping_1_s[k];
      sum_w0 += 2.0 * std::numbers::pi * curves.natural_frequency_hz[k];
      ++count;
    }
    // The last, partial cycle is dropped with the trimmed ones.
    // Cycles whose envelope has sunk into the noise carry no information: stop before them.
    const double floor = options.noise_floor_factor * r.noise_floor;
    const auto drowned =
        std::find_if(cycles_all.begin(), cycles_all.end(), [floor](const DecayCycle& cycle) {
          return cycle.amplitude < floor;
        });
    cycles_all.erase(drowned, cycles_all.end());
    const std::size_t trim = static_cast<std::size_t>(std::max(options.trim_cycles, 0));
    std::vector<DecayCycle> freevib_cycles;
    if (cycles_all.size() > 2 * trim) {
      freevib_cycles.assign(cycles_all.begin() + static_cast<std::ptrdiff_t>(trim),
                            cycles_all.end() - static_cast<std::ptrdiff_t>(trim));
    }
    // The scalar FREEVIB estimates leave out the cycles that its filters' start-up still reaches:
    // after an impact start, zeta is 2.6 % off with three cycles dropped and 0.0 % with six.
    double w_sum = 0, zeta_sum = 0, f_sum = 0;
    std::size_t head_cycles = std::max<std::size_t>(trim, kFreevibStartCycles);
    if (freevib_cycles.empty() || freevib_cycles.back().cycle < head_cycles)
      head_cycles = 0;  // a short decay
    // Its standard error by batch means: the per-cycle values are smoothed over a few cycles and
    // so correlated; means over blocks of kFreevibBlockCycles cycles are nearly independent.
    std::vector<std::pair<double, double>> blocks;  // (weight, weighted sum of zeta)
    std::size_t in_block = 0;
    for (const DecayCycle& cycle : freevib_cycles) {
      if (cycle.cycle < head_cycles) continue;
      const double w = cycle.amplitude * cycle.amplitude;
      w_sum += w;
      zeta_sum += w * cycle.damping_ratio;
      f_sum += w * cycle.natural_frequency_hz;
      if (in_block == 0) blocks.emplace_back(0.0, 0.0);
      blocks.back().first += w;
      blocks.back().second += w * cycle.damping_ratio;
      in_block = (in_block + 1) % kFreevibBlockCycles;
    }
    if (w_sum > 0.0) {
      r.damping_ratio_freevib = zeta_sum / w_sum;
      r.natural_frequency_hz_freevib = f_sum / w_sum;
      if (blocks.size() >= 3) {
        double scatter = 0.0;
        for (const auto& [block_weight, block_sum] : blocks) {
          const double d = block_sum / block_weight - r.damping_ratio_freevib;
          scatter += block_weight * block_weight * d * d;
        }
        const double block_count = static_cast<double>(blocks.size());
        r.damping_ratio_freevib_std_error =
            std::sqrt(block_count / (block_count - 1.0) * scatter) / w_sum;
      }
    }
    if (options.cycle_method == CycleMethod::kFreevib) r.per_cycle = std::move(freevib_cycles);
  }

  // 5b. The per-cycle curves by a local estimator, from the release on, on the segment as HVD saw
  // it (lines and offset removed, higher modes filtered out where there are any).
  if (options.cycle_method != CycleMethod::kFreevib) {
    const std::span<const double> filtered(extended.data() + extension, clean_segment.size());
    const double floor = options.noise_floor_factor * r.noise_floor;
    const double f_start = r.fit.damped_frequency_hz > 0.0 ? r.fit.damped_frequency_hz : f0;
    r.per_cycle =
        options.cycle_method == CycleMethod::kLocalFit
            ? local_fit_cycles(filtered, fs, f_start, {options.window_cycles, floor, noise_std})
            : crest_cycles(filtered, fs, f_start, floor);
    for (DecayCycle& c : r.per_cycle) c.time_s += r.start_time_s;
  }

  // 6. Peak-based log decrement on the cleaned segment.
  // Crests within 10x of the noise floor would bias the log-slope (ln of a noisy value); leave them
  // out.
  // Where a lower motion was filtered out, the crests are those of the filtered segment.
  const std::span<const double> crest_input =
      lower_motion_removed
          ? std::span<const double>(extended.data() + extension, clean_segment.size())
          : std::span<const double>(clean_segment);
  r.peaks = log_decrement(crest_input,
                          fs,
                          r.fit.damped_frequency_hz > 0.0 ? r.fit.damped_frequency_hz : f0,
                          0.0,
                          kCrestNoiseMultiple * r.noise_floor);
  r.damping_ratio_logdec = r.peaks.damping_ratio;
  r.natural_frequency_hz_logdec = r.peaks.natural_frequency_hz;

  r.damping_ratio_std_error = viscous_decay_std_errors(segment, fs, r.fit, noise_std).damping_ratio;
  r.damping_ratio_logdec_std_error = r.peaks.damping_ratio_std_error;
  compare_estimators(r);

  r.status =
      r.fit.status == FitStatus::kConverged ? DecayStatus::kOk : DecayStatus::kFitNotConverged;
  if (r.status != DecayStatus::kOk) r.message = "least-squares fit: " + r.fit.message;
  return r;
}

// Every amplitude of a result times 2^e (exact: a power of two changes no digit).
void scale_amplitudes(FreeDecayResult& r, int e) {
  const auto up = [e](double& v) { v = std::ldexp(v, e); };
  up(r.noise_floor);
  up(r.initial_amplitude);
  for (DecayCycle& c : r.per_cycle) up(c.amplitude);
  up(r.fit.initial_amplitude);
  up(r.fit.cosine_amplitude);
  up(r.fit.sine_amplitude);
  up(r.fit.offset);
  up(r.fit.rms_residual);
  for (double& v : r.fit.line_cosine) up(v);
  for (double& v : r.fit.line_sine) up(v);
  for (double& v : r.peaks.peak_value) up(v);
}

}  // namespace

FreeDecayResult analyze_free_decay(std::span<const double> x,
                                   double sample_rate_hz,
                                   double start_time_s,
                                   const FreeDecayOptions& options) {
  DAMPRIG_CHECK(sample_rate_hz > 0.0, "sample rate ", sample_rate_hz, " Hz must be positive");
  DAMPRIG_CHECK(std::all_of(x.begin(), x.end(), [](double v) { return std::isfinite(v); }),
                "record holds non-finite samples");
  // At unit scale (unit_scale.hpp), the amplitudes scaled back: the same numbers in any unit.
  const int e = unit_exponent(x);
  FreeDecayResult r =
      e == 0 ? analyze_unit_record(x, sample_rate_hz, start_time_s, options, 0)
             : analyze_unit_record(
                   scaled_by_power_of_two(x, -e), sample_rate_hz, start_time_s, options, e);
  if (e != 0) scale_amplitudes(r, e);
  // A sensor that saturates flattens its crests: the cycles whose windows hold clipped samples say
  // nothing of the damping, and are left out of the curves.
  const double f0 = r.natural_frequency_hz > 0.0 ? r.natural_frequency_hz : r.dominant_frequency_hz;
  const std::vector<std::size_t> clipped =
      f0 > 0.0 ? clipped_samples(x, static_cast<std::size_t>(0.5 * sample_rate_hz / f0))
               : std::vector<std::size_t>{};
  r.clipped_samples = clipped.size();
  if (!clipped.empty() && !r.per_cycle.empty()) {
    const double half_window = 0.5 * std::max(1.0, options.window_cycles) / f0;
    std::vector<DecayCycle> kept;
    for (const DecayCycle& c : r.per_cycle) {
      const double from = (c.time_s - half_window - start_time_s) * sample_rate_hz;
      const double to = (c.time_s + half_window - start_time_s) * sample_rate_hz;
      const auto it = std::lower_bound(
          clipped.begin(), clipped.end(), static_cast<std::size_t>(std::max(0.0, from)));
      const bool hit = it != clipped.end() && static_cast<double>(*it) <= to;
      if (hit) {
        ++r.clipped_cycles;
      } else {
        kept.push_back(c);
      }
    }
    r.per_cycle = std::move(kept);
  }
  return r;
}

std::vector<std::size_t> clipped_samples(std::span<const double> x, std::size_t longest_run) {
  std::vector<std::size_t> out;
  if (x.size() < 3) return out;
  const auto [low_it, high_it] = std::minmax_element(x.begin(), x.end());
  const double low = *low_it, high = *high_it;
  const double band = kClipBand * (high - low);
  if (!(band > 0.0)) return out;
  // Runs of kClipRun or more samples within the band of either extreme.
  const auto at_extreme = [&](double v) { return v >= high - band || v <= low + band; };
  std::size_t k = 0;
  while (k < x.size()) {
    if (!at_extreme(x[k])) {
      ++k;
      continue;
    }
    std::size_t end = k;
    const bool top = x[k] >= high - band;
    while (end < x.size() && (top ? x[end] >= high - band : x[end] <= low + band)) ++end;
    // Flat, not merely near the extreme: a smooth crest sampled finely has three samples within
    // 0.1 % of its peak, a saturated sensor repeats one value.
    const auto [run_low, run_high] = std::minmax_element(
        x.begin() + static_cast<std::ptrdiff_t>(k), x.begin() + static_cast<std::ptrdiff_t>(end));
    const bool flat = *run_high - *run_low <= kClipFlatness * (high - low);
    if (end - k >= kClipRun && end - k <= longest_run && flat) {
      for (std::size_t j = k; j < end; ++j) out.push_back(j);
    }
    k = end;
  }
  return out;
}

}  // namespace damprig::reduce
