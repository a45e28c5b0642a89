#include "damprig/rig/damping_zones.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace damprig::rig {
namespace {

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  auto middle = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), middle, v.end());
  return *middle;
}

}  // namespace

DampingZones classify_damping_zones(const std::string& configuration,
                                    const std::vector<const DecayResult*>& decays,
                                    double reference_damping_ratio) {
  DampingZones z;
  z.configuration = configuration;
  z.reference_damping_ratio = reference_damping_ratio;
  z.low_zone_limit_gamma_r = std::nan("");
  // Points per decay, (ln Gamma/Gamma_R, zeta): the low zone's level depends on Gamma_R (balls
  // pinned by the field), so each decay gets its own low level while the high level is common.
  std::vector<std::vector<std::pair<double, double>>> by_decay;
  std::vector<double> release;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const DecayResult* d : decays) {
    if (!d->accepted || d->gamma_r <= 0.0) continue;
    release.push_back(d->release_gamma);
    std::vector<std::pair<double, double>> points;
    for (const DecayCurvePoint& p : d->curve) {
      if (p.gamma_ratio > 0.0 && std::isfinite(p.gamma_ratio)) {
        points.push_back({std::log(p.gamma_ratio), p.damping_ratio});
        lo = std::min(lo, points.back().first);
        hi = std::max(hi, points.back().first);
      }
    }
    z.points += points.size();
    if (!points.empty()) by_decay.push_back(std::move(points));
  }
  z.release_gamma = median(release);
  if (z.points < 10) {
    z.status = "too few points";
    return z;
  }
  double best_cost = std::numeric_limits<double>::infinity();
  for (int i = 1; i < 80; ++i) {
    const double split = lo + (hi - lo) * i / 80.0;
    std::vector<double> above, all_below;
    std::size_t decays_above = 0;
    for (const auto& points : by_decay) {
      bool any = false;
      for (const auto& [x, zeta] : points) {
        if (x >= split) {
          above.push_back(zeta);
          any = true;
        } else {
          all_below.push_back(zeta);
        }
      }
      decays_above += any ? 1 : 0;
    }
    if (all_below.size() < 5 || above.size() < 5 || decays_above < 2) continue;
    const double high = median(above), low = median(all_below);
    if (!(high > low)) continue;
    double cost = 0.0;
    for (double v : above) cost += std::abs(v - high);
    for (const auto& points : by_decay) {
      std::vector<double> below;
      for (const auto& [x, zeta] : points) {
        if (x < split) below.push_back(zeta);
      }
      const double level = median(below);
      for (double v : below) cost += std::abs(v - level);
    }
    if (cost < best_cost) {
      best_cost = cost;
      z.transition_gamma_ratio = std::exp(split);
      z.low_zone_damping_ratio = low;
      z.high_zone_damping_ratio = high;
    }
  }
  if (!std::isfinite(best_cost)) {
    z.status = "one zone only (no step with a higher level above it)";
    return z;
  }
  z.high_zone_limit_gamma_r = z.release_gamma / z.transition_gamma_ratio;

  if (std::isfinite(reference_damping_ratio)) {
    // Low-zone excess per decay, against Gamma_R.
    std::vector<std::pair<double, double>> excess;
    for (const DecayResult* d : decays) {
      if (!d->accepted || d->gamma_r <= 0.0) continue;
      std::vector<double> low_points;
      for (const DecayCurvePoint& p : d->curve) {
        if (p.gamma_ratio < z.transition_gamma_ratio / 3.0) low_points.push_back(p.damping_ratio);
      }
      // Eight cycles at least: a decay that only grazes the low zone mixes in the transition.
      if (low_points.size() >= 8)
        excess.push_back({d->gamma_r, median(low_points) - reference_damping_ratio});
    }
    std::sort(excess.begin(), excess.end());
    double largest = 0.0;
    for (const auto& e : excess) largest = std::max(largest, e.second);
    const double half = 0.5 * largest;
    for (std::size_t i = 1; i < excess.size() && largest > 0.0; ++i) {
      const auto [g0, e0] = excess[i - 1];
      const auto [g1, e1] = excess[i];
      if (e0 >= half && e1 < half) {
        const double f = (e0 - half) / (e0 - e1);
        z.low_zone_limit_gamma_r = std::exp(std::log(g0) + f * (std::log(g1) - std::log(g0)));
        break;
      }
    }
  }
  return z;
}

std::vector<DampingZones> classify_campaign(const std::vector<RecordingReduction>& recordings) {
  std::map<std::string, std::vector<const DecayResult*>> by_configuration;
  std::vector<double> reference;
  for (const auto& r : recordings) {
    for (const auto& d : r.decays) {
      by_configuration[d.configuration].push_back(&d);
      if (d.accepted && is_empty_container(d.configuration))
        reference.push_back(d.analysis.damping_ratio);
    }
  }
  const double reference_zeta = median(reference);
  std::vector<DampingZones> zones;
  for (const auto& [configuration, decays] : by_configuration) {
    if (is_empty_container(configuration)) continue;
    zones.push_back(classify_damping_zones(configuration, decays, reference_zeta));
  }
  return zones;
}

}  // namespace damprig::rig
