#include "damprig/reduce/hvd.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <numeric>

#include "damprig/core/error.hpp"
#include "damprig/reduce/unit_scale.hpp"
#include "damprig/reduce/zero_phase_filter.hpp"

namespace damprig::reduce {
namespace {

double energy(std::span<const double> x) {
  return std::inner_product(x.begin(), x.end(), x.begin(), 0.0);
}

HvdComponent extract_dominant(std::span<const double> x, double fs, const HvdOptions& options) {
  const std::size_t n = x.size();
  auto analytic = analytic_signal(x, options.analytic);
  const auto frequency = instantaneous_frequency_hz(analytic, fs);

  HvdComponent c;
  c.cutoff_hz = options.cutoff_hz;
  if (c.cutoff_hz <= 0.0) {
    // A^2-weighted mean frequency: noise (small amplitude, erratic frequency) barely counts.
    double weighted = 0.0, weight = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      const double w = std::norm(analytic[k]);
      weighted += w * std::abs(frequency[k]);
      weight += w;
    }
    c.cutoff_hz = weight > 0.0 ? 0.25 * weighted / weight : 0.0;
  }
  // Keep the cut-off inside the filter's valid range even for degenerate records.
  c.cutoff_hz = std::clamp(c.cutoff_hz, 1e-6 * fs, kHvdMaxCutoffFraction * fs);

  const auto reference_frequency =
      zero_phase_lowpass(frequency, c.cutoff_hz, fs, options.filter_order);
  std::vector<double> reference_phase(n);
  reference_phase[0] = 0.0;
  const double dt = 1.0 / fs;
  for (std::size_t k = 1; k < n; ++k) {
    reference_phase[k] =
        reference_phase[k - 1] +
        std::numbers::pi * dt * (reference_frequency[k - 1] + reference_frequency[k]);
  }
  // Demodulate by e^{-i phi_r}; the analytic signal is not needed afterwards, so its buffer keeps
  // the carrier e^{i phi_r} for the remodulation (no further record-sized allocation).
  std::vector<std::complex<double>> demodulated(n);
  std::vector<std::complex<double>>& carrier = analytic;
  for (std::size_t k = 0; k < n; ++k) {
    const std::complex<double> phasor{std::cos(reference_phase[k]), std::sin(reference_phase[k])};
    demodulated[k] = analytic[k] * std::conj(phasor);
    carrier[k] = phasor;
  }
  const auto envelope = zero_phase_lowpass(demodulated, c.cutoff_hz, fs, options.filter_order);

  c.signal.resize(n);
  c.amplitude.resize(n);
  c.phase_rad.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    c.signal[k] = (envelope[k] * carrier[k]).real();
    c.amplitude[k] = std::sqrt(std::norm(envelope[k]));
  }
  // Phase: reference phase plus the slowly varying offset arg Z, unwrapped along the record.
  double offset = std::arg(envelope[0]);
  c.phase_rad[0] = reference_phase[0] + offset;
  for (std::size_t k = 1; k < n; ++k) {
    offset += std::arg(envelope[k] * std::conj(envelope[k - 1]));
    c.phase_rad[k] = reference_phase[k] + offset;
  }
  c.frequency_hz.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t lo = k == 0 ? 0 : k - 1;
    const std::size_t hi = k + 1 == n ? k : k + 1;
    c.frequency_hz[k] = hi > lo ? (c.phase_rad[hi] - c.phase_rad[lo]) * fs /
                                      (2.0 * std::numbers::pi * static_cast<double>(hi - lo))
                                : reference_frequency[k];
  }
  double weighted = 0.0, weight = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double w = c.amplitude[k] * c.amplitude[k];
    weighted += w * c.frequency_hz[k];
    weight += w;
  }
  c.mean_frequency_hz = weight > 0.0 ? weighted / weight : 0.0;
  return c;
}

constexpr double kOrthogonalityTolerance = 1.02;

// The decomposition of a record whose largest sample is of order one (hvd below).
HvdResult hvd_unit_record(std::span<const double> x,
                          double sample_rate_hz,
                          const HvdOptions& options) {
  HvdResult result;
  result.residual.assign(x.begin(), x.end());
  const double total_energy = energy(x);
  if (total_energy <= 0.0) return result;
  double components_energy = 0.0;
  for (int j = 0; j < options.max_components; ++j) {
    const double before = energy(result.residual);
    if (before < options.min_residual_energy_fraction * total_energy) break;
    HvdComponent c = extract_dominant(result.residual, sample_rate_hz, options);
    std::vector<double> next = result.residual;
    for (std::size_t k = 0; k < x.size(); ++k) next[k] -= c.signal[k];
    // The first component (the dominant one) is kept when it holds no more than 1.02 x the record's
    // energy (decays reach 1.004 through the envelope smoothing; junk components of 16 noise
    // samples 1.5). Each further one must remove energy, and the components' energies together must
    // not exceed the energy they removed from the record (2 % allowed for the envelope smoothing):
    // then the energy fractions partition the record's energy and sum to at most 1.02. One that
    // does not (more components asked for than a short record holds, white noise) is not in the
    // record and ends the decomposition.
    const double removed = before - energy(next);
    const double component = energy(c.signal);
    const bool kept =
        j == 0 ? component <= kOrthogonalityTolerance * total_energy
               : removed > 0.0 && components_energy + component <=
                                      kOrthogonalityTolerance * (total_energy - energy(next));
    if (!kept) break;
    components_energy += component;
    result.residual = std::move(next);
    c.energy_fraction = energy(c.signal) / total_energy;
    result.components.push_back(std::move(c));
  }
  return result;
}

}  // namespace

HvdResult hvd(std::span<const double> x, double sample_rate_hz, const HvdOptions& options) {
  DAMPRIG_CHECK(x.size() >= 16, "HVD needs at least 16 samples, got ", x.size());
  DAMPRIG_CHECK(sample_rate_hz > 0.0, "sample rate ", sample_rate_hz, " Hz must be positive");
  DAMPRIG_CHECK(options.max_components >= 1,
                "component count ",
                options.max_components,
                " must be at least 1");
  // At unit scale (unit_scale.hpp: energies of 1e300 overflowed, of 1e-300 underflowed), the
  // components and residual scaled back.
  const int e = unit_exponent(x);
  if (e == 0) return hvd_unit_record(x, sample_rate_hz, options);
  HvdResult result = hvd_unit_record(scaled_by_power_of_two(x, -e), sample_rate_hz, options);
  const auto up = [e](std::vector<double>& v) {
    for (double& y : v) y = std::ldexp(y, e);
  };
  up(result.residual);
  for (HvdComponent& c : result.components) {
    up(c.signal);
    up(c.amplitude);
  }
  return result;
}

}  // namespace damprig::reduce
