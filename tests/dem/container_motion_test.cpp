// The container's motion laws against their closed forms: the harmonic law's own phase origin, the
// SDOF law's acceleration, and which law a ContainerSetup names.
#include "damprig/dem/container_motion.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "damprig/dem/simulation.hpp"

namespace damprig::dem {
namespace {

TEST(ContainerMotion, HarmonicMotionStartsAtItsOwnPhaseZero) {
  const HarmonicMotion h{2e-3, 25.0, 1.7};  // started at t0 = 1.7 s
  const double w = 2.0 * std::numbers::pi * 25.0;
  EXPECT_EQ(h.displacement_m(1.7), 0.0);
  EXPECT_DOUBLE_EQ(h.velocity_m_s(1.7), 2e-3 * w);
  EXPECT_NEAR(h.displacement_m(1.7 + 0.01), 2e-3, 1e-15);  // a quarter period later: the crest
  EXPECT_NEAR(h.velocity_m_s(1.7 + 0.01), 0.0, 1e-12);
  EXPECT_NEAR(h.displacement_m(1.7 + 0.03), -2e-3, 1e-15);
}

TEST(ContainerMotion, SdofAccelerationIsNewtonsLawOfTheBeam) {
  const SdofMotion s{0.1, 400.0, 0.2};
  // m y'' = F - c y' - k y: 0.1 y'' = 0.5 - 0.2 * 0.3 - 400 * 1e-3.
  EXPECT_DOUBLE_EQ(s.acceleration_m_s2(0.5, 1e-3, 0.3), (0.5 - 0.06 - 0.4) / 0.1);
  EXPECT_EQ(s.acceleration_m_s2(0.0, 0.0, 0.0), 0.0);  // at rest in equilibrium
}

TEST(ContainerMotion, TheSetupNamesItsLaw) {
  ContainerSetup c;
  EXPECT_TRUE(std::holds_alternative<HeldMotion>(motion_law(c)));
  c.motion = ContainerMotion::kPrescribed;
  c.amplitude_m = 1e-3;
  c.frequency_hz = 30.0;
  c.start_time_s = 0.5;
  const auto h = std::get<HarmonicMotion>(motion_law(c));
  EXPECT_EQ(h.start_time_s, 0.5);
  EXPECT_EQ(h.amplitude_m, 1e-3);
  c.motion = ContainerMotion::kSdof;
  c.stiffness_n_m = 300.0;
  const auto s = std::get<SdofMotion>(motion_law(c));
  EXPECT_EQ(s.mass_kg, c.mass_kg);
  EXPECT_EQ(s.stiffness_n_m, 300.0);
}

}  // namespace
}  // namespace damprig::dem
