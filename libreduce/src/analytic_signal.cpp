#include "damprig/reduce/analytic_signal.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "damprig/core/error.hpp"
#include "fftw_plan_cache.hpp"

namespace damprig::reduce {
namespace {

// Magnitudes beyond which sums of squares or products of two samples leave the range of a double.
constexpr double kLargeValue = 1e150;
constexpr double kSmallValue = 1e-150;

// arg(a conj(b)), the phase advance from b to a, without overflowing the product for huge values.
double phase_advance(std::complex<double> a, std::complex<double> b) {
  const double m =
      std::max({std::abs(a.real()), std::abs(a.imag()), std::abs(b.real()), std::abs(b.imag())});
  if (m > kLargeValue || (m > 0.0 && m < kSmallValue)) {
    const int e = std::ilogb(m);
    a = {std::ldexp(a.real(), -e), std::ldexp(a.imag(), -e)};
    b = {std::ldexp(b.real(), -e), std::ldexp(b.imag(), -e)};
  }
  return std::arg(a * std::conj(b));
}

// Analytic signal of x without end treatment. The half spectrum is written straight into the output
// buffer and the inverse transform runs in place there: the only extra memory is the output itself.
std::vector<std::complex<double>> analytic_signal_periodic(std::span<const double> x) {
  const std::size_t n = x.size();
  std::vector<std::complex<double>> out(n);
  if (n == 0) return out;
  // Values near the limits of a double overflow the transform's sums (1e308 x N) or lose their
  // digits to underflow: such a record is scaled by a power of two (exact) and scaled back.
  double largest = 0.0;
  for (double v : x) largest = std::max(largest, std::abs(v));
  if (largest > kLargeValue || (largest > 0.0 && largest < kSmallValue)) {
    const int exponent = std::ilogb(largest);
    std::vector<double> scaled(x.begin(), x.end());
    for (double& v : scaled) v = std::ldexp(v, -exponent);
    out = analytic_signal_periodic(scaled);
    for (auto& z : out) z = {std::ldexp(z.real(), exponent), std::ldexp(z.imag(), exponent)};
    return out;
  }
  // FFTW's r2c does not write to its input (FFTW_PRESERVE_INPUT is its default for r2c).
  double* in = const_cast<double*>(x.data());
  auto* spectrum = reinterpret_cast<fftw_complex*>(out.data());
  fftw_execute_dft_r2c(detail::real_to_complex_plan(n, in, spectrum), in, spectrum);

  // One-sided weights: 2 for 0 < k < N/2, 1 at DC and (even N) at Nyquist, 0 above.
  const std::size_t half = n / 2;
  const std::size_t last_doubled = (n % 2 == 0) ? half - 1 : half;
  const double scale = 1.0 / static_cast<double>(n);
  out[0] *= scale;
  for (std::size_t k = 1; k <= last_doubled && k < n; ++k) out[k] *= 2.0 * scale;
  if (n % 2 == 0 && half > 0) out[half] *= scale;
  std::fill(out.begin() + static_cast<std::ptrdiff_t>(half + 1), out.end(), std::complex<double>{});

  fftw_execute_dft(detail::complex_backward_in_place_plan(n, spectrum), spectrum, spectrum);
  return out;
}

}  // namespace

std::size_t fast_fft_length(std::size_t n) {
  // Smallest 2^a 3^b 5^c 7^d >= n: FFTW's codelets cover these radices, so such lengths plan and
  // run fast, while a length with a large prime factor can cost ten times more.
  std::size_t best = std::numeric_limits<std::size_t>::max();
  for (std::size_t p7 = 1; p7 < 2 * n + 2; p7 *= 7) {
    for (std::size_t p5 = p7; p5 < 2 * n + 2; p5 *= 5) {
      for (std::size_t p3 = p5; p3 < 2 * n + 2; p3 *= 3) {
        std::size_t v = p3;
        while (v < n) v *= 2;
        best = std::min(best, v);
      }
    }
  }
  return std::max<std::size_t>(best, 1);
}

std::vector<std::complex<double>> analytic_signal(std::span<const double> x,
                                                  const AnalyticSignalOptions& options) {
  if (options.end_treatment == EndTreatment::kNone || x.size() < 3) {
    return analytic_signal_periodic(x);
  }
  const std::size_t n = x.size();
  const std::size_t wanted =
      std::min(options.mirror_samples == 0 ? n / 2 : options.mirror_samples, n - 1);
  // Round the extended length up to a fast FFT length; the extra samples go to the two mirrors.
  const std::size_t total = std::min(fast_fft_length(n + 2 * wanted), n + 2 * (n - 1));
  const std::size_t left = (total - n) / 2;
  const std::size_t right = total - n - left;
  // Even extension about the first and last samples: x[left] .. x[1], x[0] .. x[n-1], x[n-2] ...
  std::vector<double> extended;
  extended.reserve(total);
  for (std::size_t k = left; k >= 1; --k) extended.push_back(x[k]);
  extended.insert(extended.end(), x.begin(), x.end());
  for (std::size_t k = 1; k <= right; ++k) extended.push_back(x[n - 1 - k]);
  auto full = analytic_signal_periodic(extended);
  full.erase(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(left));
  full.resize(n);
  return full;
}

std::vector<double> instantaneous_amplitude(std::span<const std::complex<double>> analytic) {
  std::vector<double> amplitude(analytic.size());
  // sqrt(norm) rather than std::abs: hypot's overflow care costs several times more; it is needed
  // only where the squares overflow or underflow.
  std::transform(
      analytic.begin(), analytic.end(), amplitude.begin(), [](const std::complex<double>& z) {
        const double m = std::max(std::abs(z.real()), std::abs(z.imag()));
        return (m > kLargeValue || m < kSmallValue) ? std::abs(z) : std::sqrt(std::norm(z));
      });
  return amplitude;
}

std::vector<double> unwrapped_phase(std::span<const std::complex<double>> analytic) {
  std::vector<double> phase(analytic.size());
  if (analytic.empty()) return phase;
  phase[0] = std::arg(analytic[0]);
  for (std::size_t k = 1; k < analytic.size(); ++k) {
    phase[k] = phase[k - 1] + phase_advance(analytic[k], analytic[k - 1]);
  }
  return phase;
}

std::vector<double> instantaneous_frequency_hz(std::span<const std::complex<double>> analytic,
                                               double sample_rate_hz) {
  DAMPRIG_CHECK(sample_rate_hz > 0.0, "sample rate ", sample_rate_hz, " Hz must be positive");
  const std::size_t n = analytic.size();
  std::vector<double> frequency(n, 0.0);
  if (n < 2) return frequency;
  const double to_hz = sample_rate_hz / (2.0 * std::numbers::pi);
  // The phase advance from sample k to k + 1, carried along; each sample gets the mean of the
  // advances on its two sides.
  double previous = phase_advance(analytic[1], analytic[0]);
  frequency[0] = previous * to_hz;
  for (std::size_t k = 1; k + 1 < n; ++k) {
    const double next = phase_advance(analytic[k + 1], analytic[k]);
    frequency[k] = 0.5 * (previous + next) * to_hz;
    previous = next;
  }
  frequency[n - 1] = previous * to_hz;
  return frequency;
}

}  // namespace damprig::reduce
