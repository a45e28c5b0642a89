#include "damprig/dem_recording/run_recording.hpp"

#include <cmath>
#include <numbers>

namespace damprig::dem_recording {

const char* normal_model_name(dem::NormalModel m) {
  return m == dem::NormalModel::kHertzMindlin ? "hertz_mindlin" : "linear_spring_dashpot";
}

const char* rolling_model_name(dem::RollingModel m) {
  switch (m) {
    case dem::RollingModel::kConstantTorque:
      return "cdt";
    case dem::RollingModel::kElasticPlastic:
      return "epsd2";
    default:
      return "none";
  }
}

// The run as a recording: channels for `damprig reduce`, metadata, energy series and snapshots.
rig::Recording run_recording(const dem::DemCase& c,
                             const dem::DemRunResult& r,
                             const RunProvenance& p) {
  rig::Recording rec;
  rec.sample_rate_hz = r.sample_rate_hz;
  rec.start_time = "1970-01-01T00:00:00Z";
  const std::size_t n = r.tip_displacement_m.size();
  rec.channels.push_back({"tip_displacement", "tip_displacement", "m", r.tip_displacement_m});
  rec.channels.push_back(
      {"speed", "rotation_speed", "rev/s", std::vector<double>(n, c.rotation_speed_rev_s)});
  rec.channels.push_back({"kinetic_energy", "ball_kinetic_energy", "J", r.kinetic_energy_j});
  if (c.energy_books) {
    rec.channels.push_back(
        {"dissipated_energy", "dissipated_energy_since_release", "J", r.dissipated_energy_j});
  }
  const double ball_mass = c.ball_material.density_kg_m3 * 4.0 / 3.0 * std::numbers::pi *
                           std::pow(0.5 * c.ball_diameter_m, 3);
  rec.metadata = {{"rig_id", std::string("damprig-dem")},
                  {"container_id", c.container_id},
                  {"cavity_diameter_m", c.cavity_diameter_m},
                  {"cavity_depth_m", c.cavity_depth_m},
                  {"ball_diameter_m", c.count > 0 ? c.ball_diameter_m : 0.0},
                  {"ball_material", std::string("steel")},
                  {"fill_mass_kg", c.count * ball_mass},
                  {"radius_m", c.radius_m},
                  {"nominal_rotation_speed_rev_s", c.rotation_speed_rev_s},
                  {"dem_model", std::string(normal_model_name(c.model))},
                  {"dem_rolling_model", std::string(rolling_model_name(c.rolling))},
                  {"dem_restitution_ball_ball", c.ball_ball.restitution},
                  {"dem_restitution_ball_wall", c.ball_wall.restitution},
                  {"dem_friction_ball_ball", c.ball_ball.friction},
                  {"dem_friction_ball_wall", c.ball_wall.friction},
                  {"dem_rolling_friction_ball_ball", c.ball_ball.rolling_friction},
                  {"dem_rolling_friction_ball_wall", c.ball_wall.rolling_friction},
                  {"dem_equivalent_mass_kg", c.equivalent_mass_kg},
                  {"dem_natural_frequency_hz", c.natural_frequency_hz},
                  {"dem_damping_ratio", c.damping_ratio},
                  {"dem_time_step_s", r.time_step_s},
                  {"dem_seed", static_cast<double>(c.seed)},
                  {"dem_threads", static_cast<double>(c.threads)},
                  {"dem_fill_height_m", r.fill_height_m},
                  {"dem_equivalent_layers", r.equivalent_layers},
                  {"dem_packing_fraction", r.packing_fraction},
                  {"dem_bulk_packing_fraction", r.bulk_packing_fraction},
                  {"dem_energy_books", std::string(c.energy_books ? "on" : "off")},
                  {"dem_release_time_s", r.release_time_s},
                  {"dem_record_start_s", r.record_start_time_s},
                  {"dem_decay_cycles", static_cast<double>(r.decay_cycles)},
                  {"dem_stop_reason", r.stop_reason},
                  {"dem_time_origin",
                   std::string("every time_s and dem_release_time_s counts from the first sample "
                               "(the start of the recorded hold); dem_record_start_s is that "
                               "sample's time since the insertion of the balls")}};
  // Without the books there is no balance to give (and no contact dissipation below).
  if (c.energy_books) rec.metadata["dem_energy_balance_error"] = r.energy_balance_error;
  rec.provenance = {{"tool", p.tool},
                    {"version", p.version},
                    {"commit", p.commit},
                    {"case_sha256", p.case_sha256}};
  if (!p.bed_file.empty()) {
    rec.provenance["bed_file"] = p.bed_file;
    rec.provenance["bed_sha256"] = p.bed_sha256;
  }
  // Energy bookkeeping at every sample, cumulative since the insertion of the balls [J].
  const auto series = [&](const char* name, const char* unit, auto value) {
    std::vector<double> v;
    v.reserve(r.energy.size());
    for (std::size_t k = 0; k < r.energy.size(); ++k) v.push_back(value(k));
    rec.arrays.push_back({"dem/energy", name, unit, {v.size()}, std::move(v)});
  };
  const auto& e = r.energy;
  series("time_s", "s", [&](std::size_t k) { return static_cast<double>(k) / r.sample_rate_hz; });
  series("translational_kinetic_j", "J", [&](std::size_t k) { return e[k].translational_j; });
  series("rotational_kinetic_j", "J", [&](std::size_t k) { return e[k].rotational_j; });
  series("normal_elastic_j", "J", [&](std::size_t k) { return e[k].normal_elastic_j; });
  series("tangential_elastic_j", "J", [&](std::size_t k) { return e[k].tangential_elastic_j; });
  series("rolling_elastic_j", "J", [&](std::size_t k) { return e[k].rolling_elastic_j; });
  series("potential_j", "J", [&](std::size_t k) { return e[k].potential_j; });
  series("beam_kinetic_j", "J", [&](std::size_t k) { return e[k].container_kinetic_j; });
  series("beam_potential_j", "J", [&](std::size_t k) { return e[k].container_potential_j; });
  series("beam_damper_dissipated_j", "J", [&](std::size_t k) {
    return e[k].container_damper_dissipated_j;
  });
  series("container_work_j", "J", [&](std::size_t k) { return e[k].container_work_j; });
  for (int part = 0; part < 2 && c.energy_books; ++part) {
    const std::string who = part == 0 ? "ball_ball_" : "ball_wall_";
    const auto pick = [&, part](std::size_t k) -> const dem::Dissipation& {
      return part == 0 ? e[k].ball_ball : e[k].ball_wall;
    };
    series((who + "normal_damping_dissipated_j").c_str(), "J", [&](std::size_t k) {
      return pick(k).normal_damping_j;
    });
    series((who + "tangential_damping_dissipated_j").c_str(), "J", [&](std::size_t k) {
      return pick(k).tangential_damping_j;
    });
    series((who + "friction_dissipated_j").c_str(), "J", [&](std::size_t k) {
      return pick(k).friction_j;
    });
    series((who + "rolling_dissipated_j").c_str(), "J", [&](std::size_t k) {
      return pick(k).rolling_j;
    });
  }
  series("granular_temperature_j", "J", [&](std::size_t k) { return r.granular_temperature_j[k]; });
  // Particle snapshots: [snapshot][ball][xyz].
  const std::size_t s = r.snapshots.size(), balls = s > 0 ? r.snapshots.front().balls.size() : 0;
  std::vector<double> time, offset, radius, x, v, w;
  for (const dem::Snapshot& snap : r.snapshots) {
    time.push_back(snap.time_s);
    offset.push_back(snap.container_displacement_m);
    for (const dem::Sphere& b : snap.balls) {
      x.insert(x.end(), b.position_m.data(), b.position_m.data() + 3);
      v.insert(v.end(), b.velocity_m_s.data(), b.velocity_m_s.data() + 3);
      w.insert(w.end(), b.angular_velocity_rad_s.data(), b.angular_velocity_rad_s.data() + 3);
    }
  }
  if (s > 0) {
    for (const dem::Sphere& b : r.snapshots.front().balls) radius.push_back(b.radius_m);
  }
  rec.arrays.push_back({"dem/particles", "time_s", "s", {s}, std::move(time)});
  rec.arrays.push_back({"dem/particles", "container_displacement_m", "m", {s}, std::move(offset)});
  rec.arrays.push_back({"dem/particles", "radius_m", "m", {balls}, std::move(radius)});
  rec.arrays.push_back({"dem/particles", "position_m", "m", {s, balls, 3}, std::move(x)});
  rec.arrays.push_back({"dem/particles", "velocity_m_s", "m/s", {s, balls, 3}, std::move(v)});
  rec.arrays.push_back(
      {"dem/particles", "angular_velocity_rad_s", "rad/s", {s, balls, 3}, std::move(w)});
  return rec;
}

rig::Recording with_lead_in(const rig::Recording& run, double lead_in_s) {
  const auto lead = static_cast<std::size_t>(std::llround(lead_in_s * run.sample_rate_hz));
  rig::Recording rec;
  rec.source = run.source;
  rec.sample_rate_hz = run.sample_rate_hz;
  rec.start_time = run.start_time;
  rec.metadata = run.metadata;
  rec.provenance = run.provenance;
  rec.truth = run.truth;
  for (const rig::Channel& c : run.channels) {
    rig::Channel held = c;
    held.samples.assign(lead, c.samples.empty() ? 0.0 : c.samples.front());
    held.samples.insert(held.samples.end(), c.samples.begin(), c.samples.end());
    rec.channels.push_back(std::move(held));
  }
  const double moved = static_cast<double>(lead) / run.sample_rate_hz;
  rec.metadata["dem_release_time_s"] = run.number("dem_release_time_s") + moved;
  rec.metadata["dem_lead_in_s"] = moved;
  return rec;
}

}  // namespace damprig::dem_recording
