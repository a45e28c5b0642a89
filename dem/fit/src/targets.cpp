// The fit's targets: the measured decays each target selects in RESULTS.h5, put on amplitude bins,
// and the DEM case that models them with the beam at the measured speed (from SYSTEM.h5 when
// given).
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>

#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"
#include "damprig/dem/procedure.hpp"
#include "damprig/dem_fit/calibration.hpp"
#include "damprig/rig/results.hpp"

namespace damprig::dem_fit {
namespace {

using damprig::detail::message;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

double number_from(const nlohmann::json& j, const char* key, double fallback) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : fallback;
}

rig::ReductionSettings settings_from(const rig::ResultsFile& results) {
  rig::ReductionSettings s;
  const auto it = results.provenance.find("parameters");
  if (it != results.provenance.end() && std::holds_alternative<std::string>(it->second)) {
    try {
      const auto j = nlohmann::json::parse(std::get<std::string>(it->second));
      s.rotation_orders = static_cast<int>(number_from(j, "rotation_orders", s.rotation_orders));
      s.noise_floor_factor = number_from(j, "noise_floor_factor", s.noise_floor_factor);
    } catch (const std::exception&) {
      // an older results file: the defaults
    }
  }
  return s;
}

// The variance factors of a target's bin means, (1 + rho) / (1 - rho) from the lag-one correlation
// of consecutive cycles' deviations from their bins' means (PreparedTarget). Consecutive cycles are
// those of one decay (the points of each decay follow one another, their cycle numbers rising by
// one).
void correlation_factors(PreparedTarget& p) {
  const auto& edges = p.measured.edges_m;
  const auto bin_of = [&](double a) -> std::ptrdiff_t {
    if (!(a >= edges.front() && a <= edges.back())) return -1;
    const auto it = std::upper_bound(edges.begin(), edges.end(), a);
    return std::min<std::ptrdiff_t>(it - edges.begin() - 1,
                                    static_cast<std::ptrdiff_t>(edges.size()) - 2);
  };
  const auto factor = [&](auto value, const std::vector<double>& mean) {
    double lag = 0.0;
    double zero = 0.0;
    for (std::size_t k = 0; k + 1 < p.measured_points.size(); ++k) {
      const auto& a = p.measured_points[k];
      const auto& b = p.measured_points[k + 1];
      if (b.cycle != a.cycle + 1) continue;
      const auto ba = bin_of(a.amplitude_m);
      const auto bb = bin_of(b.amplitude_m);
      if (ba < 0 || bb < 0) continue;
      const double ma = mean[static_cast<std::size_t>(ba)];
      const double mb = mean[static_cast<std::size_t>(bb)];
      if (!std::isfinite(ma) || !std::isfinite(mb) || !std::isfinite(value(a)) ||
          !std::isfinite(value(b)))
        continue;
      const double ra = value(a) - ma;
      const double rb = value(b) - mb;
      lag += ra * rb;
      zero += 0.5 * (ra * ra + rb * rb);
    }
    if (!(zero > 0.0)) return 1.0;
    const double rho = std::clamp(lag / zero, 0.0, 0.9);
    return (1.0 + rho) / (1.0 - rho);
  };
  p.damping_variance_factor = factor([](const rig::DecayCurvePoint& q) { return q.damping_ratio; },
                                     p.measured.damping_ratio);
  p.frequency_variance_factor =
      factor([](const rig::DecayCurvePoint& q) { return q.natural_frequency_hz; },
             p.measured.frequency_hz);
}

}  // namespace

rig::SystemPoint system_at(const rig::SystemCharacterization& s,
                           double omega,
                           const std::string& where) {
  const auto& p = s.points;
  if (p.empty()) throw Error(message(where, ": the system file has no points"));
  if (p.size() == 1) {
    if (std::abs(p.front().rotation_speed_rev_s - omega) > 0.02 * std::max(1.0, omega)) {
      throw Error(message(where,
                          ": the system file has only the speed ",
                          p.front().rotation_speed_rev_s,
                          " rev/s, not ",
                          omega));
    }
    return p.front();
  }
  const double span = p.back().rotation_speed_rev_s - p.front().rotation_speed_rev_s;
  if (omega < p.front().rotation_speed_rev_s - 0.02 * span ||
      omega > p.back().rotation_speed_rev_s + 0.02 * span) {
    throw Error(message(where,
                        ": rotation speed ",
                        omega,
                        " rev/s lies outside the system file's ",
                        p.front().rotation_speed_rev_s,
                        " to ",
                        p.back().rotation_speed_rev_s,
                        " rev/s"));
  }
  std::size_t k = 1;
  while (k + 1 < p.size() && p[k].rotation_speed_rev_s < omega) ++k;
  const auto& a = p[k - 1];
  const auto& b = p[k];
  const double w = std::clamp(
      (omega - a.rotation_speed_rev_s) / (b.rotation_speed_rev_s - a.rotation_speed_rev_s),
      0.0,
      1.0);
  rig::SystemPoint out = a;
  out.rotation_speed_rev_s = omega;
  out.natural_frequency_hz =
      a.natural_frequency_hz + w * (b.natural_frequency_hz - a.natural_frequency_hz);
  out.damping_ratio = a.damping_ratio + w * (b.damping_ratio - a.damping_ratio);
  out.equivalent_mass_kg = a.equivalent_mass_kg + w * (b.equivalent_mass_kg - a.equivalent_mass_kg);
  return out;
}

void apply_system_beam(dem::DemCase& c,
                       const rig::SystemCharacterization& system,
                       const std::string& where) {
  const rig::SystemPoint s = system_at(system, c.rotation_speed_rev_s, where);
  c.beam_table.clear();
  c.equivalent_mass_kg = s.equivalent_mass_kg;
  c.natural_frequency_hz = s.natural_frequency_hz;
  c.damping_ratio = s.damping_ratio;
}

rig::ReductionSettings reduction_settings_of(const rig::ResultsFile& results) {
  return settings_from(results);
}

rig::ReductionSettings reduction_settings(const FitConfig& config) {
  return settings_from(rig::read_results(config.results));
}

std::vector<PreparedTarget> prepare_targets(const FitConfig& config) {
  const std::string file = config.source.string();
  const rig::ResultsFile results = rig::read_results(config.results);
  std::optional<rig::SystemCharacterization> system;
  if (!config.system.empty()) system = rig::read_system(config.system);
  std::vector<PreparedTarget> out;
  for (const FitTarget& target : config.targets) {
    const std::string where = message(file, ":", target.line, ": target '", target.name, "'");
    PreparedTarget p;
    p.target = target;
    std::vector<const rig::DecayResult*> decays;
    for (const auto& d : results.decays) {
      if (!d.accepted) continue;
      const bool match = target.rotation_speed_rev_s >= 0.0
                             ? d.configuration == target.configuration &&
                                   std::abs(d.rotation_speed_rev_s - target.rotation_speed_rev_s) <=
                                       0.02 * std::max(target.rotation_speed_rev_s, 0.05)
                             : d.recording == target.recording && d.index == target.decay;
      if (match) decays.push_back(&d);
    }
    if (decays.empty()) {
      throw Error(message(
          where,
          ": ",
          config.results.string(),
          " holds no accepted decay ",
          target.rotation_speed_rev_s >= 0.0
              ? message("of ", target.configuration, " at ", target.rotation_speed_rev_s, " rev/s")
              : message(target.recording, " #", target.decay)));
    }
    double speed = 0.0;
    for (const auto* d : decays) {
      speed += d->rotation_speed_rev_s;
      p.measured_points.insert(p.measured_points.end(), d->curve.begin(), d->curve.end());
    }
    p.measured_decays = decays.size();
    for (const auto* d : decays) {
      const std::string id = message(d->recording, " #", d->index);
      // The same decay under two targets would count its cycles twice and shrink the errors.
      for (std::size_t other = 0; other < out.size(); ++other) {
        const auto& ids = out[other].measured_decay_ids;
        if (std::find(ids.begin(), ids.end(), id) != ids.end()) {
          throw Error(message(where,
                              ": decay ",
                              id,
                              " is selected by target '",
                              out[other].target.name,
                              "' as well; a decay may be fitted once"));
        }
      }
      p.measured_decay_ids.push_back(id);
    }
    p.rotation_speed_rev_s = speed / static_cast<double>(decays.size());
    if (p.target.configuration.empty()) p.target.configuration = decays.front()->configuration;

    dem::DemCase c = dem::read_dem_case(target.case_file);
    c.rotation_speed_rev_s = p.rotation_speed_rev_s;
    c.threads = 1;
    if (system) {
      apply_system_beam(c, *system, where);
    } else {
      c = dem::beam_at_speed(c);
    }
    dem::validate_dem_case(c);
    p.base = c;
    p.case_sha256 = damprig::sha256_file(target.case_file);

    double lo = config.residuals.amplitude_min_m;
    double hi = config.residuals.amplitude_max_m;
    if (hi <= 0.0) {
      lo = kInfinity;
      hi = 0.0;
      for (const auto& q : p.measured_points) {
        if (q.amplitude_m > 0.0 && std::isfinite(q.amplitude_m)) {
          lo = std::min(lo, q.amplitude_m);
          hi = std::max(hi, q.amplitude_m);
        }
      }
      hi *= 1.0001;  // the largest point inside the last bin
    }
    if (!(lo > 0.0 && hi > lo))
      throw Error(message(where, ": the measured decay has no amplitude range to fit"));
    for (int bins = config.residuals.bins; bins >= 1 && p.used_bins.empty(); --bins) {
      p.bins = static_cast<std::size_t>(bins);
      p.measured = bin_measured_curve(p.measured_points,
                                      amplitude_bin_edges(lo, hi, bins),
                                      config.residuals.min_points_per_bin);
      for (std::size_t b = 0; b < p.measured.points.size(); ++b) {
        if (std::isfinite(p.measured.damping_ratio[b])) p.used_bins.push_back(b);
      }
    }
    correlation_factors(p);
    if (p.used_bins.empty()) {
      throw Error(message(where,
                          ": no amplitude bin holds ",
                          config.residuals.min_points_per_bin,
                          " measured cycles, not even one bin over the whole range; widen "
                          "[residuals] or lower min_points_per_bin"));
    }
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace damprig::dem_fit
