// The rig's procedure on a DEM case (dem_case.hpp): balls settled in the tip container, held at a
// tip displacement by the cam, released onto the equivalent SDOF beam, free decay recorded.
//
// Procedure, in three phases that a caller can run separately and cache (a calibration settles a
// bed once and releases it with many contact parameters):
//   1. settle_bed: insert N balls at random non-overlapping positions in the cavity (seeded), or
//   the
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

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "damprig/dem/bed_state.hpp"
#include "damprig/dem/dem_case.hpp"

namespace damprig::dem {

// The balls at one instant (world frame of the beam) [s, m, m/s, rad/s].
struct Snapshot {
  double time_s = 0.0;  // since the record's first sample
  double container_displacement_m = 0.0;
  std::vector<Sphere> balls;
};

struct DemRunResult {
  double sample_rate_hz = 0.0;
  std::vector<double> tip_displacement_m;   // from the hold, every output interval
  std::size_t release_index = 0;            // first sample after the release
  double record_start_time_s = 0.0;         // the first sample's time since the insertion [s]
  double release_time_s = 0.0;              // the release, since the first sample [s]
  long decay_cycles = 0;                    // cycles counted in the decay (when a stop rule asks)
  std::string stop_reason;                  // decay_s, decay_cycles or stop_amplitude_m
  std::vector<double> kinetic_energy_j;     // balls, translational + rotational
  std::vector<double> dissipated_energy_j;  // since the hold, then since the release
  std::vector<EnergyState> energy;  // the whole bookkeeping at every sample (since the start)
  std::vector<double> granular_temperature_j;  // at every sample
  std::vector<Snapshot> snapshots;  // every snapshot_interval_s from the hold on, or at the
                                    // release and the end
  long steps = 0;
  double time_step_s = 0.0;
  double wall_time_s = 0.0;
  double particle_steps_per_second = 0.0;
  // |E(end) - E(release) + dissipated - container work| over the decay, relative to the mechanical
  // energy at the release or the energy dissipated or worked, whichever is larger.
  // NaN without the energy books (DemCase::energy_books), as dissipated_energy_j; energy then has
  // no contact dissipation.
  double energy_balance_error = 0.0;
  double fill_height_m = 0.0;      // bed height along the cavity axis after settling (BedMeasure)
  double equivalent_layers = 0.0;  // n_d = fill height / ball diameter
  double packing_fraction = 0.0;
  double bulk_packing_fraction = 0.0;
  std::vector<Sphere> final_balls;
};

// The time step a case runs at: time_step_s, or the stable step when 0; throws damprig::Error
// naming the file when time_step_s exceeds the stable step.
double case_time_step_s(const DemCase& c);

// A phase's bed and its cost.
struct BedPhase {
  BedState bed;
  long steps = 0;
  double wall_time_s = 0.0;
};

// The geometry a bed file was saved with (its attributes cavity_diameter_m, cavity_depth_m,
// radius_m, rotation_speed_rev_s, where present) against the case's; a difference throws
// damprig::Error naming the bed file, the key and both values.
void check_bed_geometry(const DemCase& c,
                        const std::map<std::string, BedAttribute>& attributes,
                        const std::string& bed_file);

// The phases (see the top of this file); `progress(fraction)` is called now and then (from this
// thread) with the phase's own fraction. A saved bed passed in must be the case's balls (count and
// diameter; damprig::Error otherwise); its contact laws and beam are the case's.
BedPhase settle_bed(const DemCase& c, const std::function<void(double)>& progress = {});
BedPhase ramp_bed(const DemCase& c,
                  const BedState& settled,
                  const std::function<void(double)>& progress = {});
// A bed of stage kAtRelease is released at once (no hold is recorded). `at_release`, when given,
// receives the bed at the instant before the release.
DemRunResult record_release(const DemCase& c,
                            const BedState& start,
                            const std::function<void(double)>& progress = {},
                            BedState* at_release = nullptr);

// The three phases in a row; `progress(fraction)` is called now and then (from this thread).
DemRunResult run_dem_case(const DemCase& c, const std::function<void(double)>& progress = {});

// A saved bed against the case it is to continue: its geometry (check_bed_geometry), its ball
// count and a restore of the simulation; a misfit throws damprig::Error "BED: does not fit CASE:
// why", before anything runs.
void check_bed_for_case(const DemCase& c,
                        const BedState& bed,
                        const std::map<std::string, BedAttribute>& attributes,
                        const std::string& bed_file);

// The phases from wherever a bed stands (`dem run --from-bed`): no bed, or an inserted one, is
// settled (the settled bed handed to `on_settled`, to be saved, and measured), a settled one
// ramped, then the release recorded (`at_release` as in record_release). `progress(phase,
// fraction)` names the phase: "settling", "ramp", "hold and decay". Steps and wall time are those
// of the whole run.
DemRunResult run_from_bed(const DemCase& c,
                          const std::optional<BedState>& bed,
                          const std::function<void(const char*, double)>& progress = {},
                          const std::function<void(const BedState&)>& on_settled = {},
                          BedState* at_release = nullptr);

}  // namespace damprig::dem
