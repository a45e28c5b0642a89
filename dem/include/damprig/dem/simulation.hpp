// The soft-sphere DEM core: spheres, fixed walls (planes and the cavity's cylindrical side wall),
// body force, contacts with tangential history, velocity-Verlet integration.
//
// Frame: the simulation runs in the frame of the beam, which spins at Omega about `rotation_axis`
// through `rotation_centre_m`. Every ball feels its body acceleration (gravity), the centrifugal
// acceleration Omega^2 r_perp (its own distance from the axis) and the Coriolis acceleration
// -2 Omega x v.
// Container: all walls move together along `vibration_axis` by y(t) (container_motion.hpp): held,
// prescribed (y = A sin 2 pi f (t - t0), its own phase origin) or the mass of an equivalent SDOF
// oscillator m_e y'' + c_e y' + k_e y = F_walls, driven by the sum of the ball-wall contact forces.
// Contacts: a Verlet neighbour list (neighbour_list.hpp: pairs closer than r_i + r_j + skin, found
// with a cell grid), rebuilt when a ball has moved half the skin since the last build; the
// tangential and rolling springs live beside the list and are carried over at each rebuild. Walls
// are checked every step, except for the balls whose clearance from them at the last rebuild
// exceeds what the ball and the walls can have moved since. Without rolling resistance the contacts
// are updated a block at a time (ContactLaw::update_block, vectorised across the block), otherwise
// one at a time (ContactLaw::update): the same bits either way. Each ball sums its pairs' loads
// from one contiguous run (NeighbourList::end_load).
//
// State (bed_state.hpp): a simulation starts from a BedState and gives its state at any instant;
// continuing from a saved state gives the same bits as an uninterrupted run. The contact laws can
// be changed between two runs (set_contact_parameters), the balls and walls cannot.
//
// Threads (SimulationSetup::threads, OpenMP): pair forces are computed in parallel into per-pair
// slots and each ball then sums its own slots in a fixed order (body force, the pairs it owns, the
// pairs others own, walls), so that the result is the same bit for bit for any
// number of threads. Dissipation is accumulated per ball and summed only when asked for. Threads
// are used only while they pay: run() times blocks of steps with and without them and keeps the
// faster (on a machine whose cores are busy, spinning threads made a run 4 to 12 times slower than
// one).
//
// Integration: v(t + dt/2) = v(t) + a(t) dt/2; x(t + dt) = x(t) + v(t + dt/2) dt; forces at
// x(t + dt) with the half-step velocities; v(t + dt) = v(t + dt/2) + a(t + dt) dt/2; likewise for
// the spin. The time step is checked against stable_time_step_s() and a larger one is refused.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "damprig/dem/bed_state.hpp"
#include "damprig/dem/contact_law.hpp"
#include "damprig/dem/container_motion.hpp"
#include "damprig/dem/neighbour_list.hpp"

namespace damprig::dem {

// A plane wall through `point_m` whose unit normal points into the granular space.
struct PlaneWall {
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
};

// The side wall of a cylindrical cavity (balls inside): axis through `point_m` along unit `axis`.
struct CylinderWall {
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double radius_m = 0.0;
};

enum class ContainerMotion {
  kFixed,       // walls at rest
  kPrescribed,  // y = amplitude sin(2 pi frequency (t - start_time_s))
  kSdof,        // m_e y'' + c_e y' + k_e y = F_walls . vibration_axis
};

struct ContainerSetup {
  ContainerMotion motion = ContainerMotion::kFixed;
  Eigen::Vector3d vibration_axis = Eigen::Vector3d::UnitZ();
  double amplitude_m = 0.0;             // prescribed
  double frequency_hz = 0.0;            // prescribed
  double mass_kg = 0.0943;              // m_e (SDOF); Els (2009): 0.0943 kg for beam plus container
  double stiffness_n_m = 0.0;           // k_e
  double damping_n_s_m = 0.0;           // c_e
  double initial_displacement_m = 0.0;  // y(0)
  double initial_velocity_m_s = 0.0;    // y'(0)
  double start_time_s = 0.0;  // prescribed: y = A sin 2 pi f (t - start_time_s), its own phase 0
};

// The contact laws' parameters: what a calibration changes between two runs of one bed.
struct ContactParameters {
  NormalModel model = NormalModel::kHertzMindlin;
  RollingModel rolling = RollingModel::kNone;
  double particle_youngs_modulus_pa = 200e9;
  double particle_poisson_ratio = 0.3;
  double wall_youngs_modulus_pa = 200e9;
  double wall_poisson_ratio = 0.3;
  ContactProperties particle_particle;
  ContactProperties particle_wall;
  double reference_speed_m_s = 1.0;  // linear law only
};

struct SimulationSetup {
  Material particle_material;
  Material wall_material;
  NormalModel model = NormalModel::kHertzMindlin;
  RollingModel rolling = RollingModel::kNone;
  ContactProperties particle_particle;
  ContactProperties particle_wall;
  double reference_speed_m_s = 1.0;  // linear law only
  Eigen::Vector3d body_acceleration_m_s2 = Eigen::Vector3d::Zero();
  std::vector<PlaneWall> planes;
  std::vector<CylinderWall> cylinders;
  // Rotating frame.
  double rotation_speed_rad_s = 0.0;
  Eigen::Vector3d rotation_axis = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d rotation_centre_m = Eigen::Vector3d::Zero();
  ContainerSetup container;
  // Neighbour-list skin [m]; negative: 0.03 of the largest diameter (the numbers do not depend on
  // it; see skin_m()).
  double neighbour_skin_m = -1.0;
  int threads = 1;  // OpenMP threads; the result does not depend on it
  // Fewer threads are used when each would get fewer balls than this: a smaller step is shorter
  // than the threads' barriers.
  int min_balls_per_thread = 128;
  // Time blocks of steps with and without the threads and use them only while they are faster
  // (false: always use them, as the thread-independence tests do).
  bool adaptive_threads = true;
  // Book each contact's dissipation (normal and tangential damping, friction, rolling) for
  // energy(): the energy balance. Without them (a calibration, which reads only the motion) every
  // number of the motion is the same to the bit, energy() has no contact dissipation, and a step
  // is about 7-10 % shorter (B_3mm).
  bool energy_books = true;
  // The largest step Simulation::run() accepts, in stable steps (0.2 Rayleigh time, 1/20 of the
  // contact time). Above 1 the step is coarser than the accuracy rule: an approximation the caller
  // has checked against the damping it changes (docs/dem-fit.md, "Cost control"); at most 2.
  double time_step_factor = 1.0;

  ContactParameters contact_parameters() const;
};

// Energy dissipated by one kind of contact since the start [J].
struct Dissipation {
  double normal_damping_j = 0.0;      // normal dashpots
  double tangential_damping_j = 0.0;  // tangential dashpots while sticking
  double friction_j = 0.0;            // Coulomb sliding
  double rolling_j = 0.0;             // rolling resistance
  double total() const { return normal_damping_j + tangential_damping_j + friction_j + rolling_j; }
};

struct EnergyState {
  double translational_j = 0.0;
  double rotational_j = 0.0;
  double normal_elastic_j = 0.0;       // stored in the normal springs
  double tangential_elastic_j = 0.0;   // stored in the tangential springs
  double rolling_elastic_j = 0.0;      // stored in the rolling springs (epsd2)
  double potential_j = 0.0;            // of the body and centrifugal forces, relative to the start
  double container_kinetic_j = 0.0;    // 1/2 m_e y'^2 (SDOF)
  double container_potential_j = 0.0;  // 1/2 k_e y^2 (SDOF)
  double container_damper_dissipated_j = 0.0;  // by c_e since the start
  double container_work_j =
      0.0;                // done on the balls by a driven (fixed-path) container since the start
  Dissipation ball_ball;  // by ball-ball contacts since the start
  Dissipation ball_wall;  // by ball-wall contacts since the start
  double dissipated() const {
    return container_damper_dissipated_j + ball_ball.total() + ball_wall.total();
  }
  double total() const {
    return translational_j + rotational_j + normal_elastic_j + tangential_elastic_j +
           rolling_elastic_j + potential_j + container_kinetic_j + container_potential_j;
  }
};

class Simulation {
 public:
  // Planes and cylinders together.
  static constexpr std::size_t kMaxWalls = 32;

  // Balls at rest (or with the velocities given), no contact history; the forces are evaluated.
  Simulation(SimulationSetup setup, std::vector<Sphere> spheres);
  // Continues from `state` (a saved bed, or state() of another simulation with the same balls):
  // throws damprig::Error when the state does not fit the setup (a wall index beyond the walls, a
  // contact whose balls are apart).
  static Simulation restore(SimulationSetup setup, const BedState& state);

  // Everything needed to continue from now (balls in id order, contacts sorted by their ids).
  BedState state() const;
  // New contact laws from now on (restitution, friction, rolling friction, moduli, model); the
  // contact histories are kept. The density stays (the balls' masses are state).
  void set_contact_parameters(const ContactParameters& parameters);

  // The largest time step accepted: 0.2 of the Rayleigh step and 1/20 of the Hertz contact time at
  // `max_impact_speed_m_s` (or of the linear law's contact time), the smaller one [s].
  double stable_time_step_s(double max_impact_speed_m_s) const;

  // Advances `steps` steps of dt [s]; throws damprig::Error when dt exceeds the stable step.
  void run(double dt_s, long steps, double max_impact_speed_m_s = 2.0);

  // The setup as it stands now (contact laws and container motion included), for the diagnostics
  // (diagnostics.hpp).
  const SimulationSetup& setup() const { return setup_; }
  // The balls in the order they were given.
  const std::vector<Sphere>& spheres() const;
  double time_s() const { return time_s_; }
  // Container displacement y [m] and velocity [m/s] along the vibration axis.
  double container_displacement_m() const { return y_; }
  double container_velocity_m_s() const { return y_dot_; }
  // Sum of the ball-wall contact forces on the container at the last evaluation [N] (world frame).
  Eigen::Vector3d wall_force_n() const;
  // Changes the container's motion from now on, keeping (or setting) its displacement and velocity:
  // the run procedure holds the tip, then releases it onto the SDOF beam.
  void set_container(const ContainerSetup& container, double displacement_m, double velocity_m_s);
  // Number of sphere-sphere and sphere-wall contacts at the last force evaluation.
  std::size_t contacts() const;
  // Neighbour-list rebuilds so far.
  long neighbour_rebuilds() const { return rebuilds_; }
  // Bytes held per ball by the particle, neighbour-list and contact-history arrays.
  double memory_bytes_per_particle() const;
  // Steps run so far with the threads and without them (adaptive_threads chooses).
  long threaded_steps() const { return threaded_steps_; }
  long serial_steps() const { return serial_steps_; }

 private:
  // Throws damprig::Error when a ball or the container has left the range of a double.
  void check_finite() const;
  using ContactState = ContactHistory;
  enum DissipationSlot { kNormal, kTangential, kFriction, kRolling, kSlots };
  struct Restoring {};
  Simulation(SimulationSetup setup, const BedState& state, Restoring);

  void initialise(const BedState& state);
  // One block of steps, the same code with and without the threads.
  template <bool kParallel>
  void step_loop(double dt, long steps, int threads);
  void build_neighbour_list();
  // The ball-ball contacts of the pairs that balls begin .. end own; blockable laws go through
  // ContactLaw::update_block a PairBlock at a time.
  struct PairBlock;
  void pair_forces(int begin, int end, double dt, PairBlock& block);
  void refresh_extents();
  void measure_wall_gaps(double skin_m);
  void flush_pairs(PairBlock& block, double dt);
  // The ball-wall contacts of balls begin .. end, a WallBlock at a time for blockable laws.
  struct WallBlock;
  void wall_forces(int begin, int end, double dt, WallBlock& block);
  void flush_walls(WallBlock& block, double dt);
  // wall_touching_ from the wall contacts' histories (a restored bed).
  void note_wall_contacts();
  // The arrays and constants that the balls' update reads and writes, fetched once a step (see
  // BallView in simulation.cpp).
  struct BallView;
  BallView ball_view();
  // Ball i's force and torque: body force, its pairs' loads by the other ball's id, its walls'.
  static void gather_forces(const BallView& v, std::size_t i);
  // The same, given back as the balls' update holds them (see simulation.cpp).
  struct BallLoad;
  static BallLoad sum_loads(const BallView& v, std::size_t i);
  // The largest squared displacement from the last rebuild along each axis, over some balls [m^2]:
  // their sum bounds every ball's squared distance (a rebuild test that costs a ball one max).
  struct LargestMoves {
    double x2 = 0.0, y2 = 0.0, z2 = 0.0;
  };
  // Balls begin .. end: the second half-kick (after gather_forces), and the first half-kick and
  // drift.
  static void second_half_kick(const BallView& v, int begin, int end, double dt);
  static LargestMoves first_half_kick_and_drift(const BallView& v, int begin, int end, double dt);
  static LargestMoves second_and_first_half(const BallView& v, int begin, int end, double dt);
  // The loop of the last three: the first half-kick from the forces stored, then the drift; the
  // forces gathered, then the second half-kick and the next step's first and drift; the forces
  // gathered and the second half-kick alone (a run's last step).
  enum class Kicks { kFirst, kSecondAndFirst, kSecond };
  template <Kicks kKicks>
  static LargestMoves kicks_and_drift(const BallView& v, int begin, int end, double dt);
  void sum_wall_force() const;
  void update_container_kinematics(double t);
  double skin_m() const;
  // Slot s's dissipation record from `slot` on (kNormal for its pairs, kSlots for its walls), or
  // null without the energy books.
  double* books(std::size_t s, int slot) {
    return setup_.energy_books ? dissipated_[s].data() + slot : nullptr;
  }

  SimulationSetup setup_;
  ContainerMotionLaw container_law_;  // setup_.container as its law
  std::vector<Sphere> spheres_;
  std::vector<double> mass_, inertia_, inverse_mass_, inverse_inertia_;
  std::vector<Eigen::Vector3d> force_, torque_;
  std::vector<Eigen::Vector3d> start_position_;
  ContactLaw particle_law_, wall_law_;
  // Storage slots follow the cell order of the last rebuild; id_[slot] is the ball's index as
  // given, slot_[id] its slot. Every sum runs in id order, so that the numbers do not depend on the
  // slots.
  std::vector<int> id_, slot_;
  mutable std::vector<Sphere> view_;  // spheres() in id order
  // Each slot's position and radius beside spheres_: the pair search reads only these (32 bytes
  // a ball, against 80), so that the balls it visits stay in the nearest cache.
  struct BallExtent {
    Eigen::Vector3d position_m;
    double radius_m;
  };
  std::vector<BallExtent> extent_;
  std::vector<BallExtent> build_extent_;  // extent_ at the last rebuild
  mutable bool view_valid_ = false;
  NeighbourList list_;
  std::vector<ContactState> wall_state_;  // ball i, wall w at i * walls + w
  std::vector<EndLoad> wall_load_;        // the load of each ball-wall contact, likewise
  // Each slot's clearance from its nearest wall and from each wall at the last rebuild [m]
  // (walls + 1 a slot), with y and half the skin then: the wall pass skips the walls, and the
  // balls, that cannot have been reached since (measure_wall_gaps).
  std::vector<double> wall_gap_;
  // The walls each slot touched after the last wall pass, bit w for wall w: a ball clear of the
  // walls by its gap, with none to end, is skipped on one load, and the force sum visits only the
  // walls touched.
  std::vector<std::uint32_t> wall_touching_;
  // How many pair ends the force sums walk where nearly every ball has no more (gather_forces), 0
  // where they loop over each ball's own; set at each rebuild.
  int ends_walked_ = 0;
  double wall_build_y_ = 0.0, wall_margin_ = 0.0;
  std::vector<Eigen::Vector3d> ball_wall_force_;  // on ball i from all walls
  std::vector<DissipationRecord> dissipated_;     // per ball, since the start
  std::size_t walls_ = 0;
  long rebuilds_ = 0;
  bool diverged_ = false;  // a rebuild found a ball out of the range of a double
  double time_s_ = 0.0;
  double y_ = 0.0, y_dot_ = 0.0, damper_dissipated_ = 0.0;
  double container_work_ = 0.0,
         container_power_ = 0.0;  // on the balls by a driven container [J, W]
  double serial_step_s_ = -1.0, threaded_step_s_ = -1.0;  // measured wall time per step
  long timed_blocks_ = 0, threaded_steps_ = 0, serial_steps_ = 0;
  double stable_step_speed_ = -1.0, stable_step_ = 0.0;  // cache of stable_time_step_s
  // The sum of the balls' wall forces, in id order; a container at rest skips it (valid false)
  // until it is asked for.
  mutable Eigen::Vector3d wall_force_ = Eigen::Vector3d::Zero();
  mutable bool wall_force_valid_ = true;
};

}  // namespace damprig::dem
