// Case files and the rig procedure's building blocks: random insertion and the settled bed.
#include "damprig/dem/dem_case.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace damprig::dem {
namespace {

TEST(PouredBed, FiveHundredThreeMillimetreBallsInATwentyMillimetreCylinder) {
  // 500 x 3 mm steel balls (mu = 0.3, e = 0.8) inserted at random into a 20 mm cylinder and settled
  // under gravity for 0.4 s. D/d = 6.7: a strong wall effect. Expected mean packing fraction of a
  // frictional monodisperse bed at this ratio: 0.55-0.59 (Dixon 1988: void fraction
  // 0.4 + 0.05 d/D + 0.412 (d/D)^2 = 0.417 for dense beds; poured frictional beds sit a little looser,
  // Silbert et al. 2002: 0.59-0.60 unconfined at mu >= 0.3). Band asserted: 0.53-0.61.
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
  const EnergyState e = sim.energy();
  EXPECT_LT(e.translational_j + e.rotational_j, 1e-7);  // settled: ~1e-4 of the potential energy released
  const BedMeasure bed = measure_bed(c, sim.spheres());
  EXPECT_GT(bed.packing_fraction, 0.53);
  EXPECT_LT(bed.packing_fraction, 0.61);
  // Fill height: the solid height N V / A over the packing fraction, i.e. 22.5 mm / phi = 37-42 mm,
  // n_d = 12-14 layers; and the highest ball top lies within one diameter and a half above it
  // (a rough free surface).
  const double solid = 500.0 * std::pow(0.003, 3) / 6.0 / (0.25 * 0.02 * 0.02);
  EXPECT_NEAR(solid, 0.0225, 1e-4);
  EXPECT_GT(bed.equivalent_layers, solid / 0.61 / 0.003);
  EXPECT_LT(bed.equivalent_layers, solid / 0.53 / 0.003);
  double top = 0.0;
  for (const Sphere& s : sim.spheres()) top = std::max(top, s.position_m.z() + 0.04 + s.radius_m);
  EXPECT_GT(top, bed.fill_height_m);
  EXPECT_LT(top, bed.fill_height_m + 1.5 * 0.003);
  std::cout << "poured bed: packing fraction " << bed.packing_fraction << ", fill height " << bed.fill_height_m
            << " m, n_d " << bed.equivalent_layers << ", highest top " << top << " m\n";
}

}  // namespace
}  // namespace damprig::dem
