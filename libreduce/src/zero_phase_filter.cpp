#include "damprig/reduce/zero_phase_filter.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "damprig/core/error.hpp"

namespace damprig::reduce {
namespace {

enum class Band { kLow, kHigh };

std::vector<Biquad> butterworth(Band band, int order, double cutoff_hz, double sample_rate_hz) {
  DAMPRIG_CHECK(order >= 1 && order <= 16, "Butterworth order ", order, " must be in 1..16");
  DAMPRIG_CHECK(sample_rate_hz > 0.0, "sample rate ", sample_rate_hz, " Hz must be positive");
  DAMPRIG_CHECK(cutoff_hz > 0.0 && cutoff_hz < 0.5 * sample_rate_hz,
                "cut-off ",
                cutoff_hz,
                " Hz must lie between 0 and the Nyquist frequency ",
                0.5 * sample_rate_hz,
                " Hz");
  // Pre-warped analog cut-off, normalised by 2 fs: K = tan(pi fc / fs).
  const double k = std::tan(std::numbers::pi * cutoff_hz / sample_rate_hz);
  const double k2 = k * k;
  std::vector<Biquad> sections;
  for (int pair = 0; pair < order / 2; ++pair) {
    // Analog pole pair on the unit circle: s^2 + q s + 1 with q = 2 sin(pi (2 j + 1) / (2 n)).
    const double q = 2.0 * std::sin(std::numbers::pi * (2.0 * pair + 1.0) / (2.0 * order));
    const double a0 = 1.0 + q * k + k2;
    Biquad s;
    s.a1 = 2.0 * (k2 - 1.0) / a0;
    s.a2 = (1.0 - q * k + k2) / a0;
    if (band == Band::kLow) {
      s.b0 = k2 / a0;
      s.b1 = 2.0 * k2 / a0;
      s.b2 = k2 / a0;
    } else {
      s.b0 = 1.0 / a0;
      s.b1 = -2.0 / a0;
      s.b2 = 1.0 / a0;
    }
    sections.push_back(s);
  }
  if (order % 2 == 1) {
    const double a0 = 1.0 + k;
    Biquad s;
    s.a1 = (k - 1.0) / a0;
    if (band == Band::kLow) {
      s.b0 = k / a0;
      s.b1 = k / a0;
    } else {
      s.b0 = 1.0 / a0;
      s.b1 = -1.0 / a0;
    }
    sections.push_back(s);
  }
  return sections;
}

// One pass of the cascade over `data` in place (transposed direct form II), each section starting
// from its steady state for a constant input equal to data[0].
template <typename Value>
void filter_in_place(std::span<const Biquad> sections, std::vector<Value>& data) {
  if (data.empty()) return;
  Value level = data[0];
  for (const Biquad& s : sections) {
    const double dc_gain = (s.b0 + s.b1 + s.b2) / (1.0 + s.a1 + s.a2);
    const Value out0 = dc_gain * level;
    Value z2 = s.b2 * level - s.a2 * out0;
    Value z1 = out0 - s.b0 * level;
    for (Value& v : data) {
      const Value in = v;
      const Value out = s.b0 * in + z1;
      z1 = s.b1 * in - s.a1 * out + z2;
      z2 = s.b2 * in - s.a2 * out;
      v = out;
    }
    level = out0;
  }
}

template <typename Value>
std::vector<Value> filtfilt_impl(std::span<const Biquad> sections,
                                 std::span<const Value> x,
                                 std::size_t pad) {
  const std::size_t n = x.size();
  if (n == 0) return {};
  pad = std::min(pad, n - 1);
  // Odd reflection about the end points keeps the value and slope continuous at the joints.
  std::vector<Value> work;
  work.reserve(n + 2 * pad);
  for (std::size_t k = pad; k >= 1; --k) work.push_back(2.0 * x[0] - x[k]);
  work.insert(work.end(), x.begin(), x.end());
  for (std::size_t k = 1; k <= pad; ++k) work.push_back(2.0 * x[n - 1] - x[n - 1 - k]);
  filter_in_place(sections, work);
  std::reverse(work.begin(), work.end());
  filter_in_place(sections, work);
  std::reverse(work.begin(), work.end());
  // Trim the padding in place: a fresh vector of this size would cost page faults, not just a copy.
  work.erase(work.begin(), work.begin() + static_cast<std::ptrdiff_t>(pad));
  work.resize(n);
  return work;
}

// Padding long enough for the impulse response of a filter with the given lowest corner to decay.
std::size_t padding_for(double corner_hz, double sample_rate_hz, std::size_t sections) {
  const double samples = 6.0 * sample_rate_hz / corner_hz;
  return std::max<std::size_t>(6 * sections + 3, static_cast<std::size_t>(std::ceil(samples)));
}

// Padding used by filtfilt() when the caller gives only the sections: estimate the slowest pole.
std::size_t padding_for_sections(std::span<const Biquad> sections) {
  double slowest = 0.0;
  for (const Biquad& s : sections) {
    // Pole radius of z^2 + a1 z + a2: sqrt(a2) for a complex pair, the larger root otherwise.
    const double disc = s.a1 * s.a1 - 4.0 * s.a2;
    double radius = 0.0;
    if (disc < 0.0) {
      radius = std::sqrt(std::max(0.0, s.a2));
    } else {
      radius = std::max(std::abs(-s.a1 + std::sqrt(disc)), std::abs(-s.a1 - std::sqrt(disc))) / 2.0;
    }
    slowest = std::max(slowest, radius);
  }
  if (slowest <= 0.0 || slowest >= 1.0) return 6 * sections.size() + 3;
  // Samples for the slowest pole to decay by e^-6.
  const double samples = 6.0 / -std::log(slowest);
  return std::max<std::size_t>(6 * sections.size() + 3,
                               static_cast<std::size_t>(std::ceil(samples)));
}

}  // namespace

std::vector<Biquad> butterworth_lowpass(int order, double cutoff_hz, double sample_rate_hz) {
  return butterworth(Band::kLow, order, cutoff_hz, sample_rate_hz);
}

std::vector<Biquad> butterworth_highpass(int order, double cutoff_hz, double sample_rate_hz) {
  return butterworth(Band::kHigh, order, cutoff_hz, sample_rate_hz);
}

std::complex<double> frequency_response(std::span<const Biquad> sections,
                                        double frequency_hz,
                                        double sample_rate_hz) {
  const std::complex<double> z_inv =
      std::polar(1.0, -2.0 * std::numbers::pi * frequency_hz / sample_rate_hz);
  std::complex<double> h = 1.0;
  for (const Biquad& s : sections) {
    h *= (s.b0 + z_inv * (s.b1 + z_inv * s.b2)) / (1.0 + z_inv * (s.a1 + z_inv * s.a2));
  }
  return h;
}

std::vector<double> filtfilt(std::span<const Biquad> sections, std::span<const double> x) {
  return filtfilt_impl<double>(sections, x, padding_for_sections(sections));
}

std::vector<std::complex<double>> filtfilt(std::span<const Biquad> sections,
                                           std::span<const std::complex<double>> x) {
  return filtfilt_impl<std::complex<double>>(sections, x, padding_for_sections(sections));
}

std::vector<double> zero_phase_lowpass(std::span<const double> x,
                                       double cutoff_hz,
                                       double sample_rate_hz,
                                       int order) {
  const auto sections = butterworth_lowpass(order, cutoff_hz, sample_rate_hz);
  return filtfilt_impl<double>(
      sections, x, padding_for(cutoff_hz, sample_rate_hz, sections.size()));
}

std::vector<std::complex<double>> zero_phase_lowpass(std::span<const std::complex<double>> x,
                                                     double cutoff_hz,
                                                     double sample_rate_hz,
                                                     int order) {
  const auto sections = butterworth_lowpass(order, cutoff_hz, sample_rate_hz);
  return filtfilt_impl<std::complex<double>>(
      sections, x, padding_for(cutoff_hz, sample_rate_hz, sections.size()));
}

std::vector<double> zero_phase_bandpass(
    std::span<const double> x, double low_hz, double high_hz, double sample_rate_hz, int order) {
  DAMPRIG_CHECK(
      low_hz < high_hz, "band-pass edges ", low_hz, " Hz and ", high_hz, " Hz must be increasing");
  auto sections = butterworth_highpass(order, low_hz, sample_rate_hz);
  const auto lowpass = butterworth_lowpass(order, high_hz, sample_rate_hz);
  sections.insert(sections.end(), lowpass.begin(), lowpass.end());
  return filtfilt_impl<double>(sections, x, padding_for(low_hz, sample_rate_hz, sections.size()));
}

}  // namespace damprig::reduce
