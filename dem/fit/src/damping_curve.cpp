#include "damprig/dem_fit/damping_curve.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "damprig/core/error.hpp"

namespace damprig::dem_fit {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The bin of amplitude a, or -1 outside [edges.front(), edges.back()).
int bin_of(const std::vector<double>& edges, double a) {
  if (!(a >= edges.front()) || !(a < edges.back())) return -1;
  const auto it = std::upper_bound(edges.begin(), edges.end(), a);
  return static_cast<int>(it - edges.begin()) - 1;
}

}  // namespace

std::vector<double> amplitude_bin_edges(double lower, double upper, int bins) {
  DAMPRIG_CHECK(lower > 0.0 && upper > lower && std::isfinite(upper) && bins >= 1,
                "amplitude bins need 0 < lower < upper and at least one bin");
  std::vector<double> edges(static_cast<std::size_t>(bins) + 1);
  const double step = std::log(upper / lower) / bins;
  for (int k = 0; k <= bins; ++k) edges[static_cast<std::size_t>(k)] = lower * std::exp(step * k);
  edges.back() = upper;
  return edges;
}

BinnedCurve bin_measured_curve(const std::vector<rig::DecayCurvePoint>& points,
                               const std::vector<double>& edges,
                               int min_points) {
  const std::size_t bins = edges.size() - 1;
  BinnedCurve c;
  c.edges_m = edges;
  std::vector<std::vector<const rig::DecayCurvePoint*>> members(bins);
  for (const auto& p : points) {
    if (!std::isfinite(p.damping_ratio) || !std::isfinite(p.natural_frequency_hz)) continue;
    const int b = bin_of(edges, p.amplitude_m);
    if (b >= 0) members[static_cast<std::size_t>(b)].push_back(&p);
  }
  for (std::size_t b = 0; b < bins; ++b) {
    c.amplitude_m.push_back(std::sqrt(edges[b] * edges[b + 1]));
    const auto& m = members[b];
    c.points.push_back(m.size());
    if (static_cast<int>(m.size()) < min_points) {
      for (auto* v : {&c.damping_ratio, &c.frequency_hz, &c.damping_scatter, &c.frequency_scatter})
        v->push_back(kNaN);
      continue;
    }
    const double n = static_cast<double>(m.size());
    double zeta = 0.0;
    double f = 0.0;
    for (const auto* p : m) {
      zeta += p->damping_ratio;
      f += p->natural_frequency_hz;
    }
    zeta /= n;
    f /= n;
    double s_zeta = 0.0;
    double s_f = 0.0;
    for (const auto* p : m) {
      s_zeta += (p->damping_ratio - zeta) * (p->damping_ratio - zeta);
      s_f += (p->natural_frequency_hz - f) * (p->natural_frequency_hz - f);
    }
    c.damping_ratio.push_back(zeta);
    c.frequency_hz.push_back(f);
    c.damping_scatter.push_back(std::sqrt(s_zeta / (n - 1.0) / n));
    c.frequency_scatter.push_back(std::sqrt(s_f / (n - 1.0) / n) / f);
  }
  return c;
}

SimulatedOnBins simulated_on_bins(const std::vector<double>& amplitude_m,
                                  const std::vector<double>& frequency_hz,
                                  const std::vector<double>& damping_ratio,
                                  const std::vector<double>& edges) {
  DAMPRIG_CHECK(
      amplitude_m.size() == frequency_hz.size() && amplitude_m.size() == damping_ratio.size(),
      "a simulated curve's columns differ in length");
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < amplitude_m.size(); ++i) {
    if (amplitude_m[i] > 0.0 && std::isfinite(amplitude_m[i]) && std::isfinite(frequency_hz[i]) &&
        std::isfinite(damping_ratio[i])) {
      order.push_back(i);
    }
  }
  if (order.empty())
    throw Error("the simulated decay has no cycle to compare with the measurement");
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return amplitude_m[a] < amplitude_m[b];
  });
  const std::size_t bins = edges.size() - 1;
  SimulatedOnBins s;
  std::vector<double> zeta_sum(bins, 0.0);
  std::vector<double> f_sum(bins, 0.0);
  std::vector<std::size_t> count(bins, 0);
  for (std::size_t i : order) {
    const int b = bin_of(edges, amplitude_m[i]);
    if (b < 0) continue;
    zeta_sum[static_cast<std::size_t>(b)] += damping_ratio[i];
    f_sum[static_cast<std::size_t>(b)] += frequency_hz[i];
    ++count[static_cast<std::size_t>(b)];
  }
  for (std::size_t b = 0; b < bins; ++b) {
    if (count[b] > 0) {
      s.damping_ratio.push_back(zeta_sum[b] / static_cast<double>(count[b]));
      s.frequency_hz.push_back(f_sum[b] / static_cast<double>(count[b]));
      continue;
    }
    const double centre = std::sqrt(edges[b] * edges[b + 1]);
    const auto above =
        std::lower_bound(order.begin(), order.end(), centre, [&](std::size_t i, double a) {
          return amplitude_m[i] < a;
        });
    if (above == order.begin() || above == order.end()) {
      const std::size_t i = above == order.begin() ? order.front() : order.back();
      s.damping_ratio.push_back(damping_ratio[i]);
      s.frequency_hz.push_back(frequency_hz[i]);
      ++s.extrapolated;
      continue;
    }
    const std::size_t hi = *above;
    const std::size_t lo = *(above - 1);
    const double w =
        std::log(centre / amplitude_m[lo]) / std::log(amplitude_m[hi] / amplitude_m[lo]);
    s.damping_ratio.push_back(damping_ratio[lo] + w * (damping_ratio[hi] - damping_ratio[lo]));
    s.frequency_hz.push_back(frequency_hz[lo] + w * (frequency_hz[hi] - frequency_hz[lo]));
  }
  return s;
}

}  // namespace damprig::dem_fit
