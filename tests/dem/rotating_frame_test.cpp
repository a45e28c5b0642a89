// The DEM in the rotating frame and on the moving container: body forces, wall reactions, SDOF.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "damprig/dem/simulation.hpp"

namespace damprig::dem {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRadius = 1.5e-3;

double ball_mass() { return 7850.0 * 4.0 / 3.0 * kPi * std::pow(kRadius, 3); }

// A cavity of radius 6 mm and depth 16 mm whose axis lies along the radius (x) at R = 0.45 m.
SimulationSetup radial_cavity(double restitution, double friction) {
  SimulationSetup s;
  s.particle_particle = {restitution, friction};
  s.particle_wall = {restitution, friction};
  const double radius = 0.45, half_depth = 0.008;
  s.planes = {{Eigen::Vector3d(radius - half_depth, 0, 0), Eigen::Vector3d::UnitX()},
              {Eigen::Vector3d(radius + half_depth, 0, 0), -Eigen::Vector3d::UnitX()}};
  s.cylinders = {{Eigen::Vector3d(radius, 0, 0), Eigen::Vector3d::UnitX(), 0.006}};
  return s;
}

TEST(RotatingFrame, BallAgainstTheOuterWallFeelsMOmegaSquaredR) {
  SimulationSetup s = radial_cavity(0.3, 0.3);
  s.rotation_speed_rad_s = 2.0 * kPi * 5.0;  // 5 rev/s
  Sphere ball;
  ball.radius_m = kRadius;
  ball.position_m = {0.458 - kRadius - 1e-5, 0.0, 0.0};
  Simulation sim(s, {ball});
  const double dt = sim.stable_time_step_s(1.0);
  sim.run(dt, static_cast<long>(0.05 / dt), 1.0);  // settle against the cap
  const double r = sim.spheres()[0].position_m.x();
  // The container carries the ball's centrifugal force: m Omega^2 r along +x (within 0.1 %: the
  // ball is at rest to a few um/s).
  const double expected = ball_mass() * s.rotation_speed_rad_s * s.rotation_speed_rad_s * r;
  EXPECT_NEAR(sim.wall_force_n().x(), expected, 1e-3 * expected);
  EXPECT_LT(sim.spheres()[0].velocity_m_s.norm(), 1e-3);
}

// A free ball (no walls, no gravity) moves on a straight line in the inertial frame; seen from the
// frame spinning at Omega about an axis through c, x(t) = c + R(-Omega t) (x0 - c + (v0 + Omega x
// (x0 - c)) t). This checks the centrifugal and the Coriolis terms together, and that the part of
// the offset along the axis feels neither (the ball starts off the plane of c and drifts along the
// axis).
TEST(RotatingFrame, FreeBallFollowsTheInertialStraightLineSeenFromTheSpinningFrame) {
  SimulationSetup s;
  s.rotation_speed_rad_s = 2.0 * kPi * 2.0;  // 2 rev/s
  s.rotation_axis = Eigen::Vector3d(0.0, 0.0, 1.0);
  s.rotation_centre_m = Eigen::Vector3d(0.01, -0.02, 0.03);
  Sphere ball;
  ball.radius_m = kRadius;
  ball.position_m = {0.45, 0.05, -0.01};
  ball.velocity_m_s = {-0.3, 0.8, 0.2};
  const double duration = 0.125;  // a quarter turn
  const auto error_after = [&](double dt, double& along_axis) {
    Simulation sim(s, {ball});
    sim.run(dt, std::lround(duration / dt), 1.0);
    const double t = sim.time_s();
    const Eigen::Vector3d omega = s.rotation_speed_rad_s * s.rotation_axis;
    const Eigen::Vector3d r0 = ball.position_m - s.rotation_centre_m;
    const Eigen::Vector3d inertial = r0 + (ball.velocity_m_s + omega.cross(r0)) * t;
    const Eigen::Vector3d expected =
        s.rotation_centre_m +
        Eigen::AngleAxisd(-s.rotation_speed_rad_s * t, s.rotation_axis) * inertial;
    along_axis = std::abs(sim.spheres()[0].position_m.z() -
                          (ball.position_m.z() + ball.velocity_m_s.z() * t));
    return (sim.spheres()[0].position_m - expected).norm();
  };
  const double dt = Simulation(s, {ball}).stable_time_step_s(1.0);
  double along = 0.0, along_fine = 0.0;
  const double coarse = error_after(dt, along), fine = error_after(0.5 * dt, along_fine);
  // The Coriolis force, like the dashpots, is taken with the velocity of the half step before
  // (velocity Verlet's), so the scheme is first order in it: the error is about Omega dt (Omega
  // t) |x - c| = 4.1e-6 x 1.57 x 0.46 m = 2.9 um, and halves with the step.
  const double bound = s.rotation_speed_rad_s * dt * s.rotation_speed_rad_s * duration *
                       (ball.position_m - s.rotation_centre_m).norm();
  EXPECT_LT(coarse, 1.5 * bound);
  EXPECT_NEAR(coarse / fine, 2.0, 0.1);
  // Along the axis the ball drifts at its own speed, untouched by either term: to the rounding of
  // its 0.4-0.8 M drifts (a centrifugal pull along the axis would move it by ~50 um).
  EXPECT_LT(along, 1e-11);
  EXPECT_LT(along_fine, 1e-11);
}

TEST(RotatingFrame, SettledBedLoadsTheWallsWithItsWeightUnderTheCombinedBodyForce) {
  SimulationSetup s = radial_cavity(0.3, 0.4);
  s.rotation_speed_rad_s = 2.0 * kPi * 2.0;
  s.body_acceleration_m_s2 = {0.0, 0.0, -9.81};  // gravity along the vibration axis
  std::vector<Sphere> balls;
  for (int i = 0; i < 12; ++i) {
    Sphere b;
    b.radius_m = kRadius;
    b.position_m = {
        0.444 + 0.0035 * (i % 4), -0.0018 + 0.0036 * ((i / 4) % 2), -0.002 + 0.0035 * (i / 8)};
    balls.push_back(b);
  }
  Simulation sim(s, balls);
  const double dt = sim.stable_time_step_s(1.0);
  sim.run(dt, static_cast<long>(0.3 / dt), 1.0);
  Eigen::Vector3d expected = Eigen::Vector3d::Zero();
  for (const auto& b : sim.spheres()) {
    expected += ball_mass() * (Eigen::Vector3d(0, 0, -9.81) +
                               s.rotation_speed_rad_s * s.rotation_speed_rad_s *
                                   Eigen::Vector3d(b.position_m.x(), b.position_m.y(), 0));
  }
  // A quiet bed: walls carry the combined body force to 1 %.
  EXPECT_NEAR(sim.wall_force_n().x(), expected.x(), 0.01 * expected.norm());
  EXPECT_NEAR(sim.wall_force_n().z(), expected.z(), 0.01 * expected.norm());
}

TEST(Container, EmptyContainerOnTheSdofBeamFollowsTheAnalyticDecay) {
  SimulationSetup s = radial_cavity(0.8, 0.3);
  const double m = 0.0943, f = 20.0, zeta = 0.01;
  const double k = m * std::pow(2.0 * kPi * f, 2), c = 2.0 * zeta * std::sqrt(k * m);
  s.container = {ContainerMotion::kSdof, Eigen::Vector3d::UnitZ(), 0.0, 0.0, m, k, c, 1e-3, 0.0};
  Simulation sim(s, {});
  const double dt = 1e-5;
  const double wn = 2.0 * kPi * f, wd = wn * std::sqrt(1.0 - zeta * zeta), sigma = zeta * wn;
  for (int i = 1; i <= 10; ++i) {
    sim.run(dt, 1000, 1.0);
    const double t = sim.time_s();
    const double exact =
        1e-3 * std::exp(-sigma * t) * (std::cos(wd * t) + sigma / wd * std::sin(wd * t));
    // Velocity Verlet at 5000 steps per period: 1e-4 of the initial amplitude.
    EXPECT_NEAR(sim.container_displacement_m(), exact, 1e-7) << t;
  }
}

TEST(Container, BedThatNeverLiftsOffBehavesAsAddedMass) {
  // Vertical vibration with Gamma = 0.2 < 1: the balls stay on the floor and move with it, so the
  // frequency is sqrt(k / (m_e + m_balls)).
  SimulationSetup s;
  s.particle_particle = {0.5, 0.5};
  s.particle_wall = {0.5, 0.5};
  s.body_acceleration_m_s2 = {0.0, 0.0, -9.81};
  s.planes = {{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()}};
  // A light container (5 g) so that the balls' 0.44 g shift the frequency by 4 %, well above the
  // 0.5 % tolerance.
  const double m = 0.005, f_empty = 20.0, k = m * std::pow(2.0 * kPi * f_empty, 2);
  const double amplitude = 0.2 * 9.81 / std::pow(2.0 * kPi * f_empty, 2);
  const double m_balls = 4 * ball_mass();
  // Start at the static equilibrium under the balls' weight plus the amplitude, at rest.
  const double y0 = -m_balls * 9.81 / k + amplitude;
  s.container = {ContainerMotion::kSdof, Eigen::Vector3d::UnitZ(), 0.0, 0.0, m, k, 0.0, y0, 0.0};
  std::vector<Sphere> balls;
  for (int i = 0; i < 4; ++i) {
    Sphere b;
    b.radius_m = kRadius;
    // Resting on the displaced floor with the static Hertz overlap of its weight (~0.12 um).
    b.position_m = {0.004 * i, 0.0, y0 + kRadius - 1.2e-7};
    balls.push_back(b);
  }
  Simulation sim(s, balls);
  const double dt = sim.stable_time_step_s(1.0);
  // Zero crossings of y about its equilibrium over ten periods.
  const double equilibrium = -m_balls * 9.81 / k;
  double previous = sim.container_displacement_m() - equilibrium, first = -1.0, last = -1.0;
  int crossings = 0;
  while (sim.time_s() < 0.6) {
    sim.run(dt, 1, 1.0);
    const double now = sim.container_displacement_m() - equilibrium;
    if (previous > 0.0 && now <= 0.0) {
      const double t = sim.time_s() - dt * now / (now - previous);
      if (first < 0.0) first = t;
      last = t;
      ++crossings;
    }
    previous = now;
  }
  ASSERT_GE(crossings, 8);
  const double measured = (crossings - 1) / (last - first);
  const double expected = std::sqrt(k / (m + m_balls)) / (2.0 * kPi);
  EXPECT_NEAR(measured, expected, 0.005 * expected);
  EXPECT_GT(std::abs(measured - f_empty), 0.03 * f_empty);  // clearly not the empty beam
}

}  // namespace
}  // namespace damprig::dem
