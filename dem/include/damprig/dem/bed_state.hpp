// The state of a bed as a value: everything a simulation needs to go on from an instant, so that
// saving, restoring and continuing gives the same bits as a run that was never interrupted.
//
// What is state and what is setup: the balls (position, velocity, spin), the history of every
// contact (tangential spring, rolling torque, the stiffnesses they were stored with), the forces of
// the last evaluation (velocity Verlet's next half-kick uses them), the container's displacement
// and velocity, the time, and the energy bookkeeping (dissipation so far, the container's work, the
// reference positions of the potential energy). The walls, the contact laws, the frame and the
// container's motion law are setup (SimulationSetup): a state can be continued with other contact
// parameters, which is what a calibration does with a settled bed.
//
// File layout (HDF5, written atomically; docs/dem-case.md, "Bed files"):
//   /           attributes format = "damprig-bed", format_version = 1, stage, time_s, container_*,
//               provenance and the case's geometry (ball count and diameter, density, cavity)
//   /balls      radius_m [N], position_m, velocity_m_s, angular_velocity_rad_s, force_n, torque_nm,
//               wall_force_n, reference_position_m [N x 3], dissipated_j [N x 8]
//   /pairs      ball [P x 2] (ids, first < second), tangential_spring_m, rolling_torque_nm [P x 3],
//               stiffness [P x 2] (tangential N/m, rolling N m/rad), overlap_m [P]
//   /walls      ball_wall [W x 2] (ball id, wall index), the same history datasets
#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <map>
#include <string>
#include <variant>
#include <vector>

#include "damprig/dem/contact_law.hpp"

namespace damprig::dem {

struct Sphere {
  double radius_m = 0.0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_velocity_rad_s = Eigen::Vector3d::Zero();
};

// Energy dissipated by one ball's contacts so far [J]: ball-ball (the pairs it owns) normal
// damping, tangential damping, friction, rolling, then the same for its wall contacts.
using DissipationRecord = std::array<double, 8>;

// One ball-ball contact's history; `first` < `second` are the balls' ids (their index as given).
struct PairHistory {
  int first = 0;
  int second = 0;
  ContactHistory history;
};

// One ball-wall contact's history: the ball's id and the wall's index (planes, then cylinders).
struct WallHistory {
  int ball = 0;
  int wall = 0;
  ContactHistory history;
};

// Where in the rig's procedure a saved bed was taken.
enum class BedStage {
  kInserted,   // balls placed, not yet settled
  kSettled,    // settled in the fixed container (damprig dem run --save-settled)
  kAtRelease,  // held at the release displacement, quiet, the instant before the release
};

struct BedState {
  double time_s = 0.0;  // since the insertion [s]
  BedStage stage = BedStage::kInserted;
  std::vector<Sphere> balls;                          // in id order
  std::vector<Eigen::Vector3d> force_n;               // on each ball at the last evaluation [N]
  std::vector<Eigen::Vector3d> torque_nm;             // [N m]
  std::vector<Eigen::Vector3d> wall_force_n;          // on the walls from each ball [N]
  std::vector<Eigen::Vector3d> reference_position_m;  // origin of the potential energy [m]
  std::vector<DissipationRecord> dissipated_j;        // per ball, since the insertion [J]
  std::vector<PairHistory> pairs;                     // contacts only (overlap > 0)
  std::vector<WallHistory> walls;
  double container_displacement_m = 0.0;  // y [m]
  double container_velocity_m_s = 0.0;    // y' [m/s]
  double container_damper_dissipated_j = 0.0;
  double container_work_j = 0.0;  // done on the balls by a driven container [J]
};

// A bed with only its balls (at rest unless given): what a simulation starts from without a file.
BedState bed_of(std::vector<Sphere> balls);

// Writes `state` to `path` atomically (a temporary file beside it, then a rename), with
// `attributes` (text or numbers: provenance, the case's geometry) on the root group. Throws
// damprig::Error naming the file.
using BedAttribute = std::variant<double, std::string>;
void save_bed_state(const std::filesystem::path& path,
                    const BedState& state,
                    const std::map<std::string, BedAttribute>& attributes = {});

// Reads a bed file; throws damprig::Error naming the file and what is wrong (missing, not a bed
// file, inconsistent sizes, non-finite values, ids out of range). `attributes` receives the root
// group's attributes when given.
BedState load_bed_state(const std::filesystem::path& path,
                        std::map<std::string, BedAttribute>* attributes = nullptr);

const char* bed_stage_name(BedStage stage);

}  // namespace damprig::dem
