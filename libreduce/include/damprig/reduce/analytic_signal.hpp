// Analytic signal and instantaneous amplitude, phase and frequency.
//
// The analytic signal of a real record x is X = x + i H[x] = A e^{i theta}. It is computed with
// FFTW: a real-to-complex forward transform, the one-sided spectrum weights h_0 = 1, h_k = 2 for 0
// < k < N/2, h_{N/2} = 1 (even N) and 0 above, and an inverse complex transform. Every length N
// works, primes included; plans are cached per length and memory alignment in a thread-safe cache
// (FFTW's planner is not thread-safe, its execution is).
//
// Known limits: the FFT treats the record as periodic, so the first and last cycles are distorted
// (end effects). EndTreatment::kMirror extends the record by its mirror image at both ends before
// the transform and cuts the extension off afterwards: the extended record is continuous at the
// joints, so the distortion moves into the discarded extension. It costs a longer transform;
// trimming the first and last cycle of any result is still advisable.
#pragma once

#include <complex>
#include <cstddef>
#include <span>
#include <vector>

namespace damprig::reduce {

enum class EndTreatment {
  kNone,    // transform the record as it is (periodic extension)
  kMirror,  // mirror the record at both ends before the transform
};

struct AnalyticSignalOptions {
  EndTreatment end_treatment = EndTreatment::kNone;
  // Samples mirrored at each end with kMirror; 0 means N/2 (at most N - 1). The extended length is
  // rounded up to a fast FFT length (fast_fft_length), the extra samples shared by the two mirrors.
  std::size_t mirror_samples = 0;
};

// Smallest length >= n of the form 2^a 3^b 5^c 7^d, which FFTW transforms fastest.
std::size_t fast_fft_length(std::size_t n);

// X = x + i H[x] for a real record x (N >= 1).
std::vector<std::complex<double>> analytic_signal(std::span<const double> x,
                                                  const AnalyticSignalOptions& options = {});

// A_k = |X_k|.
std::vector<double> instantaneous_amplitude(std::span<const std::complex<double>> analytic);

// theta_k [rad], unwrapped: theta_0 = arg X_0 and theta_k = theta_{k-1} + arg(X_k conj X_{k-1}),
// which has no wrap-around errors while the frequency stays below the Nyquist frequency.
std::vector<double> unwrapped_phase(std::span<const std::complex<double>> analytic);

// f_k [Hz] from phase differences: the mean of arg(X_{k+1} conj X_k) and arg(X_k conj X_{k-1})
// times fs / 2 pi inside the record (second order, valid up to fs/2), one-sided at the two ends.
std::vector<double> instantaneous_frequency_hz(std::span<const std::complex<double>> analytic,
                                               double sample_rate_hz);

}  // namespace damprig::reduce
