// Diagnostics over a hand-made bed: every energy against its closed form, computed here.
#include "damprig/dem/diagnostics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace damprig::dem {
namespace {

TEST(Diagnostics, EnergiesOfAHandMadeBedAreTheirClosedForms) {
  const double r = 1.5e-3, m = 7850.0 * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  Sphere a, b;
  a.radius_m = b.radius_m = r;
  a.position_m = {0.0, 0.0, 0.01};
  b.position_m = {0.0, 0.0, 0.01 + 2 * r - 1e-6};  // overlapping by 1 um
  a.velocity_m_s = {0.3, 0.0, 0.0};
  b.velocity_m_s = {-0.1, 0.0, 0.2};
  a.angular_velocity_rad_s = {0.0, 50.0, 0.0};
  BedState bed = bed_of({a, b});
  bed.reference_position_m[0].z() += 0.002;  // ball 0 has fallen 2 mm since its reference
  bed.pairs.push_back({0, 1, ContactHistory{}});
  bed.pairs.back().history.overlap_m = 1e-6;
  bed.pairs.back().history.tangential_spring_m = {2e-7, 0.0, 0.0};
  bed.pairs.back().history.tangential_stiffness_n_m = 4e5;
  bed.dissipated_j[1] = {1e-6, 2e-6, 3e-6, 0.0, 4e-6, 0.0, 5e-6, 0.0};
  SimulationSetup s;
  s.body_acceleration_m_s2 = {0.0, 0.0, -9.81};
  const EnergyState e = bed_energy(bed, s);
  EXPECT_NEAR(e.translational_j, 0.5 * m * (0.09 + 0.01 + 0.04), 1e-18);
  EXPECT_NEAR(e.rotational_j, 0.5 * 0.4 * m * r * r * 2500.0, 1e-18);
  EXPECT_NEAR(e.potential_j, -m * 9.81 * 0.002, 1e-18);
  // Hertz: 8/15 E* sqrt(R*) delta^5/2 with E* = E / 2 (1 - nu^2) for steel on steel, R* = r / 2.
  const double e_star = 200e9 / (2.0 * (1.0 - 0.09));
  EXPECT_NEAR(
      e.normal_elastic_j, 8.0 / 15.0 * e_star * std::sqrt(0.5 * r) * std::pow(1e-6, 2.5), 1e-15);
  EXPECT_NEAR(e.tangential_elastic_j, 0.5 * 4e5 * 4e-14, 1e-20);
  EXPECT_DOUBLE_EQ(e.ball_ball.normal_damping_j, 1e-6);
  EXPECT_DOUBLE_EQ(e.ball_ball.friction_j, 3e-6);
  EXPECT_DOUBLE_EQ(e.ball_wall.normal_damping_j, 4e-6);
  EXPECT_DOUBLE_EQ(e.ball_wall.friction_j, 5e-6);
  EXPECT_EQ(contact_count(bed), 1u);
  // T_g: mean velocity (0.1, 0, 0.1); fluctuations (0.2, 0, -0.1) and (-0.2, 0, 0.1).
  EXPECT_NEAR(granular_temperature_j(bed.balls, s.particle_material), 0.5 * m * 0.05, 1e-18);
}

TEST(Diagnostics, AnEmptyOrRestingBedHasNoEnergyAndNoTemperature) {
  BedState bed;
  EXPECT_EQ(granular_temperature_j(bed.balls, Material{}), 0.0);
  EXPECT_EQ(bed_energy(bed, SimulationSetup{}).total(), 0.0);
  Sphere still;
  still.radius_m = 1e-3;
  const BedState one = bed_of({still});
  EXPECT_EQ(bed_energy(one, SimulationSetup{}).total(), 0.0);
  EXPECT_EQ(granular_temperature_j(one.balls, Material{}), 0.0);
}

}  // namespace
}  // namespace damprig::dem
