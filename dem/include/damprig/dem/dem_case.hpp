// A DEM case: balls in the tip container of the rotating beam, the contact laws, the frame, the
// equivalent beam and the procedure's settings (procedure.hpp runs it). The case file (TOML) is
// documented key by key in docs/dem-case.md.
#pragma once

#include <filesystem>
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
  double hold_min_s =
      0.1;  // the shortest recorded hold (the segmentation needs one), at most hold_max_s
  double hold_max_s = 0.1;
  double decay_s = 1.0;
  long decay_cycles = 0;          // stop after this many cycles of the decay (0: no limit)
  double stop_amplitude_m = 0.0;  // stop once a cycle's amplitude is below this (0: no limit)
  double time_step_s = 0.0;       // 0: the stable step (times time_step_factor)
  // The step limit in stable steps (0.2 Rayleigh time, 1/20 of the contact time), in (0, 2]: above
  // 1 a coarser step than the accuracy rule, a cost control whose effect on the damping the user
  // checks (docs/dem-fit.md, "Cost control").
  double time_step_factor = 1.0;
  double output_interval_s = 2e-4;
  // Book every contact's dissipation, for the energy balance and the dissipation series; false:
  // the same motion to the bit, about 7-10 % faster, no contact dissipation and no balance (a
  // calibration's runs, SimulationSetup::energy_books).
  bool energy_books = true;
  std::string container_id = "DEM";
  // Output and execution.
  double snapshot_interval_s =
      0.0;  // particle states every this often (0: at the release and the end)
  int threads = 1;
};

// Reads a case file; throws damprig::Error naming the file, line and key (unknown keys included,
// with the nearest known one), then validates it.
DemCase read_dem_case(const std::filesystem::path& path);

// Checks every value of a case against its physical range (restitution in (0, 1], Poisson ratio in
// (-1, 0.5), 1 to 100000 balls, ...); throws damprig::Error naming the file, table and key. Every
// way a case is built (file, sweep, tests, benches) passes here: run_dem_case calls it.
void validate_dem_case(const DemCase& c);

// The case with m_e, f_n and zeta interpolated (linearly) from its beam table at its rotation
// speed; the case itself when it has no table. Throws damprig::Error naming the file when the speed
// lies outside the table.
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

}  // namespace damprig::dem
