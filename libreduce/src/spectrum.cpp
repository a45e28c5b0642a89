#include "damprig/reduce/spectrum.hpp"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <numeric>

#include "damprig/core/error.hpp"
#include "fftw_plan_cache.hpp"

namespace damprig::reduce {

PowerSpectrum welch_psd(std::span<const double> x,
                        double sample_rate_hz,
                        std::size_t segment_length,
                        double overlap,
                        SpectralWindow window_kind) {
  DAMPRIG_CHECK(sample_rate_hz > 0.0, "sample rate ", sample_rate_hz, " Hz must be positive");
  DAMPRIG_CHECK(segment_length >= 8 && segment_length <= x.size(),
                "segment length ",
                segment_length,
                " must lie in 8..",
                x.size());
  DAMPRIG_CHECK(overlap >= 0.0 && overlap < 1.0, "overlap ", overlap, " must lie in [0, 1)");
  const std::size_t m = segment_length;
  const std::size_t step = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::lround(static_cast<double>(m) * (1.0 - overlap))));

  std::vector<double> window(m, 1.0);
  for (std::size_t k = 0; k < m && window_kind == SpectralWindow::kHann; ++k) {
    // Periodic Hann window (the usual choice for spectral estimation).
    window[k] = 0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * static_cast<double>(k) /
                                     static_cast<double>(m));
  }
  const double window_power = std::inner_product(window.begin(), window.end(), window.begin(), 0.0);

  const std::size_t bins = m / 2 + 1;
  PowerSpectrum out;
  out.resolution_hz = sample_rate_hz / static_cast<double>(m);
  out.frequency_hz.resize(bins);
  out.psd.assign(bins, 0.0);
  for (std::size_t k = 0; k < bins; ++k)
    out.frequency_hz[k] = static_cast<double>(k) * out.resolution_hz;

  std::vector<double> segment(m);
  std::vector<std::complex<double>> spectrum(bins);
  auto* spectrum_ptr = reinterpret_cast<fftw_complex*>(spectrum.data());
  const fftw_plan plan = detail::real_to_complex_plan(m, segment.data(), spectrum_ptr);
  std::size_t segments = 0;
  for (std::size_t start = 0; start + m <= x.size(); start += step) {
    const double mean = std::accumulate(x.begin() + static_cast<std::ptrdiff_t>(start),
                                        x.begin() + static_cast<std::ptrdiff_t>(start + m),
                                        0.0) /
                        static_cast<double>(m);
    for (std::size_t k = 0; k < m; ++k) segment[k] = (x[start + k] - mean) * window[k];
    fftw_execute_dft_r2c(plan, segment.data(), spectrum_ptr);
    for (std::size_t k = 0; k < bins; ++k) out.psd[k] += std::norm(spectrum[k]);
    ++segments;
  }
  // Density scaling, one-sided: double every bin but DC and (even m) Nyquist.
  const double scale = 1.0 / (sample_rate_hz * window_power * static_cast<double>(segments));
  for (std::size_t k = 0; k < bins; ++k) {
    const bool single = (k == 0) || (m % 2 == 0 && k == bins - 1);
    out.psd[k] *= single ? scale : 2.0 * scale;
  }
  return out;
}

namespace {

bool is_excluded(double f, std::span<const double> exclude_hz, double width_hz) {
  for (double e : exclude_hz) {
    if (std::abs(f - e) <= width_hz) return true;
  }
  return false;
}

// Parabola through the log-PSD of bin k and its neighbours.
double refine_peak(const PowerSpectrum& spectrum, std::size_t k) {
  const auto& p = spectrum.psd;
  const double left = std::log(std::max(p[k - 1], 1e-300));
  const double centre = std::log(std::max(p[k], 1e-300));
  const double right = std::log(std::max(p[k + 1], 1e-300));
  const double curvature = left - 2.0 * centre + right;
  double offset = 0.0;
  if (curvature < 0.0) offset = std::clamp(0.5 * (left - right) / curvature, -0.5, 0.5);
  return spectrum.frequency_hz[k] + offset * spectrum.resolution_hz;
}

// PSD of bin k over the median PSD of the octave [f/sqrt 2, f sqrt 2] around it.
double prominence_of_bin(const PowerSpectrum& spectrum, std::size_t k) {
  const auto& f = spectrum.frequency_hz;
  const double low = f[k] / std::sqrt(2.0), high = f[k] * std::sqrt(2.0);
  std::vector<double> octave;
  for (std::size_t j = 1; j < f.size(); ++j) {
    if (f[j] >= low && f[j] <= high) octave.push_back(spectrum.psd[j]);
  }
  if (octave.empty()) return 0.0;
  auto middle = octave.begin() + static_cast<std::ptrdiff_t>(octave.size() / 2);
  std::nth_element(octave.begin(), middle, octave.end());
  return spectrum.psd[k] / std::max(*middle, 1e-300);
}

}  // namespace

double white_noise_std(std::span<const double> x) {
  if (x.size() < 3) return 0.0;
  std::vector<double> d;
  d.reserve(x.size() - 2);
  for (std::size_t k = 1; k + 1 < x.size(); ++k)
    d.push_back(std::abs(x[k + 1] - 2.0 * x[k] + x[k - 1]));
  const auto middle = d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2);
  std::nth_element(d.begin(), middle, d.end());
  return 1.4826 * *middle / std::sqrt(6.0);
}

double peak_prominence(const PowerSpectrum& spectrum, double frequency_hz) {
  if (spectrum.frequency_hz.size() < 3 || spectrum.resolution_hz <= 0.0) return 0.0;
  const auto k =
      static_cast<std::size_t>(std::clamp(std::round(frequency_hz / spectrum.resolution_hz),
                                          1.0,
                                          static_cast<double>(spectrum.frequency_hz.size() - 2)));
  return prominence_of_bin(spectrum, k);
}

double spectral_peak_hz(const PowerSpectrum& spectrum,
                        double min_hz,
                        double max_hz,
                        std::span<const double> exclude_hz,
                        double exclude_width_hz) {
  const auto& f = spectrum.frequency_hz;
  const auto& p = spectrum.psd;
  std::size_t best = 0;
  double best_value = -1.0;
  for (std::size_t k = 1; k + 1 < f.size(); ++k) {
    if (f[k] < min_hz || f[k] > max_hz || is_excluded(f[k], exclude_hz, exclude_width_hz)) continue;
    if (p[k] > best_value) {
      best_value = p[k];
      best = k;
    }
  }
  if (best == 0 || best_value <= 0.0) return 0.0;
  return refine_peak(spectrum, best);
}

// A maximum this many times above the median PSD of its octave is a resonance, not noise or
// leakage.
constexpr double kResonanceProminence = 30.0;

double prominent_peak_hz(const PowerSpectrum& spectrum,
                         double min_hz,
                         double max_hz,
                         std::span<const double> exclude_hz,
                         double exclude_width_hz,
                         double power_weight_exponent) {
  const auto& f = spectrum.frequency_hz;
  const auto& p = spectrum.psd;
  std::vector<std::size_t> maxima;
  double largest = 0.0;
  for (std::size_t k = 1; k + 1 < f.size(); ++k) {
    if (f[k] < min_hz || f[k] > max_hz || is_excluded(f[k], exclude_hz, exclude_width_hz)) continue;
    if (p[k] >= p[k - 1] && p[k] > p[k + 1]) {
      maxima.push_back(k);
      largest = std::max(largest, p[k]);
    }
  }
  // Only the 32 highest maxima are scored: the octave medians would otherwise cost O(bins^2) on a
  // long noisy periodogram.
  constexpr std::size_t kCandidates = 32;
  if (maxima.size() > kCandidates) {
    std::partial_sort(maxima.begin(),
                      maxima.begin() + kCandidates,
                      maxima.end(),
                      [&p](std::size_t a, std::size_t b) { return p[a] > p[b]; });
    maxima.resize(kCandidates);
  }
  // Of the maxima that are resonances (kResonanceProminence times their octave's median), the one
  // of most power: the dominant mode, not a weaker mode that happens to stand in a quieter octave.
  // Where none is (short or noisy records), the most prominent maximum.
  std::size_t best = 0, strongest = 0;
  double best_score = -1.0;
  for (std::size_t k : maxima) {
    if (p[k] < 1e-3 * largest) continue;
    const double score = prominence_of_bin(spectrum, k);
    if (score > best_score) {
      best_score = score;
      best = k;
    }
    const auto weighted = [&](std::size_t bin) {
      return p[bin] * std::pow(f[bin], -power_weight_exponent);
    };
    if (score >= kResonanceProminence && (strongest == 0 || weighted(k) > weighted(strongest)))
      strongest = k;
  }
  if (strongest != 0) best = strongest;
  if (best == 0) return 0.0;
  return refine_peak(spectrum, best);
}

}  // namespace damprig::reduce
