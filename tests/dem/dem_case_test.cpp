// Case files and the rig procedure's building blocks: random insertion and the settled bed.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "damprig/dem/diagnostics.hpp"
#include "damprig/dem/procedure.hpp"

namespace damprig::dem {
namespace {

TEST(PouredBed, FiveHundredThreeMillimetreBallsInATwentyMillimetreCylinder) {
  // 500 x 3 mm steel balls (mu = 0.3, e = 0.8) inserted at random into a 20 mm cylinder and settled
  // under gravity for 0.4 s. D/d = 6.7: a strong wall effect. Expected packing fraction of the bulk
  // (the band that leaves out the floor's ordered layers and the free surface, but still spans the
  // whole cross-section): at most Dixon's (1988) dense-bed value for this d/D, void fraction
  // 0.4 + 0.05 d/D + 0.412 (d/D)^2 = 0.417, i.e. 0.58; at least random loose packing of frictional
  // spheres (~0.55, Silbert 2010) less a wall correction of up to 0.05 (half of this cross-section
  // lies within one diameter of the side wall, where the bed is looser): 0.50-0.58. LIGGGHTS 3.8.0
  // pours the 300-ball version of this bed to 0.547 against our 0.540 over the whole bed
  // (docs/dem-validation.md). Over the whole bed height the loose free surface lowers it further.
  DemCase c;
  c.count = 500;
  c.ball_diameter_m = 0.003;
  c.cavity_diameter_m = 0.020;
  c.cavity_depth_m = 0.08;
  c.cavity_axis = CavityAxis::kVibration;
  c.radius_m = 0.0;
  c.ball_ball = {0.8, 0.3};
  c.ball_wall = {0.8, 0.3};
  c.seed = 11;
  SimulationSetup setup = simulation_setup(c);
  setup.threads = 2;
  Simulation sim(setup, insert_balls(c));
  const double dt = 2.5e-7;
  sim.run(dt, static_cast<long>(0.4 / dt), 2.0);
  const EnergyState e = bed_energy(sim);
  EXPECT_LT(e.translational_j + e.rotational_j,
            1e-7);  // settled: ~1e-4 of the potential energy released
  const BedMeasure bed = measure_bed(c, sim.spheres());
  EXPECT_GT(bed.bulk_packing_fraction, 0.50);
  EXPECT_LT(bed.bulk_packing_fraction, 0.58);
  EXPECT_GT(bed.packing_fraction, 0.48);
  EXPECT_LT(bed.packing_fraction, bed.bulk_packing_fraction);
  // Fill height: the solid height N V / A = 22.5 mm over the packing fraction, i.e. 39-47 mm or
  // n_d = 13-15.6 layers; and the highest ball top lies within one diameter and a half above it
  // (a rough free surface).
  const double solid = 500.0 * std::pow(0.003, 3) / 6.0 / (0.25 * 0.02 * 0.02);
  EXPECT_NEAR(solid, 0.0225, 1e-4);
  EXPECT_GT(bed.equivalent_layers, solid / 0.58 / 0.003);
  EXPECT_LT(bed.equivalent_layers, solid / 0.48 / 0.003);
  double top = 0.0;
  for (const Sphere& s : sim.spheres()) top = std::max(top, s.position_m.z() + 0.04 + s.radius_m);
  EXPECT_GT(top, bed.fill_height_m);
  EXPECT_LT(top, bed.fill_height_m + 1.5 * 0.003);
  std::cout << "poured bed: bulk packing fraction " << bed.bulk_packing_fraction
            << ", packing fraction " << bed.packing_fraction << ", fill height "
            << bed.fill_height_m << " m, n_d " << bed.equivalent_layers << ", highest top " << top
            << " m\n";
}

// The bed's measure at a rig at standstill: a radial cavity (axis x, 20 mm across, 16 mm deep)
// under gravity alone, three 3 mm balls in a row on the side wall. The floor is the side wall, so
// the fill height is twice the mean centre height above it, 2 r = d (one layer), and the packing
// fraction is the balls' volume over the depth times the circular segment of that height,
// R^2 acos((R - h) / R) - (R - h) sqrt(2 R h - h^2). (Measured from an end cap, as before, the
// same row was 5.3 layers.) At speed the centrifugal force presses the same balls onto the outer
// end cap, and the height is measured from there.
TEST(BedMeasure, AtStandstillARadialCavitysBedIsMeasuredFromTheSideWall) {
  DemCase c;
  c.ball_diameter_m = 0.003;
  c.cavity_diameter_m = 0.020;
  c.cavity_depth_m = 0.016;
  c.cavity_axis = CavityAxis::kRadial;
  c.radius_m = 0.45;
  c.rotation_speed_rev_s = 0.0;
  const double r = 0.0015, big_r = 0.010;
  std::vector<Sphere> row;
  for (double x : {-0.005, 0.0, 0.005}) {
    Sphere b;
    b.radius_m = r;
    b.position_m = {0.45 + x, 0.0, -big_r + r};
    row.push_back(b);
  }
  const BedMeasure still = measure_bed(c, row);
  EXPECT_NEAR(still.fill_height_m, 2.0 * r, 1e-15);
  EXPECT_NEAR(still.equivalent_layers, 1.0, 1e-12);
  const double h = 2.0 * r;
  const double segment = big_r * big_r * std::acos((big_r - h) / big_r) -
                         (big_r - h) * std::sqrt(2.0 * big_r * h - h * h);
  const double balls = 3.0 * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  EXPECT_NEAR(still.packing_fraction, balls / (0.016 * segment), 1e-12);
  // At 2 rev/s (71 m/s^2 outwards against 9.81 down) the floor is the outer cap, 8 mm beyond the
  // row's centres, which lie on the cavity's mid-plane: h = 2 x 8 mm.
  c.rotation_speed_rev_s = 2.0;
  const BedMeasure spinning = measure_bed(c, row);
  EXPECT_NEAR(spinning.fill_height_m, 0.016, 1e-15);
  EXPECT_NEAR(spinning.packing_fraction, balls / (std::numbers::pi * big_r * big_r * 0.016), 1e-12);
  // No body force at all: no floor, nothing measured.
  c.rotation_speed_rev_s = 0.0;
  c.gravity_m_s2 = 0.0;
  EXPECT_EQ(measure_bed(c, row).fill_height_m, 0.0);
}

}  // namespace
}  // namespace damprig::dem
