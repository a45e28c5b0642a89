// Zero-phase Butterworth filtering (forward-backward IIR).
//
// Why forward-backward IIR rather than an FFT mask: the HVD and FREEVIB steps low-pass slowly
// varying quantities (instantaneous frequency, demodulated envelopes) of records that are not
// periodic. An FFT mask would wrap the end of the record onto its start; a recursive filter run
// forward and then backward has exactly zero phase, a magnitude response |H(f)|^2 known in closed
// form, and costs O(N). The record is extended at both ends by its odd (point-symmetric) reflection
// and each pass starts from the filter's steady state for the first value, which keeps the start-up
// transients short.
//
// Design: Butterworth of order n by the bilinear transform with pre-warping, as second-order
// sections. The forward-backward response is |H(f)|^2 = 1 / (1 + (tan(pi f/fs) / tan(pi
// fc/fs))^{2n}) for the low-pass (-6 dB at fc), and the same with the ratio inverted for the
// high-pass. The band-pass is a high-pass at f_low in cascade with a low-pass at f_high.
//
// Known limits: within about 1 / fc of either end the output still carries some start-up error.
#pragma once

#include <complex>
#include <span>
#include <vector>

namespace damprig::reduce {

// One second-order section y = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2) x.
struct Biquad {
  double b0 = 1.0, b1 = 0.0, b2 = 0.0, a1 = 0.0, a2 = 0.0;
};

// Butterworth low-pass of `order` (>= 1) with -3 dB cut-off cutoff_hz [Hz] (0 < fc < fs/2).
std::vector<Biquad> butterworth_lowpass(int order, double cutoff_hz, double sample_rate_hz);
// Butterworth high-pass of `order` (>= 1) with -3 dB cut-off cutoff_hz [Hz].
std::vector<Biquad> butterworth_highpass(int order, double cutoff_hz, double sample_rate_hz);

// Complex response H(e^{i 2 pi f / fs}) of a single (one-way) pass of the cascade.
std::complex<double> frequency_response(std::span<const Biquad> sections,
                                        double frequency_hz,
                                        double sample_rate_hz);

// Forward-backward filtering of x through the cascade (zero phase, magnitude |H|^2).
std::vector<double> filtfilt(std::span<const Biquad> sections, std::span<const double> x);
// The same for a complex record (real and imaginary parts filtered alike).
std::vector<std::complex<double>> filtfilt(std::span<const Biquad> sections,
                                           std::span<const std::complex<double>> x);

// Zero-phase low-pass: -6 dB at cutoff_hz [Hz].
std::vector<double> zero_phase_lowpass(std::span<const double> x,
                                       double cutoff_hz,
                                       double sample_rate_hz,
                                       int order = 4);
std::vector<std::complex<double>> zero_phase_lowpass(std::span<const std::complex<double>> x,
                                                     double cutoff_hz,
                                                     double sample_rate_hz,
                                                     int order = 4);

// Zero-phase band-pass between low_hz and high_hz [Hz] (-6 dB at both edges for well-separated
// edges).
std::vector<double> zero_phase_bandpass(
    std::span<const double> x, double low_hz, double high_hz, double sample_rate_hz, int order = 4);

}  // namespace damprig::reduce
