// Single contacts of the DEM against contact mechanics: restitution, Hertz contact time, energy.
#include "damprig/dem/simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "damprig/core/error.hpp"
#include "damprig/dem/diagnostics.hpp"

namespace damprig::dem {
namespace {

constexpr double kRadius = 1.5e-3;  // 3 mm steel ball

SimulationSetup wall_setup(NormalModel model, double restitution, double friction = 0.0) {
  SimulationSetup s;
  s.model = model;
  s.particle_particle = {restitution, friction};
  s.particle_wall = {restitution, friction};
  s.planes.push_back({Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()});
  return s;
}

struct Impact {
  double restitution = 0.0;
  double contact_time_s = 0.0;
};

// Drops a ball onto the plane z = 0 at `speed`, steps until it has left, returns v_out / v_in.
Impact impact_on_wall(NormalModel model, double e, double speed) {
  Sphere ball;
  ball.radius_m = kRadius;
  ball.position_m = {0.0, 0.0, kRadius};  // touching
  ball.velocity_m_s = {0.0, 0.0, -speed};
  Simulation sim(wall_setup(model, e), {ball});
  const double dt = sim.stable_time_step_s(speed) / 20.0;
  Impact out;
  for (long step = 0; step < 200000; ++step) {
    sim.run(dt, 1, speed);
    if (sim.contacts() > 0) out.contact_time_s += dt;
    if (sim.contacts() == 0 && sim.spheres()[0].velocity_m_s.z() > 0.0) break;
  }
  out.restitution = sim.spheres()[0].velocity_m_s.z() / speed;
  return out;
}

TEST(ContactLaw, EffectiveModuliOfSteelOnSteel) {
  const Material steel;  // 200 GPa, 0.3
  // 1/E* = 2 (1 - 0.09) / 200 GPa; 1/G* = 2 * 2 (2 - 0.3)(1 + 0.3) / 200 GPa.
  EXPECT_NEAR(effective_youngs_modulus(steel, steel), 200e9 / (2.0 * 0.91), 1.0);
  EXPECT_NEAR(effective_shear_modulus(steel, steel), 200e9 / (4.0 * 1.7 * 1.3), 1.0);
}

TEST(ContactLaw, RayleighStepOfA2mmSteelBall) {
  // pi R sqrt(rho/G) / (0.1631 nu + 0.8766), G = E / 2(1 + nu) = 76.92 GPa, R = 1 mm:
  // pi 1e-3 * 3.1946e-4 / 0.92553 = 1.0843e-6 s (equations.md: 0.1-0.2 of it is 1-2e-7 s).
  EXPECT_NEAR(rayleigh_time_step_s(1e-3, Material{}), 1.0843e-6, 0.0001e-6);
}

TEST(Simulation, LinearSpringDashpotGivesExactlyTheRestitutionAtEverySpeed) {
  for (double e : {0.5, 0.8, 0.95}) {
    for (double v : {0.1, 0.5, 2.0}) {
      // Velocity Verlet at dt = t_c / 400: the dashpot sees half-step velocities, a first-order
      // error of ~0.1 % at e = 0.5.
      EXPECT_NEAR(impact_on_wall(NormalModel::kLinearSpringDashpot, e, v).restitution, e, 0.002 * e)
          << e << " " << v;
    }
  }
}

TEST(Simulation, HertzMindlinRestitutionIsSpeedIndependentAndNearTheInput) {
  for (double e : {0.5, 0.8}) {
    const double slow = impact_on_wall(NormalModel::kHertzMindlin, e, 0.1).restitution;
    const double fast = impact_on_wall(NormalModel::kHertzMindlin, e, 2.0).restitution;
    // The delta^{1/4} dashpot makes the restitution independent of the speed (dimensional
    // analysis); with the sqrt(5/6) factor the LIGGGHTS form reproduces e itself (measured to 0.05
    // %).
    EXPECT_NEAR(slow, fast, 0.003 * e) << e;
    EXPECT_NEAR(slow, e, 0.005 * e) << e;
  }
}

TEST(Simulation, ElasticHertzImpactLastsTheHertzContactTime) {
  const double v = 1.0;
  const Impact impact = impact_on_wall(NormalModel::kHertzMindlin, 1.0, v);
  Sphere ball;
  ball.radius_m = kRadius;
  const double m = 7850.0 * 4.0 / 3.0 * std::numbers::pi * std::pow(kRadius, 3);
  const Material steel;
  const ContactLaw law(NormalModel::kHertzMindlin,
                       effective_youngs_modulus(steel, steel),
                       effective_shear_modulus(steel, steel),
                       {1.0, 0.0});
  // Hertz: t_c = 2.87 (m*^2 / (R* E*^2 v))^{1/5} (equations.md); the constant is 2.868: 0.5 %.
  EXPECT_NEAR(
      impact.contact_time_s, law.hertz_contact_time_s(kRadius, m, v), 0.01 * impact.contact_time_s);
  EXPECT_NEAR(impact.restitution, 1.0, 1e-4);
}

struct ObliqueRebound {
  double normal_restitution, tangential_velocity, spin_times_radius;
};

// A ball hits the plane z = 0 with normal speed vn and tangential speed vt (along x), no spin.
ObliqueRebound oblique_impact(double vn, double vt, double e, double mu) {
  Sphere ball;
  ball.radius_m = kRadius;
  ball.position_m = {0.0, 0.0, kRadius};
  ball.velocity_m_s = {vt, 0.0, -vn};
  Simulation sim(wall_setup(NormalModel::kHertzMindlin, e, mu), {ball});
  const double dt = sim.stable_time_step_s(3.0) / 20.0;
  for (long step = 0; step < 200000; ++step) {
    sim.run(dt, 1, 3.0);
    if (sim.contacts() == 0 && sim.spheres()[0].velocity_m_s.z() > 0.0) break;
  }
  const Sphere& out = sim.spheres()[0];
  // Spin about +y rolls the ball forwards along +x on the plane below it: omega x (-R z) = -omega R
  // x.
  return {
      out.velocity_m_s.z() / vn, out.velocity_m_s.x(), out.angular_velocity_rad_s.y() * kRadius};
}

TEST(Simulation, ObliqueImpactInGrossSlidingFollowsCoulombImpulseTheory) {
  // Sliding throughout when vt > 7/2 mu (1 + e) vn (Maw, Barber & Fawcett 1976; Thornton 1997):
  // the tangential impulse is mu times the normal one, so vt' = vt - mu (1 + e) vn and the spin
  // omega' R = 5/2 mu (1 + e) vn for a solid sphere.
  const double vn = 1.0, vt = 2.0, e = 0.8, mu = 0.1;
  const ObliqueRebound r = oblique_impact(vn, vt, e, mu);
  EXPECT_NEAR(r.normal_restitution, e, 0.005 * e);
  // Mindlin micro-slip before gross sliding takes a little less impulse: 1 % of the change.
  EXPECT_NEAR(vt - r.tangential_velocity, mu * (1.0 + e) * vn, 0.01 * mu * (1.0 + e) * vn);
  EXPECT_NEAR(r.spin_times_radius, 2.5 * mu * (1.0 + e) * vn, 0.01 * 2.5 * mu * (1.0 + e) * vn);
}

TEST(Simulation, ObliqueImpactAtAnyAngleKeepsAngularMomentumAboutTheContactPoint) {
  // m R (vt - vt') = I omega' with I = 2/5 m R^2: omega' R = 5/2 (vt - vt'), in the sticking regime
  // too, where the Mindlin spring may even reverse the tangential velocity (Maw et al.).
  for (const double vt : {0.05, 0.2, 0.6}) {
    const ObliqueRebound r = oblique_impact(1.0, vt, 0.8, 0.5);
    EXPECT_NEAR(r.spin_times_radius, 2.5 * (vt - r.tangential_velocity), 0.005 * vt + 1e-6) << vt;
    EXPECT_LE(std::abs(r.tangential_velocity), vt + 1e-9) << vt;
  }
}

TEST(Simulation, HeadOnBallsConserveMomentumAndRestituteLikeAWallImpact) {
  SimulationSetup s = wall_setup(NormalModel::kLinearSpringDashpot, 0.8);
  s.planes.clear();
  Sphere a, b;
  a.radius_m = b.radius_m = kRadius;
  a.position_m = {-kRadius, 0.0, 0.0};
  b.position_m = {kRadius, 0.0, 0.0};
  a.velocity_m_s = {0.5, 0.0, 0.0};
  b.velocity_m_s = {-0.5, 0.0, 0.0};
  Simulation sim(s, {a, b});
  const double dt = sim.stable_time_step_s(1.0) / 10.0;
  for (int i = 0; i < 100000 && !(sim.contacts() == 0 && sim.spheres()[0].velocity_m_s.x() < 0.0);
       ++i)
    sim.run(dt, 1, 1.0);
  const auto& out = sim.spheres();
  EXPECT_NEAR(out[0].velocity_m_s.x() + out[1].velocity_m_s.x(), 0.0, 1e-12);  // momentum
  EXPECT_NEAR((out[1].velocity_m_s.x() - out[0].velocity_m_s.x()) / 1.0, 0.8, 0.002 * 0.8);
}

TEST(Simulation, ElasticFrictionlessBallsInACylinderConserveEnergy) {
  // Three balls in a 20 mm cavity (side wall and two caps), e = 1, mu = 0, no body force.
  SimulationSetup s = wall_setup(NormalModel::kHertzMindlin, 1.0, 0.0);
  s.planes = {{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()},
              {Eigen::Vector3d(0, 0, 0.01), -Eigen::Vector3d::UnitZ()}};
  s.cylinders = {{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 0.01}};
  std::vector<Sphere> balls(3);
  const double speeds[3][3] = {{0.7, -0.3, 0.2}, {-0.4, 0.5, -0.6}, {0.1, 0.2, 0.9}};
  for (int i = 0; i < 3; ++i) {
    balls[static_cast<std::size_t>(i)].radius_m = kRadius;
    balls[static_cast<std::size_t>(i)].position_m = {-0.005 + 0.005 * i, 0.001 * i, 0.005};
    balls[static_cast<std::size_t>(i)].velocity_m_s = {speeds[i][0], speeds[i][1], speeds[i][2]};
  }
  Simulation sim(s, balls);
  const double initial = bed_energy(sim).total();
  // The energy error of an impact scales with dt^2 (the Hertz potential is only C^1 at first
  // touch): at a quarter of the stable step it stays below 1e-4 over 0.1 s of impacts.
  const double dt = sim.stable_time_step_s(2.0) / 4.0;
  sim.run(dt, static_cast<long>(0.1 / dt), 2.0);  // 0.1 s: dozens of wall and ball impacts
  EXPECT_NEAR(bed_energy(sim).total(), initial, 1e-4 * initial);
}

TEST(Simulation, EnergyBalanceClosesWithDampingAndFriction) {
  // Inelastic, frictional balls in the cylinder: kinetic + elastic + dissipated stays the initial
  // energy (the bookkeeping integrates the dashpot power per step: 1 % after many impacts).
  SimulationSetup s = wall_setup(NormalModel::kHertzMindlin, 0.7, 0.3);
  s.planes = {{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()},
              {Eigen::Vector3d(0, 0, 0.01), -Eigen::Vector3d::UnitZ()}};
  s.cylinders = {{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 0.01}};
  std::vector<Sphere> balls(3);
  for (int i = 0; i < 3; ++i) {
    balls[static_cast<std::size_t>(i)].radius_m = kRadius;
    balls[static_cast<std::size_t>(i)].position_m = {-0.005 + 0.005 * i, 0.001 * i, 0.005};
    balls[static_cast<std::size_t>(i)].velocity_m_s = {0.6 - 0.4 * i, 0.3 * i - 0.2, 0.5};
    balls[static_cast<std::size_t>(i)].angular_velocity_rad_s = {100.0 * i, 0.0, -50.0};
  }
  Simulation sim(s, balls);
  const double initial = bed_energy(sim).total();
  const double dt = sim.stable_time_step_s(2.0) / 4.0;
  sim.run(dt, static_cast<long>(0.05 / dt), 2.0);
  const EnergyState e = bed_energy(sim);
  EXPECT_GT(e.dissipated(), 0.3 * initial);  // a lot was dissipated
  EXPECT_NEAR(e.total() + e.dissipated(), initial, 0.01 * initial);
}

// `count` balls in columns of nine above the floor of a 16 mm cylinder, falling at 0.2 m/s with
// some sideways scatter.
std::vector<Sphere> dropped_balls(int count) {
  std::vector<Sphere> balls;
  for (int k = 0; k < count; ++k) {
    Sphere b;
    b.radius_m = kRadius;
    b.position_m = {-0.004 + 0.004 * (k % 3) + 0.0001 * (k % 7),
                    -0.004 + 0.004 * ((k / 3) % 3),
                    0.002 + 0.0035 * (k / 9)};
    b.velocity_m_s = {0.05 * ((k * 7) % 5 - 2), 0.05 * ((k * 3) % 5 - 2), -0.2};
    balls.push_back(b);
  }
  return balls;
}

TEST(Simulation, FrictionlessLowRestitutionBedKeepsItsBooks) {
  // 40 balls dropped into a cylinder, e = 0.3, no friction: every contact slides, and the spring
  // the sliding law keeps (-c_t v_t / k_t) still holds energy when the contact ends. That energy is
  // lost, and counted: before, the books of this bed were off by more than its whole dissipation
  // (which came out negative); the integrator's own first-order error is 2 % at the stable step.
  SimulationSetup s = wall_setup(NormalModel::kHertzMindlin, 0.3, 0.0);
  s.planes = {{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()},
              {Eigen::Vector3d(0, 0, 0.03), -Eigen::Vector3d::UnitZ()}};
  s.cylinders = {{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 0.008}};
  s.body_acceleration_m_s2 = {0.0, 0.0, -9.81};
  Simulation sim(s, dropped_balls(40));
  const double initial = bed_energy(sim).total();
  const double dt = sim.stable_time_step_s(2.0);
  sim.run(dt, static_cast<long>(0.05 / dt), 2.0);
  const EnergyState e = bed_energy(sim);
  ASSERT_GT(e.dissipated(), 0.0);
  EXPECT_NEAR(e.total() + e.dissipated(), initial, 0.04 * e.dissipated());
}

// A ball at rest, 2 mm above a floor that a prescribed container drives up by 5 mm: the ball never
// moves before the floor reaches it, so no neighbour rebuild re-measures its clearance; the wall
// pass must still see the floor come (the walls' own travel counts against the clearance). From
// the touch on, the ball must ride on the floor: never more than a Hertz overlap below it.
TEST(Simulation, AWallThatMovesOntoABallAtRestPushesIt) {
  SimulationSetup s = wall_setup(NormalModel::kHertzMindlin, 0.8);
  s.container.motion = ContainerMotion::kPrescribed;
  s.container.vibration_axis = Eigen::Vector3d::UnitZ();
  s.container.amplitude_m = 5e-3;
  s.container.frequency_hz =
      10.0;  // the floor's speed at the touch: 2 pi f sqrt(A^2 - (2 mm)^2) = 0.29 m/s
  Sphere ball;
  ball.radius_m = kRadius;
  ball.position_m = {0.0, 0.0, kRadius + 2e-3};
  Simulation sim(s, {ball});
  const double dt = sim.stable_time_step_s(1.0);
  const long quarter = static_cast<long>(0.025 / dt);
  double deepest = 0.0;  // the largest overlap with the floor seen [m]
  for (long step = 0; step < quarter; step += 100) {
    sim.run(dt, 100, 1.0);
    const double floor = sim.container_displacement_m();
    deepest = std::max(deepest, floor + kRadius - sim.spheres()[0].position_m.z());
  }
  // Hertz overlap of a 3 mm steel ball hit at 0.3 m/s: (15 m* v^2 / 16 E* sqrt(R*))^(2/5), m* = m,
  // R* = R, about 3.5 um; passing through would be millimetres.
  EXPECT_GT(sim.spheres()[0].velocity_m_s.z(), 0.1);
  EXPECT_LT(deepest, 10e-6);
  EXPECT_GT(sim.spheres()[0].position_m.z(), kRadius + 2e-3);
}

// A ball pressed into the far corner of a box (walls 1, 3 and 5 of six: every wall's contact is
// found and summed, whatever its index) feels, at rest, the three Hertz forces
// 4/3 E* sqrt(R) delta^(3/2) along the walls' normals, and the walls feel the opposite.
TEST(Simulation, ABallInACornerFeelsEveryWallItTouches) {
  const double side = 0.01;
  SimulationSetup s = wall_setup(NormalModel::kHertzMindlin, 0.8, 0.3);
  s.planes.clear();
  for (int axis = 0; axis < 3; ++axis) {
    const Eigen::Vector3d e = Eigen::Vector3d::Unit(axis);
    s.planes.push_back({Eigen::Vector3d::Zero(), e});  // walls 0, 2, 4
    s.planes.push_back({side * e, -e});                // walls 1, 3, 5
  }
  const Eigen::Vector3d overlap(1e-6, 2e-6, 4e-6);
  Sphere ball;
  ball.radius_m = kRadius;
  ball.position_m = Eigen::Vector3d::Constant(side - kRadius) + overlap;
  const Simulation sim(s, {ball});
  // 1/E* = (1 - nu^2)/E for the ball and again for the wall: steel on steel.
  const double e_star = 200e9 / (2.0 * (1.0 - 0.3 * 0.3));
  const BedState state = sim.state();
  ASSERT_EQ(state.walls.size(), 3U);
  for (int axis = 0; axis < 3; ++axis) {
    const double hertz = 4.0 / 3.0 * e_star * std::sqrt(kRadius) * std::pow(overlap[axis], 1.5);
    EXPECT_NEAR(state.force_n[0][axis], -hertz, 1e-9 * hertz) << "axis " << axis;
    EXPECT_NEAR(sim.wall_force_n()[axis], hertz, 1e-9 * hertz) << "axis " << axis;
  }
  EXPECT_EQ(sim.contacts(), 3U);
}

TEST(Simulation, MoreWallsThanAMaskHoldsAreRefused) {
  SimulationSetup s = wall_setup(NormalModel::kHertzMindlin, 0.8);
  s.planes.assign(Simulation::kMaxWalls + 1, PlaneWall{});
  Sphere ball;
  ball.radius_m = kRadius;
  ball.position_m = {0.0, 0.0, 2.0 * kRadius};
  try {
    const Simulation sim(s, {ball});
    FAIL() << "33 walls were accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("33 walls: at most 32"), std::string::npos) << e.what();
  }
}

TEST(Simulation, TooLargeATimeStepIsRefusedWithTheLimit) {
  Sphere ball;
  ball.radius_m = kRadius;
  ball.position_m = {0.0, 0.0, 0.01};
  Simulation sim(wall_setup(NormalModel::kHertzMindlin, 0.8), {ball});
  try {
    sim.run(1e-5, 1);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("exceeds the stability limit"), std::string::npos);
  }
}

// Values at the limits of a double: a ball at the largest finite speed pushed on by a body force
// leaves the range within a step (inf), and an SDOF mount of a stiffness near the largest double
// overflows its acceleration. Each run stops with an error that says what diverged, instead of
// sorting an infinite position into cells (undefined) or running on in NaNs.
TEST(Simulation, ARunThatLeavesTheRangeOfADoubleStopsWithAnError) {
  const auto expect_diverged = [](Simulation& sim, double dt, const std::string& what) {
    try {
      sim.run(dt, 50);
      FAIL() << "no error";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("diverged"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  SimulationSetup s = wall_setup(NormalModel::kHertzMindlin, 0.8);
  s.body_acceleration_m_s2 = {1e300, 0.0, 0.0};
  Sphere ball;
  ball.radius_m = kRadius;
  ball.position_m = {0.0, 0.0, 0.01};
  ball.velocity_m_s = {std::numeric_limits<double>::max(), 0.0, 0.0};
  Simulation fast(s, {ball});
  expect_diverged(fast, fast.stable_time_step_s(2.0), "ball 0");

  SimulationSetup mount = wall_setup(NormalModel::kHertzMindlin, 0.8);
  mount.container.motion = ContainerMotion::kSdof;
  mount.container.mass_kg = 1e-300;
  mount.container.stiffness_n_m = 1e300;
  mount.container.initial_displacement_m = 1e-3;
  ball.velocity_m_s.setZero();
  Simulation beam(mount, {ball});
  expect_diverged(beam, beam.stable_time_step_s(2.0), "container");
  // The same ball at an ordinary speed runs on.
  ball.velocity_m_s = {1.0, 0.0, 0.0};
  Simulation ordinary(wall_setup(NormalModel::kHertzMindlin, 0.8), {ball});
  EXPECT_NO_THROW(ordinary.run(ordinary.stable_time_step_s(2.0), 50));
}

// A ball rolling on the plane z = 0 under gravity with rolling resistance: the torque mu_r R m g
// opposes the spin, and rolling without slipping (I + m R^2) omega' = -M gives the constant
// deceleration 5/7 mu_r g (solid sphere, I = 2/5 m R^2), for either rolling law once the elastic-
// plastic spring has reached its cap. The kinetic energy lost goes to rolling resistance.
void expect_rolling_deceleration(RollingModel model) {
  SimulationSetup s = wall_setup(NormalModel::kHertzMindlin, 0.5, 0.5);
  s.rolling = model;
  s.particle_wall.rolling_friction = 0.05;
  s.body_acceleration_m_s2 = {0.0, 0.0, -9.81};
  const double m = 7850.0 * 4.0 / 3.0 * std::numbers::pi * std::pow(kRadius, 3);
  // Start at the static overlap under its weight, rolling at 0.1 m/s.
  const Material steel;
  const double e_star = effective_youngs_modulus(steel, steel);
  const double overlap = std::pow(m * 9.81 / (4.0 / 3.0 * e_star * std::sqrt(kRadius)), 2.0 / 3.0);
  Sphere ball;
  ball.radius_m = kRadius;
  ball.position_m = {0.0, 0.0, kRadius - overlap};
  ball.velocity_m_s = {0.1, 0.0, 0.0};
  ball.angular_velocity_rad_s = {0.0, 0.1 / kRadius, 0.0};
  Simulation sim(s, {ball});
  const double dt = sim.stable_time_step_s(1.0);
  const double t = 0.1;
  const double before = bed_energy(sim).translational_j + bed_energy(sim).rotational_j;
  sim.run(dt, static_cast<long>(t / dt), 1.0);
  const double expected = 0.1 - 5.0 / 7.0 * 0.05 * 9.81 * sim.time_s();
  // 1 %: the ball starts with a small vertical oscillation about the static overlap, and the
  // rolling spring needs k_r / M of a radian to reach its cap.
  EXPECT_NEAR(sim.spheres()[0].velocity_m_s.x(), expected, 0.01 * (0.1 - expected));
  EXPECT_NEAR(sim.spheres()[0].angular_velocity_rad_s.y() * kRadius,
              sim.spheres()[0].velocity_m_s.x(),
              1e-4);
  const EnergyState e = bed_energy(sim);
  const double lost = before - e.translational_j - e.rotational_j;
  EXPECT_NEAR(e.ball_wall.rolling_j, lost, 0.02 * lost);
  EXPECT_EQ(e.ball_ball.total(), 0.0);
}

TEST(Simulation, ConstantTorqueRollingResistanceDeceleratesAtFiveSeventhsMuRG) {
  expect_rolling_deceleration(RollingModel::kConstantTorque);
}

TEST(Simulation, ElasticPlasticRollingResistanceDeceleratesAtFiveSeventhsMuRG) {
  expect_rolling_deceleration(RollingModel::kElasticPlastic);
}

TEST(Simulation, DissipationIsSplitBetweenBallBallAndBallWallContacts) {
  // A normal wall impact loses 1/2 m v^2 (1 - e^2) in the normal dashpot, all of it ball-wall; a
  // head-on ball pair loses 1/2 m* v_rel^2 (1 - e^2), all of it ball-ball.
  const double m = 7850.0 * 4.0 / 3.0 * std::numbers::pi * std::pow(kRadius, 3);
  const double e = 0.8, v = 0.5;
  {
    Sphere ball;
    ball.radius_m = kRadius;
    ball.position_m = {0.0, 0.0, kRadius};
    ball.velocity_m_s = {0.0, 0.0, -v};
    Simulation sim(wall_setup(NormalModel::kLinearSpringDashpot, e), {ball});
    const double dt = sim.stable_time_step_s(v) / 20.0;
    for (int i = 0; i < 200000 && !(sim.contacts() == 0 && sim.spheres()[0].velocity_m_s.z() > 0.0);
         ++i)
      sim.run(dt, 1, v);
    const EnergyState state = bed_energy(sim);
    EXPECT_NEAR(state.ball_wall.normal_damping_j,
                0.5 * m * v * v * (1.0 - e * e),
                0.005 * 0.5 * m * v * v * (1.0 - e * e));
    EXPECT_EQ(state.ball_ball.total(), 0.0);
  }
  {
    SimulationSetup s = wall_setup(NormalModel::kLinearSpringDashpot, e);
    s.planes.clear();
    std::vector<Sphere> balls(2);
    for (std::size_t i = 0; i < 2; ++i) {
      balls[i].radius_m = kRadius;
      balls[i].position_m = {i == 0 ? -kRadius : kRadius, 0.0, 0.0};
      balls[i].velocity_m_s = {i == 0 ? v : -v, 0.0, 0.0};
    }
    Simulation sim(s, balls);
    const double dt = sim.stable_time_step_s(2.0 * v) / 20.0;
    for (int i = 0; i < 200000 && !(sim.contacts() == 0 && sim.spheres()[0].velocity_m_s.x() < 0.0);
         ++i)
      sim.run(dt, 1, 2.0 * v);
    const EnergyState state = bed_energy(sim);
    const double expected = 0.5 * (0.5 * m) * (2.0 * v) * (2.0 * v) * (1.0 - e * e);
    EXPECT_NEAR(state.ball_ball.normal_damping_j, expected, 0.005 * expected);
    EXPECT_EQ(state.ball_wall.total(), 0.0);
  }
}

TEST(Simulation, GranularTemperatureIsTheMeanFluctuationEnergy) {
  // Two free balls at +-1 m/s on top of a common drift of 3 m/s: T_g = (1/2) sum 1/2 m 1^2 = m/2.
  SimulationSetup s;
  std::vector<Sphere> balls(2);
  for (std::size_t i = 0; i < 2; ++i) {
    balls[i].radius_m = kRadius;
    balls[i].position_m = {0.01 * static_cast<double>(i), 0.0, 0.0};
    balls[i].velocity_m_s = {3.0 + (i == 0 ? 1.0 : -1.0), 3.0, 0.0};
  }
  Simulation sim(s, balls);
  const double m = 7850.0 * 4.0 / 3.0 * std::numbers::pi * std::pow(kRadius, 3);
  EXPECT_NEAR(granular_temperature_j(sim), 0.5 * m, 1e-12 * m);
}

// A frictional bed of 60 balls dropped into the cylinder, returned after `steps` steps.
std::vector<Sphere> dropped_bed(int threads,
                                double skin_m,
                                long steps,
                                EnergyState* energy = nullptr,
                                bool adaptive = false,
                                long* threaded_steps = nullptr) {
  SimulationSetup s = wall_setup(NormalModel::kHertzMindlin, 0.6, 0.3);
  s.planes = {{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()},
              {Eigen::Vector3d(0, 0, 0.03), -Eigen::Vector3d::UnitZ()}};
  s.cylinders = {{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 0.008}};
  s.body_acceleration_m_s2 = {0.0, 0.0, -9.81};
  s.rolling = RollingModel::kElasticPlastic;
  s.particle_particle.rolling_friction = 0.02;
  s.threads = threads;
  s.min_balls_per_thread = 1;     // threads even for this small bed
  s.adaptive_threads = adaptive;  // false: the team at every step, not only while it is faster
  s.neighbour_skin_m = skin_m;
  Simulation sim(s, dropped_balls(60));
  sim.run(sim.stable_time_step_s(2.0), steps, 2.0);
  if (energy != nullptr) *energy = bed_energy(sim);
  if (threaded_steps != nullptr) {
    *threaded_steps = sim.threaded_steps();
    EXPECT_EQ(sim.threaded_steps() + sim.serial_steps(), steps);
  }
  return sim.spheres();
}

TEST(Simulation, ThreadsAndNeighbourSkinDoNotChangeTheTrajectoriesBitForBit) {
  // Each ball sums its contacts in a fixed order and a contact outside the list cannot exist, so
  // the thread count and the skin (0: a rebuild every step, the exact contact set) must not change
  // a single bit of the result. The skins also take each ball's force sum down each of its paths:
  // six ends walked (skin 0 and 0.1 d), eight (0.6 d, at most of its rebuilds) and the loop over a
  // ball's own ends (d).
  const long steps = 40000;
  EnergyState energy;
  const std::vector<Sphere> reference = dropped_bed(1, 0.0, steps, &energy);
  // The balls did collide with each other, and roll.
  ASSERT_GT(energy.ball_ball.normal_damping_j, 0.01 * energy.ball_wall.normal_damping_j);
  ASSERT_NE(energy.ball_ball.rolling_j, 0.0);  // may be negative: see contact_law.hpp on epsd2
  for (const auto& [threads, skin] : std::vector<std::pair<int, double>>{
           {1, 3e-4}, {2, 3e-4}, {2, 3e-3}, {1, 3e-4}, {1, 1.8e-3}}) {
    const std::vector<Sphere> other = dropped_bed(threads, skin, steps);
    for (std::size_t i = 0; i < reference.size(); ++i) {
      ASSERT_EQ(other[i].position_m, reference[i].position_m)
          << threads << " threads, skin " << skin << ", ball " << i;
      ASSERT_EQ(other[i].angular_velocity_rad_s, reference[i].angular_velocity_rad_s)
          << threads << " " << skin;
    }
  }
}

TEST(Simulation, WithoutEnergyBooksTheMotionIsTheSameToTheBitAndNothingIsBooked) {
  // The energy books are diagnostics: leaving them out (a calibration's runs) must not change a bit
  // of the motion, on the blocked contact path (no rolling) and on the one-at-a-time path
  // (rolling), while nothing is booked for the contacts.
  for (const RollingModel rolling : {RollingModel::kNone, RollingModel::kElasticPlastic}) {
    std::vector<std::vector<Sphere>> beds;
    std::vector<EnergyState> energies;
    for (const bool books : {true, false}) {
      SimulationSetup s = wall_setup(NormalModel::kHertzMindlin, 0.6, 0.3);
      s.planes = {{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()},
                  {Eigen::Vector3d(0, 0, 0.03), -Eigen::Vector3d::UnitZ()}};
      s.cylinders = {{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 0.008}};
      s.body_acceleration_m_s2 = {0.0, 0.0, -9.81};
      s.rolling = rolling;
      s.particle_particle.rolling_friction = rolling == RollingModel::kNone ? 0.0 : 0.02;
      s.energy_books = books;
      Simulation sim(s, dropped_balls(40));
      sim.run(sim.stable_time_step_s(2.0), 20000, 2.0);
      beds.push_back(sim.spheres());
      energies.push_back(bed_energy(sim));
    }
    // With the books, contacts did dissipate, ball-ball and ball-wall; without, none was booked.
    ASSERT_GT(energies[0].ball_ball.normal_damping_j, 0.0);
    ASSERT_GT(energies[0].ball_wall.friction_j, 0.0);
    EXPECT_EQ(energies[1].ball_ball.total(), 0.0);
    EXPECT_EQ(energies[1].ball_wall.total(), 0.0);
    // The stored energies are the motion's, and the same.
    EXPECT_EQ(energies[1].normal_elastic_j, energies[0].normal_elastic_j);
    EXPECT_EQ(energies[1].tangential_elastic_j, energies[0].tangential_elastic_j);
    for (std::size_t i = 0; i < beds[0].size(); ++i) {
      ASSERT_EQ(beds[1][i].position_m, beds[0][i].position_m) << "ball " << i;
      ASSERT_EQ(beds[1][i].velocity_m_s, beds[0][i].velocity_m_s) << "ball " << i;
      ASSERT_EQ(beds[1][i].angular_velocity_rad_s, beds[0][i].angular_velocity_rad_s)
          << "ball " << i;
    }
  }
}

TEST(Simulation, AdaptiveThreadsTimeBothWaysAndGiveTheSameBits) {
  // The run times blocks of 1000 steps with one thread and with the team and keeps the faster:
  // both were timed, every step was run by one of them, and the bits are those of one thread.
  const long steps = 12000;
  const std::vector<Sphere> reference = dropped_bed(1, 3e-4, steps);
  long threaded = 0;
  const std::vector<Sphere> adaptive = dropped_bed(2, 3e-4, steps, nullptr, true, &threaded);
  EXPECT_GE(threaded, 1000);
  EXPECT_LE(threaded, steps - 1000);
  for (std::size_t i = 0; i < reference.size(); ++i) {
    ASSERT_EQ(adaptive[i].position_m, reference[i].position_m) << "ball " << i;
    ASSERT_EQ(adaptive[i].velocity_m_s, reference[i].velocity_m_s) << "ball " << i;
  }
}

}  // namespace
}  // namespace damprig::dem
