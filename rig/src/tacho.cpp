#include "damprig/rig/tacho.hpp"

#include <algorithm>
#include <cmath>

#include "damprig/core/error.hpp"
#include "damprig/reduce/spectrum.hpp"

namespace damprig::rig {
namespace {

// A pulse must rise this many noise standard deviations above the baseline (the extremes of
// Gaussian noise over a million samples reach about +-5 sigma).
constexpr double kPulseOverNoise = 20.0;

double percentile(std::vector<double> v, double p) {
  const auto k = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

TachoPulses tacho_pulses(std::span<const double> tacho, double fs, const std::string& source) {
  TachoPulses out;
  if (tacho.size() < 4)
    throw Error(damprig::detail::message(source, ": the tacho channel is too short"));
  if (!std::all_of(tacho.begin(), tacho.end(), [](double v) { return std::isfinite(v); })) {
    throw Error(damprig::detail::message(source, ": the tacho channel holds non-finite samples"));
  }
  std::vector<double> values(tacho.begin(), tacho.end());
  const double low = percentile(values, 0.05), high = percentile(values, 0.99);
  // The noise of the channel: the flat tops and bottoms of a pulse train add nothing to it.
  const double noise = reduce::white_noise_std(tacho);
  out.noise_v = noise;
  const double peak = *std::max_element(tacho.begin(), tacho.end());
  // At standstill the channel is noise about a constant level (or flat): no pulse stands above it.
  if (!(std::max(high, peak) - low > kPulseOverNoise * noise)) {
    out.standstill = true;
    return out;
  }
  // A pulse train with a small duty cycle: the 99th percentile is the pulse level only if pulses
  // occupy at least 1 % of the record; otherwise use the maximum.
  const double top = std::max(high, *std::max_element(tacho.begin(), tacho.end()));
  const double level = 0.5 * (low + top);
  const double band = 0.25 * (top - low);
  std::vector<double> raw;
  bool armed = true;
  for (std::size_t k = 1; k < tacho.size(); ++k) {
    if (armed && tacho[k - 1] < level && tacho[k] >= level) {
      const double fraction = (level - tacho[k - 1]) / (tacho[k] - tacho[k - 1]);
      raw.push_back((static_cast<double>(k - 1) + fraction) / fs);
      armed = false;
    }
    if (!armed && tacho[k] < level - band) armed = true;
  }
  if (raw.size() < 2) {
    throw Error(
        damprig::detail::message(source,
                                 ": the tacho channel has ",
                                 raw.size(),
                                 " pulse(s); at least two are needed for the rotation speed"));
  }
  std::vector<double> intervals;
  for (std::size_t i = 1; i < raw.size(); ++i) intervals.push_back(raw[i] - raw[i - 1]);
  const double median = percentile(intervals, 0.5);
  out.time_s.push_back(raw[0]);
  out.revolutions.push_back(0);
  for (std::size_t i = 1; i < raw.size(); ++i) {
    const double interval = raw[i] - out.time_s.back();
    if (interval < 0.7 * median) {  // doubled pulse (a missing one shows as ~2x)
      ++out.doubled;
      continue;
    }
    const int turns = std::max(1, static_cast<int>(std::lround(interval / median)));
    out.missing += turns - 1;
    out.time_s.push_back(raw[i]);
    out.revolutions.push_back(out.revolutions.back() + turns);
  }
  return out;
}

double rotation_speed_rev_s(const TachoPulses& pulses, double from_s, double to_s) {
  if (pulses.standstill) return 0.0;
  std::size_t first = pulses.time_s.size(), last = 0;
  for (std::size_t i = 0; i < pulses.time_s.size(); ++i) {
    if (pulses.time_s[i] >= from_s && pulses.time_s[i] <= to_s) {
      first = std::min(first, i);
      last = std::max(last, i);
    }
  }
  if (first >= pulses.time_s.size() || last <= first) {
    first = 0;
    last = pulses.time_s.size() - 1;
  }
  return (pulses.revolutions[last] - pulses.revolutions[first]) /
         (pulses.time_s[last] - pulses.time_s[first]);
}

}  // namespace damprig::rig
