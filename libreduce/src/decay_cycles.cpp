#include "damprig/reduce/decay_cycles.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "damprig/core/error.hpp"
#include "damprig/reduce/viscous_decay_fit.hpp"

namespace damprig::reduce {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Fewer samples than this in a window leave the five fit parameters poorly determined.
constexpr std::size_t kMinWindowSamples = 12;
// Windows at the start that may be passed over for a frequency off the decay's or an implausible
// damping, and that damping.
constexpr std::size_t kSkippedStart = 3;
constexpr double kMaxStartDamping = 0.3;

}  // namespace

std::vector<DecayCycle> local_fit_cycles(std::span<const double> x,
                                         double fs,
                                         double frequency_hz,
                                         const LocalFitOptions& options) {
  DAMPRIG_CHECK(fs > 0.0 && frequency_hz > 0.0,
                "sample rate ",
                fs,
                " Hz and frequency ",
                frequency_hz,
                " Hz must be positive");
  DAMPRIG_CHECK(
      options.window_cycles > 0.0, "window of ", options.window_cycles, " cycles must be positive");
  std::vector<DecayCycle> cycles;
  double f_d = frequency_hz;
  double sigma = 0.0;
  double start = 0.0;  // window start [samples], fractional
  for (std::size_t cycle = 0;; ++cycle) {
    const auto first = static_cast<std::size_t>(std::lround(start));
    const auto length = std::max(
        kMinWindowSamples, static_cast<std::size_t>(std::lround(options.window_cycles * fs / f_d)));
    if (first + length > x.size()) break;
    const ViscousDecayFit fit = fit_viscous_decay(x.subspan(first, length), fs, {sigma, f_d});
    if (fit.status == FitStatus::kFailed || !(fit.damped_frequency_hz > 0.0)) break;
    const double half = 0.5 * static_cast<double>(length - 1) / fs;
    const double amplitude = fit.initial_amplitude * std::exp(-fit.decay_rate_1_s * half);
    const double end_amplitude = fit.initial_amplitude * std::exp(-fit.decay_rate_1_s * 2.0 * half);
    if (end_amplitude < options.min_amplitude) break;
    // A window that has reached the end of a Coulomb decay (stuck) fits no oscillation: its
    // frequency leaves the neighbourhood of the previous one. Before the first cycle is kept, a
    // window off the decay's own frequency by a tenth or damped beyond kMaxStartDamping (a strike's
    // transient over the first cycles) is passed over, at most kSkippedStart of them, and seeds no
    // later fit.
    if (cycles.empty() && cycle < kSkippedStart &&
        (std::abs(fit.damped_frequency_hz - frequency_hz) > 0.1 * frequency_hz ||
         !(fit.damping_ratio < kMaxStartDamping))) {
      start += fs / frequency_hz;
      continue;
    }
    if (std::abs(fit.damped_frequency_hz - f_d) > 0.25 * f_d) break;
    const ViscousDecayErrors errors =
        viscous_decay_std_errors(x.subspan(first, length), fs, fit, options.noise_std);
    cycles.push_back({cycle,
                      static_cast<double>(first) / fs + half,
                      amplitude,
                      fit.natural_frequency_hz,
                      fit.damping_ratio,
                      errors.natural_frequency_hz,
                      errors.damping_ratio});
    f_d = fit.damped_frequency_hz;
    sigma = fit.decay_rate_1_s;
    start += fs / f_d;
  }
  return cycles;
}

std::vector<DecayCycle> crest_cycles(std::span<const double> x,
                                     double fs,
                                     double frequency_hz,
                                     double min_amplitude) {
  DAMPRIG_CHECK(fs > 0.0 && frequency_hz > 0.0,
                "sample rate ",
                fs,
                " Hz and frequency ",
                frequency_hz,
                " Hz must be positive");
  // Crests: the extreme sample between two sign changes, refined by a parabola. Half cycles shorter
  // than a quarter period are noise around a crossing and are merged into their neighbour.
  struct Crest {
    double time_s, value;
  };
  std::vector<Crest> crests;
  const double min_half = 0.25 * fs / frequency_hz;
  std::size_t k = 0;
  while (k < x.size()) {
    const bool positive = x[k] >= 0.0;
    std::size_t best = k;
    std::size_t j = k;
    while (j < x.size()) {
      const bool same = (x[j] >= 0.0) == positive;
      if (!same) {
        // Look ahead: a brief excursion to the other side is noise.
        std::size_t back = j;
        while (back < x.size() && (x[back] >= 0.0) != positive &&
               static_cast<double>(back - j) < min_half)
          ++back;
        if (back >= x.size() || static_cast<double>(back - j) >= min_half) break;
        j = back;
        continue;
      }
      if (std::abs(x[j]) > std::abs(x[best])) best = j;
      ++j;
    }
    if (j >= x.size()) break;  // the last half cycle is cut by the record's end
    if (k > 0 && best > 0 && best + 1 < x.size()) {
      const double ym = x[best - 1], y0 = x[best], yp = x[best + 1];
      const double curvature = ym - 2.0 * y0 + yp;
      const double shift =
          curvature != 0.0 ? std::clamp(0.5 * (ym - yp) / curvature, -0.5, 0.5) : 0.0;
      crests.push_back({(static_cast<double>(best) + shift) / fs, y0 - 0.25 * (ym - yp) * shift});
    } else if (k == 0) {
      crests.push_back({static_cast<double>(best) / fs, x[best]});  // the release itself
    }
    k = j;
  }
  std::vector<DecayCycle> cycles;
  // Half-cycle j uses swings s_j = |c_j - c_j+1| and s_j+1; one cycle point averages two half
  // cycles.
  std::size_t cycle = 0;
  for (std::size_t j = 0; j + 4 < crests.size(); j += 2, ++cycle) {
    double amplitude = 0.0, zeta = 0.0, f = 0.0;
    for (std::size_t h = j; h < j + 2; ++h) {
      const double s0 = std::abs(crests[h].value - crests[h + 1].value);
      const double s1 = std::abs(crests[h + 1].value - crests[h + 2].value);
      const double delta = std::log(s0 / s1);
      const double z = delta / std::sqrt(std::numbers::pi * std::numbers::pi + delta * delta);
      const double f_d = 1.0 / (crests[h + 2].time_s - crests[h].time_s);
      amplitude += 0.5 * 0.25 * (s0 + s1);
      zeta += 0.5 * z;
      f += 0.5 * f_d / std::sqrt(std::max(1e-12, 1.0 - z * z));
    }
    if (std::abs(crests[j + 4].value) < min_amplitude) break;
    cycles.push_back(
        {cycle, 0.5 * (crests[j + 1].time_s + crests[j + 2].time_s), amplitude, f, zeta});
  }
  return cycles;
}

std::size_t locate_release(std::span<const double> x,
                           double fs,
                           double frequency_hz,
                           double amplitude,
                           double threshold,
                           std::size_t from) {
  DAMPRIG_CHECK(fs > 0.0 && frequency_hz > 0.0,
                "sample rate ",
                fs,
                " Hz and frequency ",
                frequency_hz,
                " Hz must be positive");
  if (from >= x.size()) return from;
  const auto m = std::max<std::size_t>(3, static_cast<std::size_t>(fs / frequency_hz / 32.0));
  if (from + m >= x.size()) return from;
  std::vector<double> head(x.begin() + static_cast<std::ptrdiff_t>(from),
                           x.begin() + static_cast<std::ptrdiff_t>(from + m));
  std::nth_element(head.begin(), head.begin() + static_cast<std::ptrdiff_t>(m / 2), head.end());
  const double hold = head[m / 2];
  // Interpolated times [samples] at which |x - hold| first passes `level`; negative when never.
  const auto passage = [&](double level, std::size_t begin) {
    for (std::size_t k = std::max(begin, from + 1); k < x.size(); ++k) {
      const double d1 = std::abs(x[k] - hold);
      if (d1 > level) {
        const double d0 = std::abs(x[k - 1] - hold);
        return static_cast<double>(k - 1) +
               (d1 > d0 ? std::clamp((level - d0) / (d1 - d0), 0.0, 1.0) : 1.0);
      }
    }
    return -1.0;
  };
  if (std::abs(x[from] - hold) > threshold) return from;
  const double t1 = passage(threshold, from);
  if (t1 < 0.0 || !(amplitude > threshold)) return from;
  // Released from rest, |x - hold| = A (1 - cos omega t); after an impact, A sin omega t. Either is
  // close to c t^p near the release, and the passages through tau, 4 tau and 16 tau are then in
  // geometric progression about the release: t_r = (t1 t3 - t2^2) / (t1 + t3 - 2 t2).
  double release = t1 - std::acos(1.0 - threshold / amplitude) / (kTwoPi * frequency_hz) * fs;
  if (16.0 * threshold < 0.5 * amplitude) {
    const double t2 = passage(4.0 * threshold, static_cast<std::size_t>(t1));
    const double t3 = t2 < 0.0 ? -1.0 : passage(16.0 * threshold, static_cast<std::size_t>(t2));
    const double curvature = t1 + t3 - 2.0 * t2;
    if (t3 > 0.0 && curvature > 0.0) {
      const double geometric = (t1 * t3 - t2 * t2) / curvature;
      if (geometric <= t1 && geometric > t1 - (t2 - t1) * 4.0) release = geometric;
    }
  }
  return release <= static_cast<double>(from) ? from
                                              : static_cast<std::size_t>(std::lround(release));
}

}  // namespace damprig::reduce
