#include "damprig/rig/segmentation.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "damprig/core/error.hpp"
#include "damprig/reduce/analytic_signal.hpp"
#include "damprig/reduce/spectrum.hpp"
#include "damprig/reduce/zero_phase_filter.hpp"

namespace damprig::rig {

std::vector<DecaySegment> segment_decays(std::span<const double> x,
                                         double fs,
                                         const SegmentationOptions& options) {
  std::vector<DecaySegment> segments;
  const std::size_t n = x.size();
  if (n < 64) return segments;
  double f0 = options.expected_frequency_hz;
  if (f0 <= 0.0) {
    std::vector<double> centred(x.begin(), x.end());
    const double mean =
        std::accumulate(centred.begin(), centred.end(), 0.0) / static_cast<double>(n);
    for (double& v : centred) v -= mean;
    std::size_t length = n;
    while (length > 8 * n / 9 && reduce::fast_fft_length(length) != length) --length;
    const auto psd =
        reduce::welch_psd(centred, fs, length, 0.0, reduce::SpectralWindow::kRectangular);
    f0 = reduce::prominent_peak_hz(psd, 3.0 * fs / static_cast<double>(n), 0.45 * fs);
  }
  // A band of f0 / 2 .. 1.5 f0 needs f0 / 2 below 0.45 fs (an expected frequency beyond the
  // record's Nyquist frequency finds nothing).
  if (f0 <= 0.0 || 0.5 * f0 >= 0.45 * fs) return segments;
  const auto band = reduce::zero_phase_bandpass(x, 0.5 * f0, std::min(1.5 * f0, 0.45 * fs), fs);
  const auto envelope =
      reduce::zero_phase_lowpass(reduce::instantaneous_amplitude(reduce::analytic_signal(
                                     band, {reduce::EndTreatment::kMirror, 0})),
                                 0.25 * f0,
                                 fs);
  std::vector<double> sorted = envelope;
  const auto tenth = static_cast<std::ptrdiff_t>(sorted.size() / 10);
  std::nth_element(sorted.begin(), sorted.begin() + tenth, sorted.end());
  // The floor is the envelope's 10th percentile (a record that holds mostly cam holds), or the
  // in-band level of the white noise (median absolute second difference) when that is lower (a
  // record that is mostly decay, as a DEM run).
  const double noise = reduce::white_noise_std(x) * std::sqrt(2.0 * f0 / fs) * 1.25;
  const double floor = std::min(sorted[static_cast<std::size_t>(tenth)], noise);
  const double peak = *std::max_element(envelope.begin(), envelope.end());
  // A record that does not vibrate (a bridge that never left zero: a constant tip offset) has an
  // envelope of rounding noise only; against a floor of zero that noise made a 'decay'.
  double level = 0.0;
  for (const double v : x) level = std::max(level, std::abs(v));
  if (!(peak > 1e-12 * level)) return segments;
  // At least a tenth of the largest envelope, so that a slowly decaying tail does not merge decays.
  const double threshold = std::max(options.threshold_factor * floor, 0.05 * peak);
  const auto period = static_cast<std::size_t>(std::ceil(fs / f0));

  // Peak-to-peak of the raw record over [from, to).
  const auto swing = [&x](std::size_t from, std::size_t to) {
    const auto [low, high] = std::minmax_element(x.begin() + static_cast<std::ptrdiff_t>(from),
                                                 x.begin() + static_cast<std::ptrdiff_t>(to));
    return *high - *low;
  };
  // Whether the raw record oscillates over [from, to): about its least-squares line, it crosses
  // from above +threshold / 2 to below -threshold / 2 (or back) at least twice. A cam moving the
  // tip (a ramp back to the hold after a catch) swings as much, but monotonically, and does not
  // count.
  const auto oscillates = [&x, threshold](std::size_t from, std::size_t to) {
    const auto m = static_cast<double>(to - from);
    if (to <= from + 2) return false;
    double st = 0.0, sx = 0.0, stt = 0.0, stx = 0.0;
    for (std::size_t i = from; i < to; ++i) {
      const double t = static_cast<double>(i - from);
      st += t;
      sx += x[i];
      stt += t * t;
      stx += t * x[i];
    }
    const double slope = (m * stx - st * sx) / (m * stt - st * st);
    const double intercept = (sx - slope * st) / m;
    int side = 0;
    int crossings = 0;
    for (std::size_t i = from; i < to; ++i) {
      const double r = x[i] - intercept - slope * static_cast<double>(i - from);
      const int now = r > 0.5 * threshold ? 1 : r < -0.5 * threshold ? -1 : 0;
      if (now != 0 && side != 0 && now != side) ++crossings;
      if (now != 0) side = now;
    }
    return crossings >= 2;
  };
  std::size_t k = 0;
  while (k < n) {
    while (k < n && envelope[k] < threshold) ++k;
    if (k >= n) break;
    const std::size_t rise = k;
    while (k < n && envelope[k] >= threshold) ++k;
    std::size_t fall = k - 1;
    // The smoothed envelope's end effects can drop it below the threshold in the record's last two
    // periods: a run that gets there ran to the end (it was not caught).
    // (The raw record is judged there, by its swing over the last period and its oscillation over
    // the last two: the band-passed one has end effects of its own, and a cam bringing the tip back
    // after a catch swings without oscillating.)
    if (fall + 1 < n && fall + 1 + 2 * period >= n &&
        swing(fall + 1 - std::min(fall + 1, period), n) > 2.0 * threshold &&
        oscillates(n - std::min(n, 2 * period), n)) {
      fall = n - 1;
    }
    // Likewise at the start: a record that swings by more than the threshold's double within its
    // first period begins while the tip vibrates, whatever the envelope's start-up says.
    const bool vibrating_at_start =
        rise == 0 || (rise <= 2 * period && swing(0, std::min(n, period)) > 2.0 * threshold);
    DecaySegment s;
    // One period of margin before the release. The smoothed envelope falls a few periods after a
    // cam catch (an abrupt, forced end) has begun: stop four periods short of the fall.
    s.first = rise > period ? rise - period : 0;
    // A decay that runs to the record's end (a DEM run, a truncated recording) had no catch: keep
    // all of it.
    s.last = fall + 1 < n && fall > s.first + 5 * period ? fall - 4 * period : fall;
    const double cycles = static_cast<double>(fall - rise) * f0 / fs;
    if (vibrating_at_start) {
      s.accepted = false;
      s.reason = "partial: vibrating when the recording starts";
    } else if (fall + 1 >= n && cycles >= options.min_cycles) {
      s.reason = "truncated: still vibrating when the recording ends (analysed)";
    } else if (fall + 1 >= n) {
      s.accepted = false;
      s.reason = "partial: still vibrating when the recording ends";
    } else if (cycles < options.min_cycles) {
      s.accepted = false;
      s.reason = damprig::detail::message("only ", cycles, " cycles above the threshold");
    }
    segments.push_back(s);
  }
  return segments;
}

}  // namespace damprig::rig
