#include "damprig/reduce/log_decrement.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "damprig/core/error.hpp"
#include "damprig/reduce/zero_phase_filter.hpp"

namespace damprig::reduce {

PeakDecayEstimate log_decrement(std::span<const double> samples,
                                double sample_rate_hz,
                                double frequency_hz,
                                double offset,
                                double min_peak) {
  DAMPRIG_CHECK(sample_rate_hz > 0.0, "sample rate ", sample_rate_hz, " Hz must be positive");
  DAMPRIG_CHECK(frequency_hz > 0.0, "frequency estimate ", frequency_hz, " Hz must be positive");
  PeakDecayEstimate out;
  if (samples.size() < 3) return out;
  const double min_spacing = 0.6 * sample_rate_hz / frequency_hz;
  // Crests of the raw samples are biased upwards by noise (the largest of many noisy samples near
  // the top); a zero-phase low-pass at twice the decay frequency removes that bias and scales the
  // decay's own amplitude by a constant, which the log-slope does not see.
  const double cutoff_hz = 2.0 * frequency_hz;
  const std::vector<double> smooth = cutoff_hz < 0.4 * sample_rate_hz
                                         ? zero_phase_lowpass(samples, cutoff_hz, sample_rate_hz)
                                         : std::vector<double>(samples.begin(), samples.end());
  const std::span<const double> x(smooth);
  const std::size_t n = x.size();

  // Local maxima above the offset; of two closer than min_spacing keep the larger.
  std::vector<std::size_t> crests;
  for (std::size_t k = 1; k + 1 < n; ++k) {
    if (!(x[k] > offset && x[k] >= x[k - 1] && x[k] > x[k + 1])) continue;
    if (!crests.empty() && static_cast<double>(k - crests.back()) < min_spacing) {
      if (x[k] > x[crests.back()]) crests.back() = k;
      continue;
    }
    crests.push_back(k);
  }
  for (std::size_t k : crests) {
    const double left = x[k - 1], centre = x[k], right = x[k + 1];
    const double curvature = left - 2.0 * centre + right;
    double delta = 0.0;
    if (curvature < 0.0) delta = std::clamp(0.5 * (left - right) / curvature, -0.5, 0.5);
    const double height = centre - 0.25 * (left - right) * delta - offset;
    if (height < min_peak) continue;
    out.peak_time_s.push_back((static_cast<double>(k) + delta) / sample_rate_hz);
    out.peak_value.push_back(height);
  }
  const std::size_t m = out.peak_time_s.size();
  if (m < 3) return out;

  // Weighted regressions (weights crest^2): ln(crest) on time, time on cycle number.
  double sw = 0, st = 0, sy = 0, stt = 0, sty = 0, sn = 0, snn = 0, snt = 0;
  for (std::size_t i = 0; i < m; ++i) {
    const double w = out.peak_value[i] * out.peak_value[i];
    const double t = out.peak_time_s[i];
    const double y = std::log(out.peak_value[i]);
    const double cycle = std::round((t - out.peak_time_s[0]) * frequency_hz);
    sw += w;
    st += w * t;
    sy += w * y;
    stt += w * t * t;
    sty += w * t * y;
    sn += w * cycle;
    snn += w * cycle * cycle;
    snt += w * cycle * t;
  }
  const double slope = (sw * sty - st * sy) / (sw * stt - st * st);
  const double period = (sw * snt - sn * st) / (sw * snn - sn * sn);

  out.decay_rate_1_s = -slope;
  out.damped_frequency_hz = 1.0 / period;
  const double omega_d = 2.0 * std::numbers::pi / period;
  const double omega_n = std::sqrt(omega_d * omega_d + slope * slope);
  out.natural_frequency_hz = omega_n / (2.0 * std::numbers::pi);
  out.damping_ratio = out.decay_rate_1_s / omega_n;
  if (m > 3) {
    const double t_mean = st / sw, y_mean = sy / sw;
    double spread = 0.0, meat = 0.0;
    for (std::size_t i = 0; i < m; ++i) {
      const double w = out.peak_value[i] * out.peak_value[i];
      const double dt = out.peak_time_s[i] - t_mean;
      const double residual = std::log(out.peak_value[i]) - (y_mean + slope * dt);
      spread += w * dt * dt;
      meat += w * w * dt * dt * residual * residual;
    }
    const double md = static_cast<double>(m);
    const double slope_variance = md / (md - 2.0) * meat / (spread * spread);
    out.damping_ratio_std_error = std::sqrt(slope_variance) / omega_n;
  }
  out.status = out.decay_rate_1_s > 0.0 ? PeakDecayStatus::kOk : PeakDecayStatus::kNotDecaying;
  return out;
}

}  // namespace damprig::reduce
