#include "damprig/dem/procedure.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <string_view>

#include "damprig/core/error.hpp"
#include "damprig/dem/diagnostics.hpp"

namespace damprig::dem {
namespace {

using damprig::detail::message;
constexpr double kPi = std::numbers::pi;
// The limits of a runnable case (case_time_step_s): the shortest step, the fewest steps a period of
// the container's motion, and the most steps of a whole procedure (a 54-ball bed takes about 7 us
// a step on one core: 1e12 steps are months).
constexpr double kShortestTimeStepS = 1e-15;
constexpr double kStepsPerPeriod = 100.0;
constexpr double kMostSteps = 1e12;

}  // namespace

namespace {

double kinetic(const EnergyState& e) { return e.translational_j + e.rotational_j; }

// The fastest impact to expect: the beam swinging from its release displacement, a shaken
// container, an explicit ball thrown in at its own speed, and 1 m/s.
double impact_speed_bound_m_s(const DemCase& c) {
  const double omega_n = 2.0 * kPi * c.natural_frequency_hz;
  double bound = std::max(1.0, 2.0 * omega_n * std::abs(c.release_displacement_m) + 1.0);
  // A shaken container and balls thrown in by a validation case set the impacts as well.
  if (c.motion == ContainerMotion::kPrescribed) {
    bound = std::max(
        bound,
        2.0 * 2.0 * kPi * c.prescribed_frequency_hz * std::abs(c.prescribed_amplitude_m) + 1.0);
  }
  for (const Sphere& b : c.explicit_balls)
    bound = std::max(bound, 2.0 * b.velocity_m_s.norm() + 1.0);
  return bound;
}

// How far the cam displaces the container: only the beam (SDOF) is displaced; a fixed or prescribed
// container stays where it is until its motion starts.
double cam_displacement_m(const DemCase& c) {
  return c.motion == ContainerMotion::kSdof ? c.release_displacement_m : 0.0;
}

// sim.run, with the case's file named in what it throws (a step beyond the stable one, a run that
// diverged).
void advance(Simulation& sim, const DemCase& c, double dt, long steps, double speed) {
  try {
    sim.run(dt, steps, speed);
  } catch (const Error& e) {
    throw Error(
        message(c.source.empty() ? std::string("DEM case") : c.source.string(), ": ", e.what()));
  }
}

// The phases' simulation: a fresh bed or a saved one, the container held where the bed has it.
Simulation held_simulation(const DemCase& c, const BedState& bed) {
  Simulation sim = Simulation::restore(simulation_setup(c), bed);
  ContainerSetup held;
  held.motion = ContainerMotion::kFixed;
  sim.set_container(held, bed.container_displacement_m, bed.container_velocity_m_s);
  return sim;
}

// A saved bed must be the case's balls in the case's cavity (its contact laws and beam may differ).
void check_bed_fits(const DemCase& c, const BedState& bed) {
  const std::string file = c.source.empty() ? std::string("DEM case") : c.source.string();
  if (static_cast<int>(bed.balls.size()) != c.count) {
    throw Error(message(file,
                        ": the saved bed holds ",
                        bed.balls.size(),
                        " balls, the case [particles] count = ",
                        c.count));
  }
  for (const Sphere& b : bed.balls) {
    if (std::abs(2.0 * b.radius_m - c.ball_diameter_m) > 1e-9 * c.ball_diameter_m) {
      throw Error(message(file,
                          ": the saved bed's balls are ",
                          2.0 * b.radius_m,
                          " m across, the case's diameter_m = ",
                          c.ball_diameter_m));
    }
  }
  // Every ball inside the case's cavity, whose walls sit where the bed's container displacement
  // put them (a ball may press into a wall by a fifth of its radius at most: a contact's overlap
  // is far less).
  const SimulationSetup s = simulation_setup(c);
  const Eigen::Vector3d shift = bed.container_displacement_m * s.container.vibration_axis;
  for (std::size_t k = 0; k < bed.balls.size(); ++k) {
    const Sphere& b = bed.balls[k];
    const double slack = 0.2 * b.radius_m;
    double beyond = 0.0;
    for (const PlaneWall& p : s.planes)
      beyond =
          std::max(beyond, b.radius_m - slack - (b.position_m - p.point_m - shift).dot(p.normal));
    for (const CylinderWall& w : s.cylinders) {
      const Eigen::Vector3d d = b.position_m - w.point_m - shift;
      const double across = (d - d.dot(w.axis) * w.axis).norm();
      beyond = std::max(beyond, across + b.radius_m - slack - w.radius_m);
    }
    if (beyond > 0.0) {
      throw Error(message(file,
                          ": the saved bed's ball ",
                          k,
                          " lies ",
                          beyond,
                          " m beyond the case's cavity (",
                          c.cavity_diameter_m,
                          " m across, ",
                          c.cavity_depth_m,
                          " m deep, ",
                          c.radius_m,
                          " m from the axis): the bed was saved in another cavity"));
    }
  }
}

}  // namespace

void check_bed_geometry(const DemCase& c,
                        const std::map<std::string, BedAttribute>& attributes,
                        const std::string& bed_file) {
  const std::pair<const char*, double> keys[] = {{"cavity_diameter_m", c.cavity_diameter_m},
                                                 {"cavity_depth_m", c.cavity_depth_m},
                                                 {"radius_m", c.radius_m},
                                                 {"rotation_speed_rev_s", c.rotation_speed_rev_s}};
  for (const auto& [key, value] : keys) {
    const auto it = attributes.find(key);
    if (it == attributes.end() || !std::holds_alternative<double>(it->second)) continue;
    const double saved = std::get<double>(it->second);
    if (std::abs(saved - value) > 1e-9 * std::max(std::abs(saved), std::abs(value))) {
      throw Error(message(bed_file,
                          ": the bed was saved with ",
                          key,
                          " = ",
                          saved,
                          ", the case ",
                          c.source.string(),
                          " has ",
                          value,
                          ": a bed runs only in the cavity, radius and speed it was made in"));
    }
  }
}

double case_time_step_s(const DemCase& c) {
  validate_dem_case(c);
  // The stable step depends on the ball and the contact laws only: one ball in the cavity's centre.
  Sphere ball;
  ball.radius_m = 0.5 * c.ball_diameter_m;
  for (const Sphere& b : c.explicit_balls)
    ball.radius_m = std::min(ball.radius_m, b.radius_m);  // the smallest is stiffest
  ball.position_m = {c.radius_m, 0.0, 0.0};
  const Simulation probe(simulation_setup(c), std::vector<Sphere>{ball});
  // time_step_factor scales the limit and the default step alike (coarser than 1: a checked
  // approximation, see dem_case.hpp).
  const double stable = probe.stable_time_step_s(impact_speed_bound_m_s(c)) * c.time_step_factor;
  const std::string file = c.source.empty() ? std::string("DEM case") : c.source.string();
  // Sizes, densities and moduli that are each valid can still give no usable step when they lie
  // near the limits of a double: none at all (it underflows), or one longer than the motion it has
  // to follow (balls so soft or heavy that they fall through the walls in one step).
  if (!(stable >= kShortestTimeStepS) || !std::isfinite(stable)) {
    throw Error(message(
        file,
        ": the balls and walls give a stable time step of ",
        stable,
        " s, outside what the DEM can run (from ",
        kShortestTimeStepS,
        " s; 0.2 of the Rayleigh time and 1/20 of the contact time at impacts up to ",
        impact_speed_bound_m_s(c),
        " m/s, from [particles] diameter_m, density_kg_m3, youngs_modulus_pa, poisson_ratio, the "
        "[walls] moduli, [contact] reference_speed_m_s for the linear law, and the beam's speed at "
        "the release)"));
  }
  const double dt = c.time_step_s > 0.0 ? c.time_step_s : stable;
  if (dt > stable) {
    throw Error(message(file,
                        ": time_step_s = ",
                        dt,
                        " s exceeds the stability limit ",
                        stable,
                        " s (",
                        c.time_step_factor,
                        " x the stable step)"));
  }
  if (dt > c.output_interval_s) {
    throw Error(message(
        file,
        ": the time step ",
        dt,
        " s is longer than [procedure] output_interval_s = ",
        c.output_interval_s,
        " s: each sample needs a step at least (a step this long comes from soft or heavy balls: "
        "0.2 of the Rayleigh time)"));
  }
  // The fastest motion of the container must be followed by enough steps a period.
  const auto resolve = [&](const char* key, double hz) {
    if (hz * dt > 1.0 / kStepsPerPeriod) {
      throw Error(message(file,
                          ": [beam] ",
                          key,
                          " = ",
                          hz,
                          " Hz: the time step ",
                          dt,
                          " s gives ",
                          1.0 / (hz * dt),
                          " steps a period, fewer than ",
                          kStepsPerPeriod,
                          " (a beam too stiff for the balls, or balls too soft for the beam)"));
    }
  };
  if (c.motion == ContainerMotion::kSdof) {
    resolve("natural_frequency_hz", c.natural_frequency_hz);
    for (const BeamPoint& p : c.beam_table)
      resolve("natural_frequency_hz (table row)", p.natural_frequency_hz);
  }
  if (c.motion == ContainerMotion::kPrescribed) resolve("frequency_hz", c.prescribed_frequency_hz);
  // The cam's cosine ramp peaks at pi d / 2 ramp_s: faster than the impacts the step was chosen
  // for, it throws the bed (ramp_s = 1e-300 moved the walls 4 mm in one step and the run diverged).
  const double ramp_speed =
      cam_displacement_m(c) != 0.0 ? kPi * std::abs(cam_displacement_m(c)) / (2.0 * c.ramp_s) : 0.0;
  if (ramp_speed > impact_speed_bound_m_s(c)) {
    throw Error(message(file,
                        ": [procedure] ramp_s = ",
                        c.ramp_s,
                        " s moves the tip at up to ",
                        ramp_speed,
                        " m/s, faster than the impacts the time step is chosen for (",
                        impact_speed_bound_m_s(c),
                        " m/s): the ramp must take at least ",
                        kPi * std::abs(cam_displacement_m(c)) / (2.0 * impact_speed_bound_m_s(c)),
                        " s"));
  }
  // A snapshot holds every ball: one each step filled the memory of a short run.
  if (c.snapshot_interval_s > 0.0 && c.snapshot_interval_s < c.output_interval_s) {
    throw Error(message(file,
                        ": [procedure] snapshot_interval_s = ",
                        c.snapshot_interval_s,
                        " s is shorter than output_interval_s = ",
                        c.output_interval_s,
                        " s"));
  }
  const double steps = (c.settle_max_s + c.ramp_s + c.hold_max_s + c.decay_s) / dt;
  if (!(steps <= kMostSteps)) {
    throw Error(message(file,
                        ": the procedure's ",
                        c.settle_max_s + c.ramp_s + c.hold_max_s + c.decay_s,
                        " s (settle_max_s + ramp_s + hold_max_s + decay_s) would take ",
                        steps,
                        " steps of ",
                        dt,
                        " s, more than ",
                        kMostSteps,
                        " (months on one core)"));
  }
  return dt;
}

BedPhase settle_bed(const DemCase& c, const std::function<void(double)>& progress) {
  const double dt = case_time_step_s(c);
  const auto started = std::chrono::steady_clock::now();
  Simulation sim(simulation_setup(c), insert_balls(c));
  const double speed = impact_speed_bound_m_s(c);
  const long chunk = std::max(1L, static_cast<long>(1e-3 / dt));
  BedPhase out;
  while (sim.time_s() < c.settle_max_s) {
    advance(sim, c, dt, chunk, speed);
    out.steps += chunk;
    if (progress) progress(std::min(1.0, sim.time_s() / c.settle_max_s));
    if (kinetic(bed_energy(sim)) < c.settle_kinetic_energy_j) break;
  }
  out.bed = sim.state();
  out.bed.stage = BedStage::kSettled;
  out.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return out;
}

BedPhase ramp_bed(const DemCase& c,
                  const BedState& settled,
                  const std::function<void(double)>& progress) {
  validate_dem_case(c);
  check_bed_fits(c, settled);
  const double displacement = cam_displacement_m(c);
  BedPhase out;
  out.bed = settled;
  if (displacement == 0.0 || c.ramp_s == 0.0) return out;  // nothing to ramp: no time passes
  const double dt = case_time_step_s(c);
  const auto started = std::chrono::steady_clock::now();
  Simulation sim = held_simulation(c, settled);
  const double speed = impact_speed_bound_m_s(c);
  const long chunk = std::max(1L, static_cast<long>(1e-3 / dt));
  // A cosine ramp from where the container is to the release displacement, quasi-static.
  ContainerSetup held;
  held.motion = ContainerMotion::kFixed;
  const double from = settled.container_displacement_m;
  const long ramp_steps = std::max(1L, static_cast<long>(c.ramp_s / dt));
  for (long k = 1; k <= ramp_steps; ++k) {
    const double phase = kPi * static_cast<double>(k) / static_cast<double>(ramp_steps);
    const double y = from + (displacement - from) * 0.5 * (1.0 - std::cos(phase));
    const double v = (displacement - from) * 0.5 * std::sin(phase) * kPi / c.ramp_s;
    sim.set_container(held, y, v);
    advance(sim, c, dt, 1, speed);
    ++out.steps;
    if (progress && k % chunk == 0)
      progress(static_cast<double>(k) / static_cast<double>(ramp_steps));
  }
  sim.set_container(held, displacement, 0.0);
  out.bed = sim.state();
  out.bed.stage = BedStage::kSettled;
  out.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return out;
}

DemRunResult record_release(const DemCase& c,
                            const BedState& start,
                            const std::function<void(double)>& progress,
                            BedState* at_release) {
  const double dt = case_time_step_s(c);
  check_bed_fits(c, start);
  const auto started = std::chrono::steady_clock::now();
  Simulation sim = held_simulation(c, start);
  const double speed = impact_speed_bound_m_s(c);
  DemRunResult out;
  out.time_step_s = dt;
  const BedMeasure measure = measure_bed(c, sim.spheres());
  out.fill_height_m = measure.fill_height_m;
  out.equivalent_layers = measure.equivalent_layers;
  out.packing_fraction = measure.packing_fraction;
  out.bulk_packing_fraction = measure.bulk_packing_fraction;
  const long per_sample = std::max(1L, static_cast<long>(std::lround(c.output_interval_s / dt)));
  out.sample_rate_hz = 1.0 / (static_cast<double>(per_sample) * dt);
  // Snapshots every per_snapshot steps (0: only at the release and the end); the samples and
  // snapshots fall on multiples of `unit` steps.
  const long per_snapshot =
      c.snapshot_interval_s > 0.0
          ? std::max(1L, static_cast<long>(std::lround(c.snapshot_interval_s / dt)))
          : 0;
  const long unit = per_snapshot > 0 ? std::gcd(per_sample, per_snapshot) : per_sample;
  long recorded_steps = 0;
  // Every time of the record counts from its first sample (the start of the hold).
  out.record_start_time_s = sim.time_s();
  const auto snapshot = [&] {
    out.snapshots.push_back(
        {sim.time_s() - out.record_start_time_s, sim.container_displacement_m(), sim.spheres()});
  };
  double d0 = 0.0;
  const auto sample = [&] {
    const EnergyState e = bed_energy(sim);
    out.tip_displacement_m.push_back(sim.container_displacement_m());
    out.kinetic_energy_j.push_back(kinetic(e));
    out.dissipated_energy_j.push_back(c.energy_books ? e.dissipated() - d0
                                                     : std::numeric_limits<double>::quiet_NaN());
    out.energy.push_back(e);
    out.granular_temperature_j.push_back(granular_temperature_j(sim));
    for (long done = 0; done < per_sample; done += unit) {
      if (per_snapshot > 0 && recorded_steps % per_snapshot == 0) snapshot();
      advance(sim, c, dt, unit, speed);
      recorded_steps += unit;
    }
    out.steps += per_sample;
  };
  const double expected_s = c.hold_max_s + c.decay_s;
  const auto report = [&] {
    if (progress) progress(std::min(1.0, (sim.time_s() - out.record_start_time_s) / expected_s));
  };
  // The hold, recorded as on the rig (the segmentation looks for the release after it): at least
  // hold_min_s (or hold_max_s, when shorter), then until the bed is quiet or hold_max_s has passed.
  // A saved bed at the release is released at once.
  if (start.stage != BedStage::kAtRelease) {
    const double hold_min = std::min(c.hold_min_s, c.hold_max_s);
    d0 = bed_energy(sim).dissipated();
    const double hold_start = sim.time_s();
    const double sample_s = static_cast<double>(per_sample) * dt;
    while (sim.time_s() - hold_start + 0.5 * sample_s < c.hold_max_s) {
      sample();
      if (sim.time_s() - hold_start + 0.5 * sample_s >= hold_min &&
          kinetic(bed_energy(sim)) < c.settle_kinetic_energy_j)
        break;
    }
    report();
  }
  if (at_release != nullptr) {
    *at_release = sim.state();
    at_release->stage = BedStage::kAtRelease;
  }

  // Release onto the beam (or the validation motions).
  const double omega_n = 2.0 * kPi * c.natural_frequency_hz;
  ContainerSetup beam;
  beam.motion = c.motion;
  beam.mass_kg = c.equivalent_mass_kg;
  beam.stiffness_n_m = c.equivalent_mass_kg * omega_n * omega_n;
  beam.damping_n_s_m = 2.0 * c.damping_ratio * c.equivalent_mass_kg * omega_n;
  beam.amplitude_m = c.prescribed_amplitude_m;
  beam.frequency_hz = c.prescribed_frequency_hz;
  beam.start_time_s = sim.time_s();  // the prescribed motion's phase 0 is the release
  sim.set_container(
      beam, c.motion == ContainerMotion::kSdof ? sim.container_displacement_m() : 0.0, 0.0);
  out.release_index = out.tip_displacement_m.size();
  out.release_time_s = sim.time_s() - out.record_start_time_s;
  if (per_snapshot == 0) snapshot();
  const EnergyState at = bed_energy(sim);
  d0 = at.dissipated();
  // The decay until decay_s, or after decay_cycles cycles, or once a cycle's amplitude (half its
  // peak-to-peak) is below stop_amplitude_m. Cycles are counted between confirmed extremes: a
  // maximum once y has fallen 1 % of the release displacement below it, a minimum likewise.
  const long samples = static_cast<long>(c.decay_s * out.sample_rate_hz);
  const double hysteresis = 0.01 * std::abs(c.release_displacement_m);
  double high = -std::numeric_limits<double>::infinity(),
         low = std::numeric_limits<double>::infinity();
  double last_min = std::numeric_limits<double>::quiet_NaN();
  bool rising = false;  // the release is at a maximum: the first extreme to find is a minimum
  out.stop_reason = "decay_s";
  for (long k = 0; k < samples; ++k) {
    sample();
    if (k % 50 == 0) report();
    if (c.motion != ContainerMotion::kSdof || (c.decay_cycles == 0 && c.stop_amplitude_m == 0.0))
      continue;
    const double y = sim.container_displacement_m();
    high = std::max(high, y);
    low = std::min(low, y);
    if (!rising && y > low + hysteresis) {  // a minimum is confirmed
      last_min = low;
      rising = true;
      high = y;
    } else if (rising && y < high - hysteresis) {  // a maximum after a minimum: one more cycle
      ++out.decay_cycles;
      rising = false;
      low = y;
      const double amplitude = 0.5 * (high - last_min);
      if (c.decay_cycles > 0 && out.decay_cycles >= c.decay_cycles) {
        out.stop_reason = "decay_cycles";
        break;
      }
      if (c.stop_amplitude_m > 0.0 && amplitude < c.stop_amplitude_m) {
        out.stop_reason = "stop_amplitude_m";
        break;
      }
    }
  }
  if (per_snapshot == 0) snapshot();
  const EnergyState end = bed_energy(sim);
  // The balance over the decay: what the bed and beam lost is what was dissipated less the work of
  // a driven container, relative to the mechanical energy at the release or the energy that passed
  // through, whichever is larger (the potential energy's origin is arbitrary: it is left out of the
  // scale).
  const double imbalance = (end.total() - at.total()) + (end.dissipated() - at.dissipated()) -
                           (end.container_work_j - at.container_work_j);
  const double mechanical = at.translational_j + at.rotational_j + at.normal_elastic_j +
                            at.tangential_elastic_j + at.rolling_elastic_j +
                            at.container_kinetic_j + at.container_potential_j;
  const double scale = std::max({mechanical,
                                 end.dissipated() - at.dissipated(),
                                 std::abs(end.container_work_j - at.container_work_j)});
  out.energy_balance_error = scale > 0.0 ? std::abs(imbalance) / scale : 0.0;
  if (!c.energy_books) out.energy_balance_error = std::numeric_limits<double>::quiet_NaN();
  out.final_balls = sim.spheres();
  out.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  out.particle_steps_per_second =
      out.wall_time_s > 0.0 ? static_cast<double>(out.steps) *
                                  static_cast<double>(sim.spheres().size()) / out.wall_time_s
                            : 0.0;
  return out;
}

DemRunResult run_dem_case(const DemCase& c, const std::function<void(double)>& progress) {
  validate_dem_case(c);  // every way a case is built (file, sweep, tests, benches) passes here
  // Progress by simulated time over the three phases.
  const double total = c.settle_max_s + c.ramp_s + c.hold_max_s + c.decay_s;
  return run_from_bed(c, std::nullopt, [&](const char* phase, double f) {
    if (!progress) return;
    const std::string_view name(phase);
    const double before = name == "settling" ? 0.0
                          : name == "ramp"   ? c.settle_max_s
                                             : c.settle_max_s + c.ramp_s;
    const double length = name == "settling" ? c.settle_max_s
                          : name == "ramp"   ? c.ramp_s
                                             : c.hold_max_s + c.decay_s;
    progress((before + f * length) / total);
  });
}

void check_bed_for_case(const DemCase& c,
                        const BedState& bed,
                        const std::map<std::string, BedAttribute>& attributes,
                        const std::string& bed_file) {
  check_bed_geometry(c, attributes, bed_file);
  try {
    if (static_cast<int>(bed.balls.size()) != c.count) {
      throw Error(message("it holds ",
                          bed.balls.size(),
                          " balls, ",
                          c.source.string(),
                          " has [particles] count = ",
                          c.count));
    }
    (void)Simulation::restore(simulation_setup(c), bed);
  } catch (const Error& e) {
    throw Error(message(bed_file, ": does not fit ", c.source.string(), ": ", e.what()));
  }
}

DemRunResult run_from_bed(const DemCase& c,
                          const std::optional<BedState>& bed,
                          const std::function<void(const char*, double)>& progress,
                          const std::function<void(const BedState&)>& on_settled,
                          BedState* at_release) {
  const auto started = std::chrono::steady_clock::now();
  const auto phase = [&progress](const char* name) {
    return [&progress, name](double fraction) {
      if (progress) progress(name, fraction);
    };
  };
  long steps = 0;
  std::optional<BedMeasure> settled_measure;
  BedState start;
  if (!bed || bed->stage == BedStage::kInserted) {
    const BedPhase settled = settle_bed(c, phase("settling"));
    start = settled.bed;
    steps += settled.steps;
    settled_measure = measure_bed(c, start.balls);
    if (on_settled) on_settled(start);
  } else {
    start = *bed;
  }
  if (start.stage == BedStage::kSettled) {
    const BedPhase ramped = ramp_bed(c, start, phase("ramp"));
    start = ramped.bed;
    steps += ramped.steps;
  }
  DemRunResult r = record_release(c, start, phase("hold and decay"), at_release);
  if (settled_measure) {
    r.fill_height_m = settled_measure->fill_height_m;
    r.equivalent_layers = settled_measure->equivalent_layers;
    r.packing_fraction = settled_measure->packing_fraction;
    r.bulk_packing_fraction = settled_measure->bulk_packing_fraction;
  }
  r.steps += steps;
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  r.particle_steps_per_second =
      r.wall_time_s > 0.0 ? static_cast<double>(r.steps) * c.count / r.wall_time_s : 0.0;
  return r;
}

}  // namespace damprig::dem
