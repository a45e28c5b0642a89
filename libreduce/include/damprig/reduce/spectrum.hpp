// Welch power spectral density and spectral peak search.
//
// The record is cut into segments of `segment_length` samples with the given overlap, each segment
// has its mean removed and a window applied (Hann by default), and the periodograms are averaged
// (Welch 1967). The result is one-sided and density-scaled: sum(psd) * df equals the mean square of
// the record (for a stationary record), so a unit-amplitude tone contributes 1/2 [unit^2] and white
// noise of variance s^2 gives a level of 2 s^2 / fs [unit^2/Hz].
//
// Known limits: a tone's peak is spread over the window's main lobe (4 bins for Hann); the
// frequency resolution is fs / segment_length.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace damprig::reduce {

enum class SpectralWindow {
  kHann,         // the usual choice for stationary records
  kRectangular,  // no taper: keeps a decay that starts at the segment's first sample
};

struct PowerSpectrum {
  std::vector<double> frequency_hz;  // bin centres [Hz], 0 .. fs/2
  std::vector<double> psd;           // one-sided power spectral density [unit^2/Hz]
  double resolution_hz = 0.0;        // bin spacing [Hz]
};

// Welch PSD of x (segment_length >= 8 and <= x.size(); 0 <= overlap < 1).
PowerSpectrum welch_psd(std::span<const double> x,
                        double sample_rate_hz,
                        std::size_t segment_length,
                        double overlap = 0.5,
                        SpectralWindow window = SpectralWindow::kHann);

// Frequency [Hz] of the largest PSD value with min_hz <= f <= max_hz, refined by a parabola through
// the log-PSD of the peak bin and its neighbours; bins within `exclude_width_hz` of any frequency
// in `exclude_hz` are skipped (e.g. rotation orders). Returns 0 when no bin qualifies.
double spectral_peak_hz(const PowerSpectrum& spectrum,
                        double min_hz,
                        double max_hz,
                        std::span<const double> exclude_hz = {},
                        double exclude_width_hz = 0.0);

// Frequency [Hz] of the dominant resonance with min_hz <= f <= max_hz: among the 32 highest local
// maxima within 30 dB of the largest one, those that stand at least 30 times above the median PSD
// of the octave around them ([f/sqrt 2, f sqrt 2]) are resonances, and the one of most power wins;
// when none does, the most prominent maximum. Power is compared as PSD / f^power_weight_exponent,
// so that a velocity (2) or acceleration (4) record is judged by the displacement it stands for.
// Refined like spectral_peak_hz(). Unlike the largest bin, this is not
// fooled by the 1/f^2 spectrum of a step (a cam hold and release) or by drift. Bins near
// `exclude_hz` are skipped. Returns 0 when no bin qualifies.
double prominent_peak_hz(const PowerSpectrum& spectrum,
                         double min_hz,
                         double max_hz,
                         std::span<const double> exclude_hz = {},
                         double exclude_width_hz = 0.0,
                         double power_weight_exponent = 0.0);

// Standard deviation of white noise in x from the median absolute second difference (x 1.4826 /
// sqrt 6): a smooth, oversampled signal (a decay, the flat parts of a pulse train) contributes
// almost nothing to the second difference. 0 for fewer than three samples.
double white_noise_std(std::span<const double> x);

// PSD at the bin nearest frequency_hz over the median PSD of the octave around it: about 1 for
// noise or smooth leakage, large for a resonance or a line.
double peak_prominence(const PowerSpectrum& spectrum, double frequency_hz);

}  // namespace damprig::reduce
