// A DEM run of the rig's procedure: balls in the tip container of the rotating beam, settled, held at
// a tip displacement by the cam, released onto the equivalent SDOF beam, free decay recorded.
// The case file (TOML) is documented key by key in docs/dem-case.md.
//
// Procedure, in three phases that a caller can run separately and cache (a calibration settles a bed
// once and releases it with many contact parameters):
//   1. settle_bed: insert N balls at random non-overlapping positions in the cavity (seeded), or the
//      explicit ones, and settle them with the container fixed until the kinetic energy is below
//      settle_kinetic_energy_j or settle_max_s has passed (settle_max_s = 0: no settling);
//   2. ramp_bed: move the tip quasi-statically to release_displacement_m (a cosine ramp over
//      ramp_s); only the SDOF beam is displaced by the cam, other motions skip this phase;
//   3. record_release: the record starts: hold (at least hold_min_s, then until quiet, at most
//      hold_max_s; 0: none), release onto m_e y'' + c_e y' + k_e y = F_walls (or the fixed or
//      prescribed motion), record the decay for decay_s, or until decay_cycles cycles, or until a
//      cycle's amplitude is below stop_amplitude_m.
// Every time in a DemRunResult (samples, snapshots, the release) counts from the record's first
// sample; record_start_time_s says when that was since the insertion.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "damprig/dem/simulation.hpp"

namespace damprig::dem {

enum class CavityAxis { kRadial, kVibration };

// The equivalent beam at one rotation speed (a row of a case's beam table).
struct BeamPoint {
  double rotation_speed_rev_s = 0.0;
  double equivalent_mass_kg = 0.0;
  double natural_frequency_hz = 0.0;
  double damping_ratio = 0.0;
};

struct DemCase {
  std::filesystem::path source;
  // Particles.
  int count = 100;
  double ball_diameter_m = 0.003;
  Material ball_material;
  std::uint64_t seed = 1;
  std::vector<Sphere> explicit_balls;  // used instead of random insertion when given
  // Walls and contacts.
  Material wall_material;
  NormalModel model = NormalModel::kHertzMindlin;
  ContactProperties ball_ball{0.8, 0.3};
  ContactProperties ball_wall{0.8, 0.3};
  RollingModel rolling = RollingModel::kNone;
  double reference_speed_m_s = 1.0;
  // Cavity at radius R from the rotation axis.
  double cavity_diameter_m = 0.012;
  double cavity_depth_m = 0.016;
  CavityAxis cavity_axis = CavityAxis::kRadial;
  double radius_m = 0.45;
  // Frame and beam.
  double rotation_speed_rev_s = 0.0;
  double gravity_m_s2 = 9.81;  // along -z, the vibration (and rotation) axis
  ContainerMotion motion = ContainerMotion::kSdof;
  double equivalent_mass_kg = 0.0943;
  double natural_frequency_hz = 10.0;
  double damping_ratio = 0.003;
  std::vector<BeamPoint> beam_table;  // m_e, f_n, zeta against Omega (empty: the constants above)
  double prescribed_amplitude_m = 0.0;
  double prescribed_frequency_hz = 0.0;
  // Procedure.
  double settle_max_s = 0.3;
  double settle_kinetic_energy_j = 1e-9;
  double release_displacement_m = 0.004;
  double ramp_s = 0.05;
  double hold_min_s = 0.1;  // the shortest recorded hold (the segmentation needs one), at most hold_max_s
  double hold_max_s = 0.1;
  double decay_s = 1.0;
  long decay_cycles = 0;          // stop after this many cycles of the decay (0: no limit)
  double stop_amplitude_m = 0.0;  // stop once a cycle's amplitude is below this (0: no limit)
  double time_step_s = 0.0;       // 0: the stable step
  double output_interval_s = 2e-4;
  std::string container_id = "DEM";
  // Output and execution.
  double snapshot_interval_s = 0.0;  // particle states every this often (0: at the release and the end)
  int threads = 1;
};

// Reads a case file; throws damprig::Error naming the file, line and key (unknown keys included,
// with the nearest known one), then validates it.
DemCase read_dem_case(const std::filesystem::path& path);

// Checks every value of a case against its physical range (restitution in (0, 1], Poisson ratio in
// (-1, 0.5), 1 to 100000 balls, ...); throws damprig::Error naming the file, table and key. Every
// way a case is built (file, sweep, tests, benches) passes here: run_dem_case calls it.
void validate_dem_case(const DemCase& c);

// The balls at one instant (world frame of the beam) [s, m, m/s, rad/s].
struct Snapshot {
  double time_s = 0.0;  // since the record's first sample
  double container_displacement_m = 0.0;
  std::vector<Sphere> balls;
};

struct DemRunResult {
  double sample_rate_hz = 0.0;
  std::vector<double> tip_displacement_m;  // from the hold, every output interval
  std::size_t release_index = 0;           // first sample after the release
  double record_start_time_s = 0.0;        // the first sample's time since the insertion [s]
  double release_time_s = 0.0;             // the release, since the first sample [s]
  long decay_cycles = 0;                   // cycles counted in the decay (when a stop rule asks)
  std::string stop_reason;                 // decay_s, decay_cycles or stop_amplitude_m
  std::vector<double> kinetic_energy_j;    // balls, translational + rotational
  std::vector<double> dissipated_energy_j;  // since the hold, then since the release
  std::vector<EnergyState> energy;          // the whole bookkeeping at every sample (since the start)
  std::vector<double> granular_temperature_j;  // at every sample
  std::vector<Snapshot> snapshots;          // every snapshot_interval_s from the hold on, or at the
                                            // release and the end
  long steps = 0;
  double time_step_s = 0.0;
  double wall_time_s = 0.0;
  double particle_steps_per_second = 0.0;
  // |E(end) - E(release) + dissipated - container work| over the decay, relative to the mechanical
  // energy at the release or the energy dissipated or worked, whichever is larger.
  double energy_balance_error = 0.0;
  double fill_height_m = 0.0;         // bed height along the cavity axis after settling (BedMeasure)
  double equivalent_layers = 0.0;     // n_d = fill height / ball diameter
  double packing_fraction = 0.0;
  double bulk_packing_fraction = 0.0;
  std::vector<Sphere> final_balls;
};

// The case with m_e, f_n and zeta interpolated (linearly) from its beam table at its rotation speed;
// the case itself when it has no table. Throws damprig::Error naming the file when the speed lies
// outside the table.
DemCase beam_at_speed(const DemCase& c);

// The walls, contact laws and frame of a case (container fixed), and its balls: the explicit ones
// or N at random non-overlapping positions in the cavity (seeded).
SimulationSetup simulation_setup(const DemCase& c);
std::vector<Sphere> insert_balls(const DemCase& c);

// A settled bed along the cavity axis, measured from the end cap the net body force presses it on:
// fill height h = 2 <z> (twice the mean height of the ball centres, which is h/2 for a bed of
// uniform density and does not depend on the roughness of the free surface), n_d = h/d and the
// packing fraction (ball volume over the cavity volume below h), and the bulk packing fraction in
// the band from 2 d above the cap to 2 d below h (without the ordered first layers and the loose
// free surface; 0 when the bed is too shallow).
struct BedMeasure {
  double fill_height_m = 0.0;
  double equivalent_layers = 0.0;
  double packing_fraction = 0.0;
  double bulk_packing_fraction = 0.0;
};
BedMeasure measure_bed(const DemCase& c, const std::vector<Sphere>& balls);

// The time step a case runs at: time_step_s, or the stable step when 0; throws damprig::Error
// naming the file when time_step_s exceeds the stable step.
double case_time_step_s(const DemCase& c);

// A phase's bed and its cost.
struct BedPhase {
  BedState bed;
  long steps = 0;
  double wall_time_s = 0.0;
};

// The phases (see the top of this file); `progress(fraction)` is called now and then (from this
// thread) with the phase's own fraction. A saved bed passed in must be the case's balls (count and
// diameter; damprig::Error otherwise); its contact laws and beam are the case's.
BedPhase settle_bed(const DemCase& c, const std::function<void(double)>& progress = {});
BedPhase ramp_bed(const DemCase& c, const BedState& settled, const std::function<void(double)>& progress = {});
// A bed of stage kAtRelease is released at once (no hold is recorded). `at_release`, when given,
// receives the bed at the instant before the release.
DemRunResult record_release(const DemCase& c, const BedState& start, const std::function<void(double)>& progress = {},
                            BedState* at_release = nullptr);

// The three phases in a row; `progress(fraction)` is called now and then (from this thread).
DemRunResult run_dem_case(const DemCase& c, const std::function<void(double)>& progress = {});

}  // namespace damprig::dem
