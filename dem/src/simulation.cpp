#include "damprig/dem/simulation.hpp"

#include <omp.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <type_traits>

#include "damprig/core/error.hpp"
#include "simd_clones.hpp"

namespace damprig::dem {
namespace {

ContactLaw make_law(const SimulationSetup& s,
                    const Material& other,
                    const ContactProperties& properties) {
  return ContactLaw(s.model,
                    effective_youngs_modulus(s.particle_material, other),
                    effective_shear_modulus(s.particle_material, other),
                    properties,
                    s.reference_speed_m_s,
                    s.rolling);
}

// A contact that ends takes the energy still held by its tangential spring and rolling torque with
// it: it is lost, counted as friction and rolling dissipation. (While sliding, the spring is set so
// that its force with the dashpot's is the Coulomb force, -(F_t + c_t v_t) / k_t; at separation it
// still holds c_t^2 v_t^2 / 2 k_t, which does not vanish as the overlap does. Without this the
// books of a low-restitution, frictionless bed were off by a third of its dissipation.) (Without
// the energy books, SimulationSetup::energy_books, a ball's record is null here and in
// add_dissipation and write_back: nothing is booked.)
void end_contact(ContactHistory& c, double* d) {
  if (d != nullptr) {
    d[2] += 0.5 * c.tangential_stiffness_n_m * c.tangential_spring_m.squaredNorm();
    if (c.rolling_stiffness_nm_rad > 0.0)
      d[3] += 0.5 * c.rolling_torque_nm.squaredNorm() / c.rolling_stiffness_nm_rad;
  }
  c = ContactHistory{};
}

// The pair ends a ball's force sum walks in a loop the compiler unrolls, in a bed where nearly
// every ball has no more (gather_forces): the shorter walk where it serves, else the longer.
constexpr int kShortWalk = 6, kLongWalk = 8;

// Steps per timed block when the threads are adaptive, and how often the slower choice is timed
// again (the machine's load changes).
constexpr long kTimedBlockSteps = 1000;
constexpr long kRetimeEvery = 32;

std::size_t index(int i) { return static_cast<std::size_t>(i); }

// Adds one contact update's dissipation to a ball's record (slots: normal, tangential, friction,
// rolling). Adding the zero of the mechanism that did not act leaves the sums' bits unchanged.
void add_dissipation(double* d, const ContactResult& r) {
  if (d == nullptr) return;
  d[0] += r.normal_damping_j;
  d[1] += r.tangential_damping_j;
  d[2] += r.friction_j;
  d[3] += r.rolling_j;
}

// Contact c of a block: a 3-vector result, and its history and dissipation put back where
// update() and add_dissipation() leave them. (add_dissipation also adds the rolling slot's zero:
// that changes a sum's bits only where it is -0, which no blockable law, without rolling, makes.)
Eigen::Vector3d block_vector(const double (&v)[3][ContactBlock::kCapacity], int c) {
  return {v[0][c], v[1][c], v[2][c]};
}

// u x v as Eigen evaluates it, component by component. The hot loops take cross products this
// way and store the components where they go: Eigen's cross product went through a stack
// temporary written as scalars and read back as a pair, a failed store-to-load forward that took
// most of the wall write-back's time and a fifth of the wall pass's (perf, B_3mm's decay).
struct Components {
  double x, y, z;
};

[[gnu::always_inline]] inline Components cross(
    double u0, double u1, double u2, double v0, double v1, double v2) {
  return {u1 * v2 - u2 * v1, u2 * v0 - u0 * v2, u0 * v1 - u1 * v0};
}

Components components(const Eigen::Vector3d& v) { return {v[0], v[1], v[2]}; }

// Where a ball's centre x lies against the walls moved by `offset`: its height above a plane, and
// its offset from a cylinder's axis, across the axis (shared by the wall pass and the wall gaps).
// Always inlined, as body_acceleration below: called as functions from the step loop and the wall
// pass, they cost 1.5-2 % of a step.
[[gnu::always_inline]] inline double height_above(const PlaneWall& p,
                                                  const Eigen::Vector3d& x,
                                                  const Eigen::Vector3d& offset) {
  return (x - p.point_m - offset).dot(p.normal);
}

[[gnu::always_inline]] inline Eigen::Vector3d across_axis(const CylinderWall& c,
                                                          const Eigen::Vector3d& x,
                                                          const Eigen::Vector3d& offset) {
  Eigen::Vector3d radial = x - c.point_m - offset;
  radial -= radial.dot(c.axis) * c.axis;
  return radial;
}

}  // namespace

// Ball-ball contacts waiting for their update, with what the update and its write-back need.
struct Simulation::PairBlock {
  static constexpr int kCapacity = ContactBlock::kCapacity;
  ContactBlock law;
  int pair[kCapacity];
  int owner[kCapacity];
  double offset_m[3][kCapacity];  // x_i - x_j
  double distance2_m2[kCapacity];
  double reach_m[kCapacity];          // r_i + r_j
  double velocity_m_s[3][kCapacity];  // v_i - v_j
  double spin_arm_m_s[3][kCapacity];  // r_i w_i + r_j w_j
  double radius_i_m[kCapacity];
  double radius_j_m[kCapacity];
};

// Ball-wall contacts waiting for their update.
struct Simulation::WallBlock {
  static constexpr int kCapacity = ContactBlock::kCapacity;
  ContactBlock law;
  int ball[kCapacity];
  int wall[kCapacity];
  double radius_m[kCapacity];
};

// The vectors below cross only this file's inlined functions, so there is no calling convention to
// keep (GCC warns, at the end of the file, that an AVX vector is passed differently without AVX).
#pragma GCC diagnostic ignored "-Wpsabi"

namespace {
// GCC vectors of four and two doubles: a ball's velocity and spin are six contiguous doubles
// (Sphere), as an end's load (EndLoad), and the balls' update works on them as [v_x v_y v_z w_x]
// and [w_y w_z], each lane doing what its component did alone.
using Four = double __attribute__((vector_size(32)));
using Two = double __attribute__((vector_size(16)));
using FourMask = long long __attribute__((vector_size(32)));
// Four and two doubles read and written where doubles lie, at any double's alignment. (A memcpy
// of an extent into a vector went through the stack as two halves, which the whole read then
// waited for.)
using FourAt = double __attribute__((vector_size(32), aligned(8), may_alias));
using TwoAt = double __attribute__((vector_size(16), aligned(8), may_alias));
Four broadcast(double x) { return Four{x, x, x, x}; }

// Four contacts' values from a block's column, from contact c on.
[[gnu::always_inline]] inline Four column(const double* values, int c) {
  return Four(*reinterpret_cast<const FourAt*>(values + c));
}

// Four contacts' loads from their columns to their rows in registers: heads[m] = [f_x f_y f_z t_x]
// and tails[m] = [t_y t_z] of contact m. (Vectors by reference, here and below: by value, GCC notes
// the 32-byte ABI change of GCC 4.6 in the build's output; inlined, nothing is passed.)
[[gnu::always_inline]] inline void loads_by_contact(const Four (&head_rows)[4],
                                                    const Four& t_y,
                                                    const Four& t_z,
                                                    Four (&heads)[4],
                                                    Two (&tails)[4]) {
  const Four t0 = __builtin_shuffle(head_rows[0], head_rows[1], FourMask{0, 4, 2, 6});
  const Four t1 = __builtin_shuffle(head_rows[0], head_rows[1], FourMask{1, 5, 3, 7});
  const Four t2 = __builtin_shuffle(head_rows[2], head_rows[3], FourMask{0, 4, 2, 6});
  const Four t3 = __builtin_shuffle(head_rows[2], head_rows[3], FourMask{1, 5, 3, 7});
  heads[0] = __builtin_shuffle(t0, t2, FourMask{0, 1, 4, 5});
  heads[1] = __builtin_shuffle(t1, t3, FourMask{0, 1, 4, 5});
  heads[2] = __builtin_shuffle(t0, t2, FourMask{2, 3, 6, 7});
  heads[3] = __builtin_shuffle(t1, t3, FourMask{2, 3, 6, 7});
  // [y0 z0 y2 z2] and [y1 z1 y3 z3]: contact m's tail is a half of one of them.
  const Four even = __builtin_shuffle(t_y, t_z, FourMask{0, 4, 2, 6});
  const Four odd = __builtin_shuffle(t_y, t_z, FourMask{1, 5, 3, 7});
  tails[0] = Two{even[0], even[1]};
  tails[1] = Two{odd[0], odd[1]};
  tails[2] = Two{even[2], even[3]};
  tails[3] = Two{odd[2], odd[3]};
}

// An end's load [f t] written as the force sum reads it, a four-wide [f_x f_y f_z t_x] and a
// two-wide [t_y t_z] vector: two stores instead of six, and a read of a load still in the store
// buffer then lies within one store, which can be forwarded.
[[gnu::always_inline]] inline void put_end_load(EndLoad& e, const Four& head, const Two& tail) {
  auto* at = reinterpret_cast<double*>(&e);
  *reinterpret_cast<FourAt*>(at) = head;
  *reinterpret_cast<TwoAt*>(at + 4) = tail;
}

// The same from a force and a torque.
[[gnu::always_inline]] inline void store_end_load(EndLoad& e,
                                                  const Components& f,
                                                  const Components& t) {
  put_end_load(e, Four{f.x, f.y, f.z, t.x}, Two{t.y, t.z});
}

// Pair p's load on its two balls: the force on the owner (the other ball gets minus it) and each
// ball's torque.
[[gnu::always_inline]] inline void set_pair_load(NeighbourList& list,
                                                 std::size_t p,
                                                 const Components& force_on_owner,
                                                 const Components& torque_on_owner,
                                                 const Components& torque_on_other) {
  store_end_load(
      list.end_load[static_cast<std::size_t>(list.owner_end[p])], force_on_owner, torque_on_owner);
  store_end_load(list.end_load[static_cast<std::size_t>(list.other_end[p])],
                 {-force_on_owner.x, -force_on_owner.y, -force_on_owner.z},
                 torque_on_other);
}

// Contact c's history, and its dissipation added to a ball's record (normal, tangential,
// friction, and -0 to the rolling slot, which leaves it as it is) in one vector addition instead
// of three scalar ones: the records are most of the energy books' cost.
void write_back(const ContactBlock& k, int c, ContactHistory& state, double* d) {
  state.tangential_spring_m = block_vector(k.spring_m, c);
  state.tangential_stiffness_n_m = k.tangential_stiffness_n_m[c];
  state.overlap_m = k.overlap_m[c];
  if (d == nullptr) return;
  *reinterpret_cast<FourAt*>(d) +=
      Four{k.normal_damping_j[c], k.tangential_damping_j[c], k.friction_j[c], -0.0};
}
}  // namespace

// A ball's force and torque as its sum leaves them: [f_x f_y f_z t_x] and [t_y t_z].
struct Simulation::BallLoad {
  Four head;
  Two tail;
};

// What the balls' update touches, as plain pointers and copies taken once a step: reached through
// `this` (and, from the step loop's lambdas, through the closure), every array's address was
// loaded again for every ball after each store, since the compiler cannot tell that a store to a
// ball does not move the arrays.
struct Simulation::BallView {
  Sphere* spheres;
  BallExtent* extent;
  const BallExtent* build_extent;
  const double *mass, *inverse_mass, *inverse_inertia;
  Eigen::Vector3d *force, *torque, *wall_force;
  const int* incident_start;
  const EndLoad* end_load;
  const std::uint32_t* wall_touching;
  const EndLoad* wall_load;
  std::size_t walls;
  int ends_walked;
  double rotation_speed_rad_s;
  // The body force's constants as vectors, lane 3 zero: g, the axis, the axis's components
  // turned (y z x) and (z x y) for the Coriolis term's cross product, the centre.
  Four g, axis, axis_yzx, axis_zxy, centre;
};

Simulation::BallView Simulation::ball_view() {
  const Eigen::Vector3d &g = setup_.body_acceleration_m_s2, &a = setup_.rotation_axis,
                        &c = setup_.rotation_centre_m;
  return {spheres_.data(),
          extent_.data(),
          build_extent_.data(),
          mass_.data(),
          inverse_mass_.data(),
          inverse_inertia_.data(),
          force_.data(),
          torque_.data(),
          ball_wall_force_.data(),
          list_.incident_start.data(),
          list_.end_load.data(),
          wall_touching_.data(),
          wall_load_.data(),
          walls_,
          ends_walked_,
          setup_.rotation_speed_rad_s,
          Four{g[0], g[1], g[2], 0.0},
          Four{a[0], a[1], a[2], 0.0},
          Four{a[1], a[2], a[0], 0.0},
          Four{a[2], a[0], a[1], 0.0},
          Four{c[0], c[1], c[2], 0.0}};
}

ContactParameters SimulationSetup::contact_parameters() const {
  ContactParameters p;
  p.model = model;
  p.rolling = rolling;
  p.particle_youngs_modulus_pa = particle_material.youngs_modulus_pa;
  p.particle_poisson_ratio = particle_material.poisson_ratio;
  p.wall_youngs_modulus_pa = wall_material.youngs_modulus_pa;
  p.wall_poisson_ratio = wall_material.poisson_ratio;
  p.particle_particle = particle_particle;
  p.particle_wall = particle_wall;
  p.reference_speed_m_s = reference_speed_m_s;
  return p;
}

Simulation::Simulation(SimulationSetup setup, std::vector<Sphere> spheres)
    : setup_(std::move(setup)),
      particle_law_(make_law(setup_, setup_.particle_material, setup_.particle_particle)),
      wall_law_(make_law(setup_, setup_.wall_material, setup_.particle_wall)) {
  BedState state = bed_of(std::move(spheres));
  if (setup_.container.motion == ContainerMotion::kSdof) {
    state.container_displacement_m = setup_.container.initial_displacement_m;
    state.container_velocity_m_s = setup_.container.initial_velocity_m_s;
  }
  initialise(state);
  // The first forces, at rest: velocity Verlet's first half-kick needs them.
  const int n = static_cast<int>(spheres_.size());
  {
    PairBlock block;
    pair_forces(0, n, 0.0, block);
  }
  {
    WallBlock block;
    wall_forces(0, n, 0.0, block);
  }
  {
    const BallView v = ball_view();
    for (std::size_t i = 0; i < index(n); ++i) gather_forces(v, i);
  }
  sum_wall_force();
  container_power_ = -wall_force_.dot(setup_.container.vibration_axis) * y_dot_;
}

Simulation Simulation::restore(SimulationSetup setup, const BedState& state) {
  return Simulation(std::move(setup), state, Restoring{});
}

Simulation::Simulation(SimulationSetup setup, const BedState& state, Restoring)
    : setup_(std::move(setup)),
      particle_law_(make_law(setup_, setup_.particle_material, setup_.particle_particle)),
      wall_law_(make_law(setup_, setup_.wall_material, setup_.particle_wall)) {
  const std::size_t n = state.balls.size();
  const auto fail = [](const auto&... what) {
    throw Error(damprig::detail::message("bed state: ", what...));
  };
  if (state.force_n.size() != n || state.torque_nm.size() != n || state.wall_force_n.size() != n ||
      state.reference_position_m.size() != n || state.dissipated_j.size() != n) {
    fail("the per-ball arrays do not all hold ", n, " balls");
  }
  initialise(state);
  // The forces of the last evaluation, as they were (re-evaluating them would move the springs).
  for (std::size_t id = 0; id < n; ++id) {
    const std::size_t k = index(slot_[id]);
    force_[k] = state.force_n[id];
    torque_[k] = state.torque_nm[id];
    ball_wall_force_[k] = state.wall_force_n[id];
    dissipated_[k] = state.dissipated_j[id];
  }
  for (const WallHistory& w : state.walls) {
    if (w.ball < 0 || index(w.ball) >= n || w.wall < 0 || index(w.wall) >= walls_) {
      fail("wall contact (ball ",
           w.ball,
           ", wall ",
           w.wall,
           ") lies outside the ",
           n,
           " balls and ",
           walls_,
           " walls");
    }
    wall_state_[index(slot_[index(w.ball)]) * walls_ + index(w.wall)] = w.history;
  }
  note_wall_contacts();
  // Each pair's history goes to the row of the ball that owns it (build_neighbour_list).
  for (const PairHistory& p : state.pairs) {
    if (p.first < 0 || p.second < 0 || index(p.first) >= n || index(p.second) >= n ||
        p.first == p.second) {
      fail("pair (", p.first, ", ", p.second, ") is not two of the ", n, " balls");
    }
    const bool first_owns = NeighbourList::owns(p.first, p.second);
    const int owner = slot_[index(first_owns ? p.first : p.second)];
    const int other = first_owns ? p.second : p.first;
    bool found = false;
    for (int q = list_.start[index(owner)]; q < list_.start[index(owner) + 1]; ++q) {
      if (list_.other_id[index(q)] != other) continue;
      list_.history[index(q)] = p.history;
      list_.touching[index(q)] = p.history.overlap_m > 0.0 ? 1 : 0;
      found = true;
    }
    if (!found)
      fail("pair (", p.first, ", ", p.second, ") has a contact history but its balls are apart");
  }
  sum_wall_force();
  container_power_ = -wall_force_.dot(setup_.container.vibration_axis) * y_dot_;
}

void Simulation::initialise(const BedState& state) {
  DAMPRIG_CHECK(setup_.threads >= 1, "threads ", setup_.threads, " must be at least 1");
  spheres_ = state.balls;
  refresh_extents();
  for (const Sphere& s : spheres_) {
    DAMPRIG_CHECK(s.radius_m > 0.0, "sphere radius ", s.radius_m, " m must be positive");
    DAMPRIG_CHECK(s.position_m.allFinite() && s.velocity_m_s.allFinite() &&
                      s.angular_velocity_rad_s.allFinite(),
                  "sphere position, velocity and spin must be finite");
    const double m = ball_mass_kg(s.radius_m, setup_.particle_material);
    mass_.push_back(m);
    inertia_.push_back(0.4 * m * s.radius_m * s.radius_m);
    inverse_mass_.push_back(1.0 / mass_.back());
    inverse_inertia_.push_back(1.0 / inertia_.back());
  }
  start_position_ = state.reference_position_m;
  for (auto& p : setup_.planes) p.normal.normalize();
  for (auto& c : setup_.cylinders) c.axis.normalize();
  setup_.rotation_axis.normalize();
  setup_.container.vibration_axis.normalize();
  container_law_ = motion_law(setup_.container);
  if (const auto* sdof = std::get_if<SdofMotion>(&container_law_)) {
    DAMPRIG_CHECK(sdof->mass_kg > 0.0, "container mass ", sdof->mass_kg, " kg must be positive");
  }
  time_s_ = state.time_s;
  y_ = state.container_displacement_m;
  y_dot_ = state.container_velocity_m_s;
  damper_dissipated_ = state.container_damper_dissipated_j;
  container_work_ = state.container_work_j;
  walls_ = setup_.planes.size() + setup_.cylinders.size();
  DAMPRIG_CHECK(walls_ <= kMaxWalls,
                walls_,
                " walls: at most ",
                kMaxWalls,
                " (a ball's wall contacts are one 32-bit mask)");
  const std::size_t n = spheres_.size();
  update_container_kinematics(time_s_);
  force_.assign(n, Eigen::Vector3d::Zero());
  torque_.assign(n, Eigen::Vector3d::Zero());
  wall_state_.assign(n * walls_, ContactState{});
  wall_touching_.assign(n, 0);
  wall_load_.assign(n * walls_, EndLoad{});
  ball_wall_force_.assign(n, Eigen::Vector3d::Zero());
  dissipated_.assign(n, DissipationRecord{});
  id_.resize(n);
  slot_.resize(n);
  for (std::size_t i = 0; i < n; ++i) id_[i] = slot_[i] = static_cast<int>(i);
  build_neighbour_list();
}

BedState Simulation::state() const {
  BedState s;
  s.time_s = time_s_;
  s.container_displacement_m = y_;
  s.container_velocity_m_s = y_dot_;
  s.container_damper_dissipated_j = damper_dissipated_;
  s.container_work_j = container_work_;
  for (const int k : slot_) {  // in id order
    const std::size_t i = index(k);
    s.balls.push_back(spheres_[i]);
    s.force_n.push_back(force_[i]);
    s.torque_nm.push_back(torque_[i]);
    s.wall_force_n.push_back(ball_wall_force_[i]);
    s.reference_position_m.push_back(start_position_[i]);
    s.dissipated_j.push_back(dissipated_[i]);
    for (std::size_t w = 0; w < walls_; ++w) {
      const ContactState& c = wall_state_[i * walls_ + w];
      if (c.overlap_m > 0.0) s.walls.push_back({id_[i], static_cast<int>(w), c});
    }
  }
  for (std::size_t i = 0; i < spheres_.size(); ++i) {
    for (int p = list_.start[i]; p < list_.start[i + 1]; ++p) {
      if (list_.touching[index(p)] == 0) continue;
      const int a = id_[i], b = list_.other_id[index(p)];
      s.pairs.push_back({std::min(a, b), std::max(a, b), list_.history[index(p)]});
    }
  }
  std::sort(s.pairs.begin(), s.pairs.end(), [](const PairHistory& x, const PairHistory& y) {
    return std::pair(x.first, x.second) < std::pair(y.first, y.second);
  });
  return s;
}

void Simulation::set_contact_parameters(const ContactParameters& p) {
  setup_.model = p.model;
  setup_.rolling = p.rolling;
  setup_.particle_material.youngs_modulus_pa = p.particle_youngs_modulus_pa;
  setup_.particle_material.poisson_ratio = p.particle_poisson_ratio;
  setup_.wall_material.youngs_modulus_pa = p.wall_youngs_modulus_pa;
  setup_.wall_material.poisson_ratio = p.wall_poisson_ratio;
  setup_.particle_particle = p.particle_particle;
  setup_.particle_wall = p.particle_wall;
  setup_.reference_speed_m_s = p.reference_speed_m_s;
  particle_law_ = make_law(setup_, setup_.particle_material, setup_.particle_particle);
  wall_law_ = make_law(setup_, setup_.wall_material, setup_.particle_wall);
  stable_step_speed_ = -1.0;  // the stable step depends on the moduli
}

void Simulation::set_container(const ContainerSetup& container,
                               double displacement_m,
                               double velocity_m_s) {
  setup_.container = container;
  setup_.container.vibration_axis.normalize();
  container_law_ = motion_law(setup_.container);
  if (const auto* sdof = std::get_if<SdofMotion>(&container_law_)) {
    DAMPRIG_CHECK(sdof->mass_kg > 0.0, "container mass ", sdof->mass_kg, " kg must be positive");
  }
  y_ = displacement_m;
  y_dot_ = velocity_m_s;
  update_container_kinematics(time_s_);
  container_power_ = -wall_force_n().dot(setup_.container.vibration_axis) * y_dot_;
}

ContainerMotionLaw motion_law(const ContainerSetup& c) {
  switch (c.motion) {
    case ContainerMotion::kPrescribed:
      return HarmonicMotion{c.amplitude_m, c.frequency_hz, c.start_time_s};
    case ContainerMotion::kSdof:
      return SdofMotion{c.mass_kg, c.stiffness_n_m, c.damping_n_s_m};
    default:
      return HeldMotion{};
  }
}

void Simulation::update_container_kinematics(double t) {
  // A harmonic motion counts time from its own start (the release), not from the run's: started
  // later, it would otherwise begin at A sin(2 pi f t_release) in one step.
  const auto* harmonic = std::get_if<HarmonicMotion>(&container_law_);
  if (harmonic == nullptr) return;
  y_ = harmonic->displacement_m(t);
  y_dot_ = harmonic->velocity_m_s(t);
}

// The default skin, 0.03 d: a PD's bed is pressed together and moves little, so a thin skin costs
// few rebuilds and keeps the candidates close to the contacts (B_3mm: about 105 candidates for 90
// contacts, against 125 at 0.1 d); a thinner one saves no more.
double Simulation::skin_m() const {
  if (setup_.neighbour_skin_m >= 0.0) return setup_.neighbour_skin_m;
  double d = 0.0;
  for (const Sphere& s : spheres_) d = std::max(d, 2.0 * s.radius_m);
  return 0.03 * d;
}

double Simulation::stable_time_step_s(double max_impact_speed_m_s) const {
  double smallest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < spheres_.size(); ++i) {
    const double r = spheres_[i].radius_m;
    const double rayleigh = 0.2 * rayleigh_time_step_s(r, setup_.particle_material);
    // Against a wall: R* = r, m* = m, the stiffest and fastest contact of this sphere.
    double contact = 0.0;
    if (setup_.model == NormalModel::kHertzMindlin) {
      contact = wall_law_.hertz_contact_time_s(r, mass_[i], max_impact_speed_m_s);
    } else {
      const auto c = wall_law_.at(1e-12, r, mass_[i]);
      contact = std::numbers::pi * std::sqrt(mass_[i] / c.normal_stiffness);
    }
    smallest = std::min({smallest, rayleigh, contact / 20.0});
  }
  return smallest;
}

void Simulation::build_neighbour_list() {
  const int n = static_cast<int>(spheres_.size());
  // A ball that has left the range of a double cannot be sorted into cells: the list stays as it
  // is and run() reports the divergence when its steps are done (an exception cannot leave the
  // threads' region).
  for (const Sphere& s : spheres_) {
    if (!s.position_m.allFinite()) {
      diverged_ = true;
      return;
    }
  }
  const double skin = skin_m();
  // Storage in cell order, so that each thread's share of the balls is a slab of space and the
  // threads share data only across its faces. The arithmetic does not depend on this order: it
  // follows the balls' ids.
  const std::vector<int> order = list_.sort_into_cells(spheres_, skin);  // new slot -> old slot
  const std::vector<int> old_slot_of_id = slot_;
  const auto permute = [&](auto& v, std::size_t stride = 1) {
    auto copy = v;
    for (std::size_t k = 0; k < index(n); ++k) {
      for (std::size_t w = 0; w < stride; ++w)
        v[k * stride + w] = copy[index(order[k]) * stride + w];
    }
  };
  permute(spheres_);
  permute(mass_);
  permute(inertia_);
  permute(inverse_mass_);
  permute(inverse_inertia_);
  permute(force_);
  permute(torque_);
  permute(start_position_);
  permute(ball_wall_force_);
  permute(dissipated_);
  permute(id_);
  if (walls_ > 0) {
    permute(wall_state_, walls_);
    permute(wall_touching_);
    permute(wall_load_, walls_);
  }
  for (int k = 0; k < n; ++k) slot_[index(id_[index(k)])] = k;
  list_.build(spheres_, id_, mass_, skin, old_slot_of_id);
  int short_rows = 0, long_rows = 0;
  for (int i = 0; i < n; ++i) {
    const int ends = list_.incident_start[index(i) + 1] - list_.incident_start[index(i)];
    short_rows += ends <= kShortWalk ? 1 : 0;
    long_rows += ends <= kLongWalk ? 1 : 0;
  }
  ends_walked_ = 10 * short_rows >= 9 * n ? kShortWalk : 10 * long_rows >= 9 * n ? kLongWalk : 0;
  refresh_extents();
  measure_wall_gaps(skin);
  build_extent_ = extent_;
  view_valid_ = false;
  ++rebuilds_;
}

// The kinematics of the waiting contacts (vectorised across them), their update, and the
// write-back in the order they were found, so that each ball's dissipation sums run as before.
DAMPRIG_SIMD_CLONES void Simulation::flush_pairs(PairBlock& b, double dt) {
  const int n = b.law.size;
  if (n == 0) return;
  ContactBlock& k = b.law;
#pragma omp simd
  for (int c = 0; c < n; ++c) {
    const double distance = std::sqrt(b.distance2_m2[c]);
    const double inverse = 1.0 / distance;
    const double nx = inverse * b.offset_m[0][c], ny = inverse * b.offset_m[1][c],
                 nz = inverse * b.offset_m[2][c];
    const double ux = b.spin_arm_m_s[0][c], uy = b.spin_arm_m_s[1][c], uz = b.spin_arm_m_s[2][c];
    k.normal[0][c] = nx;
    k.normal[1][c] = ny;
    k.normal[2][c] = nz;
    // w_a x (-r_a n) - w_b x (r_b n), as one cross product.
    k.velocity_m_s[0][c] = b.velocity_m_s[0][c] - (uy * nz - uz * ny);
    k.velocity_m_s[1][c] = b.velocity_m_s[1][c] - (uz * nx - ux * nz);
    k.velocity_m_s[2][c] = b.velocity_m_s[2][c] - (ux * ny - uy * nx);
    k.overlap_m[c] = b.reach_m[c] - distance;
  }
  if (setup_.energy_books) {
    particle_law_.update_block(k, dt);
  } else {
    particle_law_.update_block_without_books(k, dt);
  }
  // Each contact's history, and its ends' loads [f t_x] [t_y t_z]: the owner's force f and torque
  // (-r_i n) x t = 0 - r_i (n x t) (from the rolling torque's zero), the other ball's -f and
  // -0 - r_j (n x t). Four contacts at a time, their columns turned into rows in registers; a
  // block's last few one by one. (Computed into columns and read back a contact at a time, each
  // load took six scalar reads of lanes of vector stores still in flight.)
  ContactHistory* const history = list_.history.data();
  EndLoad* const end_load = list_.end_load.data();
  const int *const owner_end = list_.owner_end.data(), *const other_end = list_.other_end.data();
  const auto put_load = [&](int end, const Four& head, const Two& tail)
      __attribute__((always_inline)) {
    put_end_load(end_load[index(end)], head, tail);
  };
  int c = 0;
  for (; c + 4 <= n; c += 4) {
    const Four nx = column(k.normal[0], c), ny = column(k.normal[1], c),
               nz = column(k.normal[2], c);
    const Four tx = column(k.tangential_force_n[0], c), ty = column(k.tangential_force_n[1], c),
               tz = column(k.tangential_force_n[2], c);
    // n x t, as cross() takes it.
    const Four lx = ny * tz - nz * ty, ly = nz * tx - nx * tz, lz = nx * ty - ny * tx;
    const Four r_i = column(b.radius_i_m, c), r_j = column(b.radius_j_m, c);
    const Four zero = broadcast(0.0), minus_zero = broadcast(-0.0);
    const Four fx = column(k.force_n[0], c), fy = column(k.force_n[1], c),
               fz = column(k.force_n[2], c);
    Four owner_heads[4], other_heads[4];
    Two owner_tails[4], other_tails[4];
    loads_by_contact(
        {fx, fy, fz, zero - r_i * lx}, zero - r_i * ly, zero - r_i * lz, owner_heads, owner_tails);
    loads_by_contact({-fx, -fy, -fz, minus_zero - r_j * lx},
                     minus_zero - r_j * ly,
                     minus_zero - r_j * lz,
                     other_heads,
                     other_tails);
    for (int m = 0; m < 4; ++m) {
      const std::size_t p = index(b.pair[c + m]);
      write_back(k, c + m, history[p], nullptr);  // the records below
      put_load(owner_end[p], owner_heads[m], owner_tails[m]);
      put_load(other_end[p], other_heads[m], other_tails[m]);
    }
  }
  for (; c < n; ++c) {
    const std::size_t p = index(b.pair[c]);
    write_back(k, c, history[p], nullptr);
    const Components lever = cross(k.normal[0][c],
                                   k.normal[1][c],
                                   k.normal[2][c],
                                   k.tangential_force_n[0][c],
                                   k.tangential_force_n[1][c],
                                   k.tangential_force_n[2][c]);
    const double r_i = b.radius_i_m[c], r_j = b.radius_j_m[c];
    set_pair_load(list_,
                  p,
                  {k.force_n[0][c], k.force_n[1][c], k.force_n[2][c]},
                  {0.0 - r_i * lever.x, 0.0 - r_i * lever.y, 0.0 - r_i * lever.z},
                  {-0.0 - r_j * lever.x, -0.0 - r_j * lever.y, -0.0 - r_j * lever.z});
  }
  if (!setup_.energy_books) {
    k.size = 0;
    return;
  }
  // The block's contacts come in their owners' runs: an owner's record is read once, takes its
  // contacts' dissipation in order in a register (the same additions, so the same bits) and is
  // written when the next owner's run begins.
  DissipationRecord* records = dissipated_.data();
  int current = b.owner[0];
  Four sum = *reinterpret_cast<FourAt*>(records[index(current)].data());
  for (c = 0; c < n; ++c) {
    if (b.owner[c] != current) {
      *reinterpret_cast<FourAt*>(records[index(current)].data()) = sum;
      current = b.owner[c];
      sum = *reinterpret_cast<FourAt*>(records[index(current)].data());
    }
    sum += Four{k.normal_damping_j[c], k.tangential_damping_j[c], k.friction_j[c], -0.0};
  }
  *reinterpret_cast<FourAt*>(records[index(current)].data()) = sum;
  k.size = 0;
}

void Simulation::refresh_extents() {
  extent_.resize(spheres_.size());
  for (std::size_t i = 0; i < spheres_.size(); ++i)
    extent_[i] = {spheres_[i].position_m, spheres_[i].radius_m};
}

namespace {
// A touching pair into slot c of the block (Simulation::PairBlock): its kinematics' inputs, spring
// and constants.
// (The pair's offset, squared distance and reach are in slot c already: the chunk walk of
// pair_forces writes them there.)
template <typename Block>
[[gnu::always_inline]] inline void enqueue_pair(Block& block,
                                                int c,
                                                int p,
                                                int i,
                                                int j,
                                                const Sphere* spheres,
                                                const ContactHistory& state,
                                                const PairConstants& k) {
  const Sphere& a = spheres[i];
  const Sphere& b = spheres[j];
  block.pair[c] = p;
  block.owner[c] = i;
  const Eigen::Vector3d dv = a.velocity_m_s - b.velocity_m_s;
  const Eigen::Vector3d arm =
      a.radius_m * a.angular_velocity_rad_s + b.radius_m * b.angular_velocity_rad_s;
  for (int x = 0; x < 3; ++x) {
    block.velocity_m_s[x][c] = dv[x];
    block.spin_arm_m_s[x][c] = arm[x];
    block.law.spring_m[x][c] = state.tangential_spring_m[x];
  }
  block.radius_i_m[c] = a.radius_m;
  block.radius_j_m[c] = b.radius_m;
  block.law.tangential_stiffness_n_m[c] = state.tangential_stiffness_n_m;
  block.law.effective_radius_m[c] = k.effective_radius_m;
  block.law.effective_mass_kg[c] = k.effective_mass_kg;
}
}  // namespace

DAMPRIG_SIMD_CLONES void Simulation::pair_forces(int begin, int end, double dt, PairBlock& block) {
  const bool batched = particle_law_.blockable();
  // The list's arrays and the block's count as locals, and the common path without lambdas: the
  // contact flags are chars, which may alias anything, so after each flag stored every array's
  // address and the count were read back from memory (through `this` and the lambdas' closures),
  // the count a chain of store-to-load forwards through every enqueue.
  const int* const owner = list_.owner.data();
  const int* const other = list_.other.data();
  char* const touching = list_.touching.data();
  ContactHistory* const history = list_.history.data();
  const PairConstants* const constants = list_.constants.data();
  const Sphere* const spheres = spheres_.data();
  const BallExtent* const extent = extent_.data();
  int queued = 0;  // contacts waiting in the block
  const auto flush = [&block, dt, this](int& waiting) {
    block.law.size = waiting;
    flush_pairs(block, dt);
    waiting = 0;
  };
  // A contact that ended loses its history (the waiting ones have added their dissipation).
  const auto end_pair = [&](int p, double* dissipated) {
    end_contact(list_.history[index(p)], dissipated);
    list_.touching[index(p)] = 0;
    list_.end_load[index(list_.owner_end[index(p)])] = EndLoad{};
    list_.end_load[index(list_.other_end[index(p)])] = EndLoad{};
  };
  // The whole update of one touching pair (laws with rolling resistance).
  const auto update_one = [&](int i,
                              int p,
                              const Eigen::Vector3d& d,
                              double distance2,
                              double reach,
                              double* dissipated) {
    const int j = list_.other[index(p)];
    ContactState& state = list_.history[index(p)];
    const PairConstants& k = list_.constants[index(p)];
    const Sphere& a = spheres_[index(i)];
    const Sphere& b = spheres_[index(j)];
    const double distance = std::sqrt(distance2);
    const Eigen::Vector3d normal = (1.0 / distance) * d;  // from b to a
    // w_a x (-r_a n) - w_b x (r_b n), as one cross product.
    const Eigen::Vector3d v_rel =
        a.velocity_m_s - b.velocity_m_s -
        (a.radius_m * a.angular_velocity_rad_s + b.radius_m * b.angular_velocity_rad_s)
            .cross(normal);
    ContactResult r;
    particle_law_.update({normal,
                          reach - distance,
                          v_rel,
                          a.angular_velocity_rad_s - b.angular_velocity_rad_s,
                          k.effective_radius_m,
                          k.effective_mass_kg,
                          dt},
                         state,
                         r);
    add_dissipation(dissipated, r);
    const Eigen::Vector3d lever =
        normal.cross(r.tangential_force_n);  // (-r n) x t = -r (n x t) on either ball
    set_pair_load(list_,
                  index(p),
                  components(r.force_n),
                  components(r.rolling_torque_nm - a.radius_m * lever),
                  components(-r.rolling_torque_nm - b.radius_m * lever));
  };
  // The pairs that balls begin .. end own are one run of the list; it is walked in chunks: first
  // every candidate's distance, without a branch (whether a candidate touches follows no pattern a
  // branch predictor could learn, and rows are too short for their loops' exits to be predicted),
  // the touching ones noted in order; then the noted ones, in order. A chunk in which a contact
  // ended is walked pair by pair instead, so that the ended history's energy is booked between the
  // contacts before and after it, as always.
  // The distances go straight into the block's free slots (queued on), the block flushed first
  // where a chunk might not fit; where a contact ended, they are taken out again for the walk
  // pair by pair. (When the block is flushed changes no number: its contacts are independent.)
  constexpr int kChunk = 16;
  static_assert(kChunk <= PairBlock::kCapacity);
  int hit[kChunk];
  double offset[3][kChunk], distance2[kChunk], reach[kChunk];
  const int last = list_.start[index(end)];
  for (int chunk = list_.start[index(begin)]; chunk < last; chunk += kChunk) {
    const int chunk_end = std::min(chunk + kChunk, last);
    if (queued + (chunk_end - chunk) > PairBlock::kCapacity) flush(queued);
    double* const free_x = block.offset_m[0] + queued;
    double* const free_y = block.offset_m[1] + queued;
    double* const free_z = block.offset_m[2] + queued;
    double* const free_distance2 = block.distance2_m2 + queued;
    double* const free_reach = block.reach_m + queued;
    int hits = 0;
    bool ended = false;
    for (int p = chunk; p < chunk_end; ++p) {
      const BallExtent& a_at = extent[owner[p]];
      const BallExtent& b_at = extent[other[p]];
      const double dx = a_at.position_m[0] - b_at.position_m[0],
                   dy = a_at.position_m[1] - b_at.position_m[1],
                   dz = a_at.position_m[2] - b_at.position_m[2];
      const double r = a_at.radius_m + b_at.radius_m;
      const double d2 = dx * dx + dy * dy + dz * dz;  // as Eigen's squaredNorm: (x + y) + z
      const bool touches = !(d2 >= r * r);
      ended = ended | (!touches & (touching[p] != 0));
      free_x[hits] = dx;
      free_y[hits] = dy;
      free_z[hits] = dz;
      free_distance2[hits] = d2;
      free_reach[hits] = r;
      hit[hits] = p;
      hits += touches ? 1 : 0;
    }
    if (batched && !ended) {
      for (int h = 0; h < hits; ++h) {
        const int p = hit[h];
        touching[p] = 1;
        enqueue_pair(block, queued + h, p, owner[p], other[p], spheres, history[p], constants[p]);
      }
      queued += hits;
      continue;
    }
    for (int h = 0; h < hits; ++h) {
      offset[0][h] = free_x[h];
      offset[1][h] = free_y[h];
      offset[2][h] = free_z[h];
      distance2[h] = free_distance2[h];
      reach[h] = free_reach[h];
    }
    for (int p = chunk, h = 0; p < chunk_end; ++p) {
      if (h < hits && hit[h] == p) {
        const int i = owner[p];
        touching[p] = 1;
        if (batched) {
          block.offset_m[0][queued] = offset[0][h];
          block.offset_m[1][queued] = offset[1][h];
          block.offset_m[2][queued] = offset[2][h];
          block.distance2_m2[queued] = distance2[h];
          block.reach_m[queued] = reach[h];
          enqueue_pair(block, queued++, p, i, other[p], spheres, history[p], constants[p]);
        } else {
          update_one(i,
                     p,
                     Eigen::Vector3d(offset[0][h], offset[1][h], offset[2][h]),
                     distance2[h],
                     reach[h],
                     books(index(i), kNormal));
        }
        ++h;
      } else if (touching[p] != 0) {
        flush(queued);  // the waiting ones add their dissipation first
        end_pair(p, books(index(owner[p]), kNormal));
      }
    }
  }
  flush(queued);
}

// Each ball's clearance from each wall now, and from the nearest. Until the next rebuild a ball
// moves at most half the skin and the walls |y - y_build|, and a clearance cannot shrink faster
// than the two together (it is a distance), so a wall that a ball is clear of by more than that,
// with no contact to end, need not be checked: the wall pass skips it (and the ball, when that
// holds for its nearest wall), which changes no number.
void Simulation::measure_wall_gaps(double skin_m) {
  wall_gap_.assign(spheres_.size() * (walls_ + 1), std::numeric_limits<double>::infinity());
  wall_build_y_ = y_;
  wall_margin_ = 0.5 * skin_m;
  const Eigen::Vector3d wall_offset = y_ * setup_.container.vibration_axis;
  for (std::size_t i = 0; i < spheres_.size(); ++i) {
    const Sphere& a = spheres_[i];
    double* gap = &wall_gap_[i * (walls_ + 1)];  // the nearest, then wall by wall
    std::size_t w = 1;
    for (const PlaneWall& p : setup_.planes)
      gap[w++] = height_above(p, a.position_m, wall_offset) - a.radius_m;
    for (const CylinderWall& c : setup_.cylinders) {
      gap[w++] = c.radius_m - a.radius_m - across_axis(c, a.position_m, wall_offset).norm();
    }
    for (std::size_t k = 1; k <= walls_; ++k) gap[0] = std::min(gap[0], gap[k]);
  }
}

DAMPRIG_SIMD_CLONES void Simulation::flush_walls(WallBlock& b, double dt) {
  const int n = b.law.size;
  if (n == 0) return;
  ContactBlock& k = b.law;
  if (setup_.energy_books) {
    wall_law_.update_block(k, dt);
  } else {
    wall_law_.update_block_without_books(k, dt);
  }
  // Each contact's history and dissipation, and its load [f t_x] [t_y t_z] with the torque
  // (-r n) x t + 0 (the rolling torque's zero, as update() adds it): four contacts at a time from
  // rows made in registers, as in flush_pairs, the block's last few one by one.
  int c = 0;
  for (; c + 4 <= n; c += 4) {
    const Four minus_r = -column(b.radius_m, c);
    const Four ux = minus_r * column(k.normal[0], c), uy = minus_r * column(k.normal[1], c),
               uz = minus_r * column(k.normal[2], c);
    const Four tx = column(k.tangential_force_n[0], c), ty = column(k.tangential_force_n[1], c),
               tz = column(k.tangential_force_n[2], c);
    const Four zero = broadcast(0.0);
    // (-r n) x t, as cross() takes it.
    const Four torque_x = (uy * tz - uz * ty) + zero, torque_y = (uz * tx - ux * tz) + zero,
               torque_z = (ux * ty - uy * tx) + zero;
    Four heads[4];
    Two tails[4];
    loads_by_contact(
        {column(k.force_n[0], c), column(k.force_n[1], c), column(k.force_n[2], c), torque_x},
        torque_y,
        torque_z,
        heads,
        tails);
    for (int m = 0; m < 4; ++m) {
      const std::size_t s = index(b.ball[c + m]), w = index(b.wall[c + m]);
      write_back(k, c + m, wall_state_[s * walls_ + w], books(s, kSlots));
      put_end_load(wall_load_[s * walls_ + w], heads[m], tails[m]);
    }
  }
  for (; c < n; ++c) {
    const std::size_t s = index(b.ball[c]), w = index(b.wall[c]);
    write_back(k, c, wall_state_[s * walls_ + w], books(s, kSlots));
    const double r = -b.radius_m[c];
    const Components t = cross(r * k.normal[0][c],
                               r * k.normal[1][c],
                               r * k.normal[2][c],
                               k.tangential_force_n[0][c],
                               k.tangential_force_n[1][c],
                               k.tangential_force_n[2][c]);
    store_end_load(wall_load_[s * walls_ + w],
                   {k.force_n[0][c], k.force_n[1][c], k.force_n[2][c]},
                   {t.x + 0.0, t.y + 0.0, t.z + 0.0});
  }
  k.size = 0;
}

// Each ball's contact with each wall, in the balls' and then the walls' order; the loads are
// summed by gather_forces.
DAMPRIG_SIMD_CLONES void Simulation::wall_forces(int begin, int end, double dt, WallBlock& block) {
  if (walls_ == 0) return;
  const bool batched = wall_law_.blockable();
  int queued = 0;  // as in pair_forces
  const auto flush = [&] {
    block.law.size = queued;
    flush_walls(block, dt);
    queued = 0;
  };
  // Walls, which move together by y along the vibration axis.
  const Eigen::Vector3d wall_offset = y_ * setup_.container.vibration_axis;
  const Eigen::Vector3d wall_velocity = y_dot_ * setup_.container.vibration_axis;
  const double drift = wall_margin_ + std::abs(y_ - wall_build_y_);
  for (int i = begin; i < end; ++i) {
    const std::size_t s = index(i);
    const double* gap = &wall_gap_[s * (walls_ + 1)];
    const std::uint32_t touched = wall_touching_[s];
    if (gap[0] > drift && touched == 0) continue;
    // A wall this ball cannot have reached, with no contact to end.
    const auto out_of_reach = [&](std::size_t wall) {
      return gap[wall + 1] > drift && (touched >> wall & 1u) == 0;
    };
    const Sphere& a = spheres_[s];
    double* dissipated = books(s, kSlots);
    std::size_t w = 0;
    std::uint32_t touching = 0;  // the walls touched after this step, a bit each
    const auto wall_contact = [&](const Eigen::Vector3d& normal, double overlap)
        __attribute__((always_inline)) {
      ContactState& state = wall_state_[s * walls_ + w];
      if (overlap <= 0.0) {
        if (state.overlap_m > 0.0) {
          flush();  // the waiting ones add their dissipation first
          end_contact(state, dissipated);
        }
        return;
      }
      touching |= std::uint32_t{1} << w;
      // v - v_wall + w x (-r n), component by component (see cross above).
      const double minus_r = -a.radius_m;
      const Components spin = cross(a.angular_velocity_rad_s[0],
                                    a.angular_velocity_rad_s[1],
                                    a.angular_velocity_rad_s[2],
                                    minus_r * normal[0],
                                    minus_r * normal[1],
                                    minus_r * normal[2]);
      const double v_rel[3] = {(a.velocity_m_s[0] - wall_velocity[0]) + spin.x,
                               (a.velocity_m_s[1] - wall_velocity[1]) + spin.y,
                               (a.velocity_m_s[2] - wall_velocity[2]) + spin.z};
      if (batched) {
        const int c = queued++;
        block.ball[c] = i;
        block.wall[c] = static_cast<int>(w);
        block.radius_m[c] = a.radius_m;
        for (int x = 0; x < 3; ++x) {
          block.law.normal[x][c] = normal[x];
          block.law.velocity_m_s[x][c] = v_rel[x];
          block.law.spring_m[x][c] = state.tangential_spring_m[x];
        }
        block.law.overlap_m[c] = overlap;
        block.law.effective_radius_m[c] = a.radius_m;
        block.law.effective_mass_kg[c] = mass_[s];
        block.law.tangential_stiffness_n_m[c] = state.tangential_stiffness_n_m;
        if (queued == WallBlock::kCapacity) flush();
        return;
      }
      ContactResult r;
      wall_law_.update({normal,
                        overlap,
                        Eigen::Vector3d(v_rel[0], v_rel[1], v_rel[2]),
                        a.angular_velocity_rad_s,
                        a.radius_m,
                        mass_[s],
                        dt},
                       state,
                       r);
      add_dissipation(dissipated, r);
      EndLoad& load = wall_load_[s * walls_ + w];
      load.force_n = r.force_n;
      load.torque_nm = (-a.radius_m * normal).cross(r.tangential_force_n) + r.rolling_torque_nm;
    };
    for (const PlaneWall& p : setup_.planes) {
      if (!out_of_reach(w))
        wall_contact(p.normal, a.radius_m - height_above(p, a.position_m, wall_offset));
      ++w;
    }
    for (const CylinderWall& c : setup_.cylinders) {
      if (out_of_reach(w)) {
        ++w;
        continue;
      }
      const Eigen::Vector3d radial = across_axis(c, a.position_m, wall_offset);
      const double clear = c.radius_m - a.radius_m;
      if (clear > 0.0 && radial.squaredNorm() < clear * clear) {  // clear of the side wall
        wall_contact(radial, 0.0);
        ++w;
        continue;
      }
      const double rho = radial.norm();
      wall_contact(
          rho > 0.0 ? Eigen::Vector3d(-radial / rho) : Eigen::Vector3d(c.axis.unitOrthogonal()),
          rho > 0.0 ? a.radius_m - (c.radius_m - rho) : 0.0);  // normal points inwards
      ++w;
    }
    wall_touching_[s] = touching;
  }
  flush();
}

void Simulation::note_wall_contacts() {
  for (std::size_t s = 0; s < spheres_.size(); ++s) {
    std::uint32_t touching = 0;
    for (std::size_t w = 0; w < walls_; ++w) {
      if (wall_state_[s * walls_ + w].overlap_m > 0.0) touching |= std::uint32_t{1} << w;
    }
    wall_touching_[s] = touching;
  }
}

namespace {

// A ball's position and radius, [x y z r] (BallExtent), and its velocity and spin, [v_x v_y v_z
// w_x] and [w_y w_z] (Sphere), as vectors: the update reads them once and writes them back once.
static_assert(sizeof(Sphere) == 10 * sizeof(double),
              "a ball's radius, position, velocity and spin are contiguous");
constexpr std::size_t kPositionAt = sizeof(double), kVelocityAt = sizeof(double) * 4,
                      kSpinTailAt = sizeof(double) * 8;

template <typename Extent>
[[gnu::always_inline]] inline Four load_extent(const Extent& e) {
  static_assert(sizeof(Extent) == 4 * sizeof(double), "an extent is four doubles");
  return *reinterpret_cast<const FourAt*>(&e);
}

[[gnu::always_inline]] inline void load_motion(const Sphere& s, Four& front, Two& back) {
  const auto* bytes = reinterpret_cast<const unsigned char*>(&s);
  front = *reinterpret_cast<const FourAt*>(bytes + kVelocityAt);
  back = *reinterpret_cast<const TwoAt*>(bytes + kSpinTailAt);
}

// Body force per unit mass in the rotating frame: gravity, centrifugal, Coriolis, in lanes 0-2;
// each lane rounded as Eigen rounds a + (w^2 r - 2w (axis x v)) component by component, with r's
// part along the axis taken away (r . axis as (x + y) + z). Lane 3 is not a component.
template <typename View>
[[gnu::always_inline]] inline Four body_acceleration(const View& v,
                                                     const Four& x,
                                                     const Four& velocity) {
  const double omega = v.rotation_speed_rad_s;
  if (omega == 0.0) return v.g;
  Four r = x - v.centre;
  const double along = (r[0] * v.axis[0] + r[1] * v.axis[1]) + r[2] * v.axis[2];
  r -= broadcast(along) * v.axis;
  // axis x v: (a_y v_z - a_z v_y, a_z v_x - a_x v_z, a_x v_y - a_y v_x), as cross() takes it.
  const Four v_zxy = __builtin_shuffle(velocity, FourMask{2, 0, 1, 3});
  const Four v_yzx = __builtin_shuffle(velocity, FourMask{1, 2, 0, 3});
  const Four coriolis = v.axis_yzx * v_zxy - v.axis_zxy * v_yzx;
  return v.g + (broadcast(omega * omega) * r - broadcast(2.0 * omega) * coriolis);
}

}  // namespace

// The view is a local copy: through memory, every store (a force, a velocity) made the compiler
// load the next operand and every array's address again, since a store through a double* might
// have moved them.
[[gnu::always_inline]] inline Simulation::BallLoad Simulation::sum_loads(const BallView& v,
                                                                         std::size_t s) {
  Four motion;
  Two spin_tail;
  load_motion(v.spheres[s], motion, spin_tail);
  const Four f = broadcast(v.mass[s]) * body_acceleration(v, load_extent(v.extent[s]), motion);
  // The pairs apart add zeros (f - F is f + (-F) to the bit). In a small bed, where nearly every
  // ball has at most six (or eight) pair ends, a ball's sum walks that many in an unrolled loop, a
  // load of negative zeros standing in past its last end: x + (-0) is x to the bit for every x,
  // -0 included. A loop over each ball's own count would end at an exit the branch predictor
  // misses once a ball. Six ends are walked where nine balls in ten have no more, else eight.
  // (The negative zeros are a constant, not an EndLoad: an EndLoad's Eigen members would make it a
  // static initialised at its first use, whose guard costs every ball a test and a register.)
  alignas(32) static constexpr double kNoLoad[6] = {-0.0, -0.0, -0.0, -0.0, -0.0, -0.0};
  // A load's six components are added as a four-wide and a two-wide vector (the force and the
  // torque's x; the torque's y and z): two additions an end instead of four, each lane's the one
  // its component would have alone, so the same bits.
  static_assert(sizeof(EndLoad) == 6 * sizeof(double), "an end's load is six contiguous doubles");
  const auto parts = [](const EndLoad& e) { return reinterpret_cast<const double*>(&e); };
  Four head = __builtin_shuffle(
      f, Four{0.0, 0.0, 0.0, 0.0}, FourMask{0, 1, 2, 4});  // the torque's x from +0
  Two tail = {0.0, 0.0};
  Four on_walls = {0.0, 0.0, 0.0, 0.0};  // lane 3 unused
  const auto add = [&](const double* load, bool wall) __attribute__((always_inline)) {
    const Four front = *reinterpret_cast<const FourAt*>(load);
    head += front;
    const Two back = *reinterpret_cast<const TwoAt*>(load + 4);
    tail += back;
    if (wall) on_walls -= front;
  };
  const int first = v.incident_start[s], last = v.incident_start[s + 1];
  const auto walk = [&](auto ends) __attribute__((always_inline)) {
    for (int j = 0; j < decltype(ends)::value; ++j) {
      const int k = first + j;
      add(k < last ? parts(v.end_load[index(k)]) : kNoLoad, false);
    }
  };
  if (v.ends_walked == kShortWalk && last - first <= kShortWalk) {
    walk(std::integral_constant<int, kShortWalk>{});
  } else if (v.ends_walked == kLongWalk && last - first <= kLongWalk) {
    walk(std::integral_constant<int, kLongWalk>{});
  } else {
    for (int k = first; k < last; ++k) add(parts(v.end_load[index(k)]), false);
  }
  // The walls touched, in ascending order as before (the lowest bit first).
  for (std::uint32_t touched = v.wall_touching[s]; touched != 0; touched &= touched - 1) {
    add(parts(v.wall_load[s * v.walls + index(std::countr_zero(touched))]), true);
  }
  v.wall_force[s] = {on_walls[0], on_walls[1], on_walls[2]};
  return {head, tail};
}

void Simulation::gather_forces(const BallView& v, std::size_t s) {
  const BallLoad load = sum_loads(v, s);
  v.force[s] = {load.head[0], load.head[1], load.head[2]};
  v.torque[s] = {load.head[3], load.tail[0], load.tail[1]};
}

// Balls begin .. end through one of velocity Verlet's three updates (Kicks); returns the largest
// squared displacements from the last rebuild, axis by axis (0 without a drift). A half-kick is
// v + (dt / 2m) F and w + (dt / 2I) T, lane by lane; the drift x + dt v.
template <Simulation::Kicks kKicks>
[[gnu::always_inline]] inline Simulation::LargestMoves Simulation::kicks_and_drift(
    const BallView& view, int begin, int end, double dt) {
  constexpr bool gather = kKicks != Kicks::kFirst, drifts = kKicks != Kicks::kSecond;
  const BallView v = view;
  Four worst = {0.0, 0.0, 0.0, 0.0};
  for (std::size_t i = index(begin); i < index(end); ++i) {
    Sphere& s = v.spheres[i];
    Four motion;
    Two spin_tail;
    load_motion(s, motion, spin_tail);
    const double kick = 0.5 * dt * v.inverse_mass[i], spin_kick = 0.5 * dt * v.inverse_inertia[i];
    const Four kicks = {kick, kick, kick, spin_kick};
    const Two spin_kicks = {spin_kick, spin_kick};
    const BallLoad load = [&] {
      if constexpr (gather) {
        return sum_loads(v, i);
      } else {
        const Eigen::Vector3d &f = v.force[i], &t = v.torque[i];
        return BallLoad{Four{f[0], f[1], f[2], t[0]}, Two{t[1], t[2]}};
      }
    }();
    // Only a run's last step keeps the forces: the next run's first half-kick reads them (and
    // state() gives them); within a run each is used where it is gathered.
    if constexpr (!drifts) {
      v.force[i] = {load.head[0], load.head[1], load.head[2]};
      v.torque[i] = {load.head[3], load.tail[0], load.tail[1]};
    }
    motion += kicks * load.head;
    spin_tail += spin_kicks * load.tail;
    if constexpr (gather && drifts) {
      motion += kicks * load.head;
      spin_tail += spin_kicks * load.tail;
    }
    auto* bytes = reinterpret_cast<unsigned char*>(&s);
    if constexpr (drifts) {
      const Four at = load_extent(v.extent[i]);  // [x y z r]
      // [x + dt v, r]
      const Four moved_to =
          __builtin_shuffle(at + broadcast(dt) * motion, at, FourMask{0, 1, 2, 7});
      *reinterpret_cast<FourAt*>(&v.extent[i]) = moved_to;
      // The position, and the radius where the velocity's x lies, which the next store puts back.
      *reinterpret_cast<FourAt*>(bytes + kPositionAt) = moved_to;
      const Four d = moved_to - load_extent(v.build_extent[i]);
      const Four d2 = d * d;
      // Lane by lane: one max a ball (a sum across lanes and a max a ball would cost more); the
      // sum of the per-axis maxima bounds every ball's squared distance, so a rebuild may come a
      // little early, never late.
      worst = worst > d2 ? worst : d2;
    }
    // The spin again, whole, as [v_z w_x w_y w_z]: the pair pass reads it right after as two
    // doubles at w_x and one at w_z, which must each lie within one store to be forwarded from it
    // (read across the two stores, they waited for both to be written).
    *reinterpret_cast<FourAt*>(bytes + kVelocityAt) = motion;
    const Four spin =
        __builtin_shuffle(motion, Four{spin_tail[0], spin_tail[1], 0.0, 0.0}, FourMask{2, 3, 4, 5});
    *reinterpret_cast<FourAt*>(bytes + kVelocityAt + 2 * sizeof(double)) = spin;
  }
  return {worst[0], worst[1], worst[2]};
}

DAMPRIG_SIMD_CLONES void Simulation::second_half_kick(const BallView& v,
                                                      int begin,
                                                      int end,
                                                      double dt) {
  kicks_and_drift<Kicks::kSecond>(v, begin, end, dt);
}

DAMPRIG_SIMD_CLONES Simulation::LargestMoves Simulation::first_half_kick_and_drift(
    const BallView& v, int begin, int end, double dt) {
  return kicks_and_drift<Kicks::kFirst>(v, begin, end, dt);
}

// Each ball's second half-kick of one step and first half-kick and drift of the next need only
// that ball's force: one loop.
DAMPRIG_SIMD_CLONES Simulation::LargestMoves Simulation::second_and_first_half(const BallView& v,
                                                                               int begin,
                                                                               int end,
                                                                               double dt) {
  return kicks_and_drift<Kicks::kSecondAndFirst>(v, begin, end, dt);
}

void Simulation::sum_wall_force() const {
  wall_force_.setZero();
  for (int k : slot_) wall_force_ += ball_wall_force_[index(k)];  // in id order
  wall_force_valid_ = true;
}

Eigen::Vector3d Simulation::wall_force_n() const {
  if (!wall_force_valid_) sum_wall_force();
  return wall_force_;
}

void Simulation::run(double dt, long steps, double max_impact_speed_m_s) {
  if (max_impact_speed_m_s != stable_step_speed_) {
    stable_step_ = stable_time_step_s(max_impact_speed_m_s);
    stable_step_speed_ = max_impact_speed_m_s;
  }
  const double limit = stable_step_ * setup_.time_step_factor;
  if (!(dt > 0.0) || dt > limit) {
    throw Error(damprig::detail::message(
        "time step ",
        dt,
        " s exceeds the stability limit ",
        limit,
        " s (",
        setup_.time_step_factor,
        " x the stable step: 0.2 Rayleigh step, 1/20 of the contact time)"));
  }
  if (steps <= 0) return;
  view_valid_ = false;
  const int n = static_cast<int>(spheres_.size());
  // Below a few hundred balls a step is shorter than the threads' barriers: run serially (the
  // result is the same either way).
  const int threads =
      std::min(setup_.threads, std::max(1, n / std::max(1, setup_.min_balls_per_thread)));
  if (threads == 1) {
    step_loop<false>(dt, steps, 1);
    serial_steps_ += steps;
    check_finite();
    return;
  }
  if (!setup_.adaptive_threads) {
    step_loop<true>(dt, steps, threads);
    threaded_steps_ += steps;
    check_finite();
    return;
  }
  // Blocks of steps, each timed: the first with one thread, the next with the team, then whichever
  // was faster, timing the other again now and then. The numbers do not depend on the choice.
  using Clock = std::chrono::steady_clock;
  for (long done = 0; done < steps;) {
    const long block = std::min(kTimedBlockSteps, steps - done);
    bool threaded = false;
    if (serial_step_s_ < 0.0) {
      threaded = false;
    } else if (threaded_step_s_ < 0.0) {
      threaded = true;
    } else {
      threaded = threaded_step_s_ < serial_step_s_;
      if (timed_blocks_ % kRetimeEvery == kRetimeEvery - 1) threaded = !threaded;
    }
    const auto started = Clock::now();
    if (threaded) {
      step_loop<true>(dt, block, threads);
      threaded_steps_ += block;
    } else {
      step_loop<false>(dt, block, 1);
      serial_steps_ += block;
    }
    const double per_step =
        std::chrono::duration<double>(Clock::now() - started).count() / static_cast<double>(block);
    // Only whole blocks are timed: a short one (the end of a run) includes the start's overhead.
    if (block == kTimedBlockSteps) (threaded ? threaded_step_s_ : serial_step_s_) = per_step;
    ++timed_blocks_;
    done += block;
  }
  check_finite();
}

void Simulation::check_finite() const {
  // A sum of the components is finite only when each is (inf - inf is NaN): one test a ball.
  const auto finite = [](const Eigen::Vector3d& v) { return std::isfinite(v[0] + v[1] + v[2]); };
  const auto diverged = [&](const std::string& what) {
    throw Error(damprig::detail::message(
        "the simulation diverged by t = ",
        time_s_,
        " s: ",
        what,
        " is no longer finite (forces or speeds beyond the range of a double: a "
        "time step too long for the contact laws, or a motion too violent)"));
  };
  // The container first: where it diverged, it took the balls with it.
  if (!std::isfinite(y_ + y_dot_)) diverged("the container's displacement or velocity");
  for (std::size_t k = 0; k < spheres_.size(); ++k) {
    const Sphere& s = spheres_[k];
    if (!finite(s.position_m) || !finite(s.velocity_m_s) || !finite(s.angular_velocity_rad_s)) {
      diverged(damprig::detail::message("ball ", id_[k], "'s position, velocity or spin"));
    }
  }
  if (diverged_) diverged("a ball's position");
}

template <bool kParallel>
void Simulation::step_loop(double dt, long steps, int threads) {
  const Eigen::Vector3d& axis = setup_.container.vibration_axis;
  const SdofMotion* sdof = std::get_if<SdofMotion>(&container_law_);
  const int n = static_cast<int>(spheres_.size());
  // A rebuild is due once two balls may have closed the skin: each moved more than half of it.
  const double half_skin = 0.5 * skin_m();
  const auto between = [&](bool rebuild) {
    if (sdof) sdof->initial_integrate(dt, wall_force_.dot(axis), y_, y_dot_);
    time_s_ += dt;
    update_container_kinematics(time_s_);
    if (rebuild) build_neighbour_list();
  };
  const auto finish = [&] {
    if (sdof) {
      sum_wall_force();
      damper_dissipated_ += sdof->final_integrate(dt, wall_force_.dot(axis), y_, y_dot_);
    } else {
      // A driven container's work on the balls, -F_walls . v_walls, by the trapezoidal rule. At
      // rest it does none whatever the force (-F . 0 is a zero), so the force is then summed only
      // when asked for: the sum reads every ball's wall force in id order, half of them, with two
      // threads, from the other thread's cache.
      const bool at_rest = y_dot_ == 0.0;
      if (at_rest) {
        wall_force_valid_ = false;
      } else {
        sum_wall_force();
      }
      const double power = at_rest ? 0.0 : -wall_force_.dot(axis) * y_dot_;
      container_work_ += 0.5 * dt * (container_power_ + power);
      container_power_ = power;
    }
  };
  // The balls are shared among the threads as contiguous runs of slots (slabs of space), cut so
  // that each thread has about the same number of candidate pairs and contacts to visit (a bed's
  // floor layers have more than its free surface), and recut after every rebuild; separate cuts for
  // the pair phase (candidates, contacts of the pairs a ball owns) and the update phase (its pairs
  // to sum, its wall contacts), which barriers separate. Each thread's largest displacement goes to
  // its own slot (a max does not depend on the order). Without the threads it is one run of all
  // balls.
  std::vector<LargestMoves> moved_by_thread(index(threads));
  std::vector<int> bounds(index(threads) + 1, n), pair_bounds(index(threads) + 1, n);
  bounds[0] = pair_bounds[0] = 0;
  const auto cut_by = [&](std::vector<int>& at, const auto& weight) {
    double total = 0.0;
    for (int i = 0; i < n; ++i) total += weight(i);
    double sum = 0.0;
    int t = 1;
    for (int i = 0; i < n && t < threads; ++i) {
      sum += weight(i);
      while (t < threads && sum >= total * t / threads) at[index(t++)] = i + 1;
    }
    while (t < threads) at[index(t++)] = n;
    at[index(threads)] = n;
  };
  const auto cut = [&] {
    if (threads == 1) return;
    cut_by(pair_bounds, [&](int i) {
      double w = 1.0;
      for (int p = list_.start[index(i)]; p < list_.start[index(i) + 1]; ++p)
        w += list_.touching[index(p)] != 0 ? 5.0 : 1.0;
      return w;
    });
    cut_by(bounds, [&](int i) {
      double w = 3.0 + (list_.incident_start[index(i) + 1] - list_.incident_start[index(i)]);
      for (std::size_t k = 0; k < walls_; ++k)
        w += wall_state_[index(i) * walls_ + k].overlap_m > 0.0 ? 5.0 : 0.5;
      return w;
    });
  };
  cut();
  long cut_at = rebuilds_;
  // A rebuild is due once two balls may have closed the skin: each moved more than half of it. The
  // test takes the largest displacement along each axis over all threads (a max, whatever the
  // order: every thread, and any number of threads, reads the same answer), and their sum, which
  // is at least any ball's squared distance: a rebuild may come a little early, never late.
  const auto rebuild_due = [&] {
    LargestMoves worst;
    for (const LargestMoves& m : moved_by_thread) {
      worst.x2 = std::max(worst.x2, m.x2);
      worst.y2 = std::max(worst.y2, m.y2);
      worst.z2 = std::max(worst.z2, m.z2);
    }
    return (worst.x2 + worst.y2) + worst.z2 > half_skin * half_skin;
  };
  const auto between_and_cut = [&](bool rebuild) {
    between(rebuild);
    if (rebuilds_ != cut_at) {
      cut();
      cut_at = rebuilds_;
    }
  };
  // Each ball's second half-kick of one step and first half-kick and drift of the next are one loop
  // (they need only that ball's force), so that a step has two synchronisation points, after the
  // pair forces and after the balls' update, and a third after the container's update only when
  // the neighbour list is rebuilt.
  const auto team = [&] {
    PairBlock block;  // each thread's own
    WallBlock wall_block;
    std::size_t me = 0;
    if constexpr (kParallel) me = index(omp_get_thread_num());
    const auto barrier = [] {
      if constexpr (kParallel) {
#pragma omp barrier
      }
    };
    const auto by_one = [](const auto& work) {  // one thread works, the others wait for it
      if constexpr (kParallel) {
#pragma omp single
        work();
      } else {
        work();
      }
    };
    LargestMoves moved = first_half_kick_and_drift(ball_view(), bounds[me], bounds[me + 1], dt);
    moved_by_thread[me] = moved;
    barrier();
    by_one([&] { between_and_cut(rebuild_due()); });
    for (long step = 0; step < steps; ++step) {
      const bool last = step + 1 == steps;
      pair_forces(pair_bounds[me], pair_bounds[me + 1], dt, block);
      barrier();
      const int begin = bounds[me], end = bounds[me + 1];  // read before the single may recut them
      wall_forces(begin, end, dt, wall_block);
      // (The arrays' addresses after the last rebuild, which every thread has passed.)
      const BallView view = ball_view();
      if (last) {
        second_half_kick(view, begin, end, dt);
        moved = LargestMoves{};
      } else {
        moved = second_and_first_half(view, begin, end, dt);
      }
      moved_by_thread[me] = moved;
      barrier();
      // Without a rebuild the container's update needs no barrier after it: one thread does it
      // while the others begin the next pair pass, which does not read the container (its wall
      // pass, behind the next barrier, does).
      if (!last && rebuild_due()) {
        by_one([&] {
          finish();
          between_and_cut(true);
        });
      } else if (me == 0) {
        finish();
        if (!last) between(false);
      }
    }
  };
  if constexpr (kParallel) {
#pragma omp parallel num_threads(threads) default(shared)
    team();
  } else {
    team();
  }
}

const std::vector<Sphere>& Simulation::spheres() const {
  if (!view_valid_) {
    view_.resize(spheres_.size());
    for (std::size_t e = 0; e < spheres_.size(); ++e) view_[e] = spheres_[index(slot_[e])];
    view_valid_ = true;
  }
  return view_;
}

// Both without copying the state: they are asked for at every sample (and contacts() at every
// step by the impact tests).
std::size_t Simulation::contacts() const {
  std::size_t count = 0;
  for (const char touching : list_.touching) count += touching != 0 ? 1 : 0;
  for (const ContactState& c : wall_state_) count += c.overlap_m > 0.0 ? 1 : 0;
  return count;
}

double Simulation::memory_bytes_per_particle() const {
  if (spheres_.empty()) return 0.0;
  const auto bytes = [](const auto& v) { return static_cast<double>(v.capacity() * sizeof(v[0])); };
  const double total = bytes(spheres_) + bytes(mass_) + bytes(inertia_) + bytes(inverse_mass_) +
                       bytes(inverse_inertia_) + bytes(force_) + bytes(torque_) +
                       bytes(start_position_) + bytes(build_extent_) + list_.memory_bytes() +
                       bytes(id_) + bytes(slot_) + bytes(extent_) + bytes(wall_state_) +
                       bytes(wall_load_) + bytes(wall_gap_) + bytes(wall_touching_) +
                       bytes(ball_wall_force_) + bytes(dissipated_);
  return total / static_cast<double>(spheres_.size());
}

}  // namespace damprig::dem
