#include "damprig/rig/virtual_rig.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>

#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"
#include "damprig/core/version.hpp"
#include "damprig/reduce/dimensionless_groups.hpp"

namespace damprig::rig {
namespace {

constexpr double kPi = std::numbers::pi;

double logistic(double x) { return 1.0 / (1.0 + std::exp(-x)); }

double zone_weight(const ParticleDamperConfiguration& pd, double gamma_ratio) {
  if (gamma_ratio <= 0.0) return 0.0;
  if (!std::isfinite(gamma_ratio)) return 1.0;
  return logistic(std::log(gamma_ratio / pd.transition_gamma_ratio) / pd.transition_width);
}

}  // namespace

double virtual_damping_ratio(const ParticleDamperConfiguration& pd,
                             double gamma_ratio,
                             double gamma_r) {
  if (pd.empty()) return pd.structural_damping_ratio;
  const double low = pd.low_zone_damping_ratio / (1.0 + std::pow(gamma_r / pd.locking_gamma_r, 2));
  const double s = zone_weight(pd, gamma_ratio);
  return pd.structural_damping_ratio + low + (pd.high_zone_damping_ratio - low) * s;
}

double virtual_frequency_factor(const ParticleDamperConfiguration& pd, double gamma_ratio) {
  if (pd.empty()) return 1.0;
  return 1.0 + pd.high_zone_frequency_shift * zone_weight(pd, gamma_ratio);
}

std::vector<Channel> instrument_tip_displacement(const BeamDescription& beam,
                                                 const std::vector<double>& tip_m,
                                                 const VirtualTest& test) {
  const BeamState state = BeamModel(beam).at(test.rotation_speed_rev_s);
  const double fs = test.sample_rate_hz;
  const std::size_t n = tip_m.size();
  // One generator in a fixed order (line phases, strain noise, tacho noise): the same test, the
  // same bits.
  std::mt19937_64 generator(test.seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> phase(0.0, 2.0 * kPi);
  const double phase1 = phase(generator), phase2 = phase(generator);

  std::vector<Channel> channels;
  Channel strain{"strain", "bridge_voltage", "V", std::vector<double>(n)};
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / fs;
    const double omega_t = 2.0 * kPi * test.rotation_speed_rev_s * t;
    const double lines = test.rotation_speed_rev_s > 0.0
                             ? test.once_per_rev_m * std::cos(omega_t + phase1) +
                                   test.twice_per_rev_m * std::cos(2.0 * omega_t + phase2)
                             : 0.0;
    // The gauge reads curvature: the vibrating part scales with the strain-to-tip ratio.
    const double reading =
        state.strain_to_tip_ratio * (tip_m[k] + lines) + state.static_tip_offset_m;
    strain.samples[k] = reading / test.calibration_gain_m_per_v + test.bridge_offset_v +
                        test.strain_noise_v * noise(generator);
  }
  channels.push_back(std::move(strain));
  if (test.rotation_speed_rev_s > 0.0) {
    Channel tacho{"tacho", "tacho_voltage", "V", std::vector<double>(n)};
    const double pulse_fraction = 0.02;
    for (std::size_t k = 0; k < n; ++k) {
      const double revolutions = test.rotation_speed_rev_s * static_cast<double>(k) / fs + 0.3;
      const bool high = revolutions - std::floor(revolutions) < pulse_fraction;
      tacho.samples[k] = (high ? 5.0 : 0.0) + 0.02 * noise(generator);
    }
    channels.push_back(std::move(tacho));
  }
  return channels;
}

Recording synthesize_recording(const BeamDescription& beam_in,
                               const ParticleDamperConfiguration& pd,
                               const VirtualTest& test) {
  BeamDescription beam = beam_in;
  beam.tip_mass_kg += pd.fill_mass_kg * (pd.empty() ? 0.0 : 1.0);
  const BeamState state = BeamModel(beam).at(test.rotation_speed_rev_s);
  const double fs = test.sample_rate_hz;
  const auto n = static_cast<std::size_t>(std::llround(test.duration_s * fs));
  const double omega_n = 2.0 * kPi * state.natural_frequency_hz;
  const double gamma_r =
      reduce::centrifugal_acceleration_factor(pd.radius_m, test.rotation_speed_rev_s);
  const double g = reduce::kStandardGravity;

  // Tip displacement from the static position (gravity sag is added to the measured strain below).
  const auto acceleration = [&](double x, double v) {
    const double w_lin = omega_n;
    const double amplitude = std::sqrt(x * x + (v / w_lin) * (v / w_lin));
    const double gamma = amplitude * w_lin * w_lin / g;
    const double ratio = gamma_r > 0.0 ? gamma / gamma_r : std::numeric_limits<double>::infinity();
    const double w = w_lin * virtual_frequency_factor(pd, ratio);
    const double zeta = virtual_damping_ratio(pd, ratio, gamma_r);
    return -2.0 * zeta * w * v - w * w * x;
  };

  std::vector<double> tip(n, 0.0);
  const double x0 = test.release_displacement_m;
  const double catch_ramp_s = 0.15;
  const double period_between = test.decay_s + 0.5;
  double x = x0, v = 0.0;
  bool free = false;
  double released_at = 0.0, caught_from = x0;
  const int substeps = 8;
  const double h = 1.0 / (fs * substeps);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / fs;
    // Release schedule: release r happens at first_release_s + r * period_between.
    const double since_first = t - test.first_release_s;
    const int r =
        since_first >= 0.0 ? static_cast<int>(std::floor(since_first / period_between)) : -1;
    const double in_cycle = since_first - r * period_between;
    const bool should_be_free = r >= 0 && r < test.releases && in_cycle < test.decay_s;
    if (should_be_free && !free) {
      free = true;
      released_at = t;
      x = x0;
      v = 0.0;
    }
    if (!should_be_free && free) {
      free = false;
      caught_from = x;
      released_at = t;
    }
    if (free) {
      tip[k] = x;
      for (int s = 0; s < substeps; ++s) {
        const double k1x = v, k1v = acceleration(x, v);
        const double k2x = v + 0.5 * h * k1v,
                     k2v = acceleration(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
        const double k3x = v + 0.5 * h * k2v,
                     k3v = acceleration(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
        const double k4x = v + h * k3v, k4v = acceleration(x + h * k3x, v + h * k3v);
        x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
      }
    } else {
      // Held by the cam, or being brought back to it by a cosine ramp after a catch.
      const double since_catch = t - released_at;
      const bool ramping = r >= 0 && since_catch < catch_ramp_s;
      tip[k] = ramping ? caught_from + (x0 - caught_from) * 0.5 *
                                           (1.0 - std::cos(kPi * since_catch / catch_ramp_s))
                       : x0;
    }
  }

  Recording rec;
  rec.sample_rate_hz = fs;
  rec.start_time = "2026-12-13T10:00:00Z";
  rec.channels = instrument_tip_displacement(beam, tip, test);
  rec.metadata = {
      {"rig_id", std::string("virtual-rig")},
      {"beam_id", std::string("virtual-beam")},
      {"container_id", pd.container_id},
      {"cavity_diameter_m", pd.cavity_diameter_m},
      {"cavity_depth_m", pd.cavity_depth_m},
      {"ball_diameter_m", pd.ball_diameter_m},
      {"ball_material", std::string(pd.empty() ? "none" : "steel")},
      {"fill_mass_kg", pd.empty() ? 0.0 : pd.fill_mass_kg},
      {"radius_m", pd.radius_m},
      {"nominal_rotation_speed_rev_s", test.rotation_speed_rev_s},
      {"operator_notes", std::string("synthetic recording from the damprig virtual rig")}};
  const BeamState rest = BeamModel(beam).at(0.0);
  rec.truth = {{"natural_frequency_hz", state.natural_frequency_hz},
               {"natural_frequency_at_rest_hz", rest.natural_frequency_hz},
               {"southwell_coefficient",
                BeamModel(beam).southwell_coefficient(std::max(1.0, test.rotation_speed_rev_s))},
               {"strain_to_tip_ratio", state.strain_to_tip_ratio},
               {"static_tip_offset_m", state.static_tip_offset_m},
               {"rotation_speed_rev_s", test.rotation_speed_rev_s},
               {"gamma_r", gamma_r},
               {"calibration_gain_m_per_v", test.calibration_gain_m_per_v},
               {"bridge_offset_v", test.bridge_offset_v},
               {"release_displacement_m", x0},
               {"releases", static_cast<double>(test.releases)},
               {"first_release_s", test.first_release_s},
               {"release_interval_s", period_between},
               {"decay_s", test.decay_s},
               {"structural_damping_ratio", pd.structural_damping_ratio},
               {"low_zone_damping_ratio", pd.empty() ? 0.0 : pd.low_zone_damping_ratio},
               {"high_zone_damping_ratio", pd.empty() ? 0.0 : pd.high_zone_damping_ratio},
               {"transition_gamma_ratio", pd.transition_gamma_ratio},
               {"transition_width", pd.transition_width},
               {"locking_gamma_r", pd.locking_gamma_r},
               {"high_zone_frequency_shift", pd.empty() ? 0.0 : pd.high_zone_frequency_shift},
               {"seed", static_cast<double>(test.seed)}};
  rec.provenance = {{"tool", std::string("damprig synth")},
                    {"version", std::string(damprig::version())},
                    {"commit", std::string(damprig::git_commit())}};
  return rec;
}

std::vector<std::pair<double, double>> synthesize_static_calibration(double gain_m_per_v,
                                                                     double bridge_offset_v,
                                                                     double max_displacement_m,
                                                                     int steps,
                                                                     double hysteresis_v,
                                                                     double noise_v,
                                                                     std::uint64_t seed) {
  std::mt19937_64 generator(seed);
  std::normal_distribution<double> noise(0.0, noise_v);
  std::vector<std::pair<double, double>> rows;
  for (int i = 0; i <= 2 * steps; ++i) {
    const bool unloading = i > steps;
    const double y = max_displacement_m * (unloading ? 2 * steps - i : i) / steps;
    // Friction in the fixture: unloading reads slightly high, vanishing at both ends.
    const double lag = unloading ? hysteresis_v * std::sin(kPi * y / max_displacement_m) : 0.0;
    rows.push_back({y, y / gain_m_per_v + bridge_offset_v + lag + noise(generator)});
  }
  return rows;
}

}  // namespace damprig::rig

namespace damprig::rig {

VirtualCampaign sample_campaign(std::uint64_t seed) {
  VirtualCampaign c;
  // A 400 mm steel strip, 25 x 2 mm: EI = 210e9 * 25e-3 * (2e-3)^3 / 12 = 3.5 N m^2, m = 0.39 kg/m.
  c.beam.length_m = 0.40;
  c.beam.hub_radius_m = 0.05;
  c.beam.bending_stiffness_n_m2 = 3.5;
  c.beam.mass_per_length_kg_m = 0.39;
  c.beam.tip_mass_kg = 0.040;        // container B
  c.beam.tip_mass_offset_m = 0.008;  // centre of the cavity beyond the tip
  c.beam.gauge_position_m = 0.02;
  const std::vector<double> speeds{0.0, 0.35, 0.5, 0.7, 1.0, 1.4, 2.0, 2.8, 4.0};
  struct Kind {
    std::string name;
    double ball_diameter_m, tau, zeta_high, lock;
  };
  // Bigger balls: fewer layers, damping kept to higher Gamma_R (Els 2009).
  const std::vector<Kind> kinds{{"B-empty", 0.0, 1.0, 0.0, 1.0},
                                {"B-2mm", 0.002, 1.3, 0.040, 5.0},
                                {"B-4mm", 0.004, 0.8, 0.030, 12.0}};
  std::uint64_t run_seed = seed;
  for (const Kind& kind : kinds) {
    for (double speed : speeds) {
      VirtualCampaign::Run run;
      run.pd.ball_diameter_m = kind.ball_diameter_m;
      run.pd.transition_gamma_ratio = kind.tau;
      run.pd.high_zone_damping_ratio = kind.zeta_high;
      run.pd.locking_gamma_r = kind.lock;
      run.test.rotation_speed_rev_s = speed;
      run.test.seed = ++run_seed;
      run.test.calibration_gain_m_per_v = c.calibration_gain_m_per_v;
      run.test.bridge_offset_v = c.bridge_offset_v;
      char name[96];
      std::snprintf(name, sizeof name, "recordings/%s_%05.2frps.h5", kind.name.c_str(), speed);
      run.file = name;
      c.runs.push_back(run);
    }
  }
  return c;
}

void write_static_calibration_csv(const std::filesystem::path& path,
                                  double gain_m_per_v,
                                  double bridge_offset_v,
                                  std::uint64_t seed) {
  const auto calibration =
      synthesize_static_calibration(gain_m_per_v, bridge_offset_v, 5e-3, 10, 4e-3, 3e-4, seed);
  write_file_atomically(path, [&](std::ostream& out) {
    out << "# static calibration at rest, loading then unloading; true gain "
        << format_number(gain_m_per_v) << " m/V\n";
    out << "tip_displacement_m,bridge_voltage_v\n";
    for (const auto& [y, v] : calibration)
      out << format_number(y) << ',' << format_number(v) << '\n';
  });
}

void write_sample_campaign(const std::filesystem::path& folder,
                           std::uint64_t seed,
                           const std::function<void(std::size_t, std::size_t)>& progress) {
  std::filesystem::create_directories(folder / "recordings");
  const VirtualCampaign campaign = sample_campaign(seed);
  write_beam_description(folder / "beam.toml", campaign.beam);
  write_static_calibration_csv(folder / "calibration.csv",
                               campaign.calibration_gain_m_per_v,
                               campaign.bridge_offset_v,
                               seed);
  std::string manifest =
      "# Sample campaign of the damprig virtual rig\nname = \"virtual rig sample campaign\"\n"
      "calibration = \"calibration.csv\"\nbeam = \"beam.toml\"\n";
  std::size_t done = 0;
  for (const auto& run : campaign.runs) {
    write_recording(folder / run.file, synthesize_recording(campaign.beam, run.pd, run.test));
    manifest += "\n[[recording]]\nfile = \"" + run.file + "\"\n";
    if (progress) progress(++done, campaign.runs.size());
  }
  write_file_atomically(folder / "campaign.toml", [&](std::ostream& out) { out << manifest; });
}

}  // namespace damprig::rig
