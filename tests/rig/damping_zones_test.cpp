// Damping zones (rig/damping_zones.hpp) of decays built by hand with a known step in
// zeta(Gamma/Gamma_R): the transition, the two levels and the high-zone limit.
#include "damprig/rig/damping_zones.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace damprig::rig {
namespace {

// One decay at gamma_r whose cycles run from Gamma/Gamma_R = ratio_from down to 0.1 (geometric
// steps), zeta = high above tau, low_of_decay below.
DecayResult decay_with_step(
    double gamma_r, double ratio_from, double tau, double high, double low_of_decay) {
  DecayResult d;
  d.configuration = "B-3mm";
  d.gamma_r = gamma_r;
  d.release_gamma = ratio_from * gamma_r;
  std::size_t cycle = 0;
  for (double ratio = ratio_from; ratio > 0.1; ratio *= 0.93, ++cycle) {
    DecayCurvePoint p;
    p.cycle = cycle;
    p.gamma_ratio = ratio;
    p.gamma = ratio * gamma_r;
    p.damping_ratio = ratio > tau ? high : low_of_decay;
    d.curve.push_back(p);
  }
  return d;
}

TEST(DampingZones, StepInZetaGivesItsTransitionAndLevels) {
  const double tau = 1.3, high = 0.04;
  std::vector<DecayResult> decays;
  // Five speeds; each decay keeps its own low level (it falls with Gamma_R).
  for (double gamma_r : {1.0, 2.0, 4.0, 8.0, 16.0})
    decays.push_back(decay_with_step(gamma_r, 6.0, tau, high, 0.006 / std::sqrt(gamma_r)));
  std::vector<const DecayResult*> pointers;
  for (const auto& d : decays) pointers.push_back(&d);
  const DampingZones z = classify_damping_zones("B-3mm", pointers, std::nan(""));
  ASSERT_EQ(z.status, "ok");
  // The step lies between two cycles' ratios (steps of 7 %): tau within one step.
  EXPECT_NEAR(z.transition_gamma_ratio, tau, 0.08 * tau);
  EXPECT_DOUBLE_EQ(z.high_zone_damping_ratio, high);
  EXPECT_LT(z.low_zone_damping_ratio, 0.006);
  // Gamma_R,high = release Gamma / tau: all releases at 6 Gamma_R, median 6 x 4.
  EXPECT_NEAR(z.high_zone_limit_gamma_r, 6.0 * 4.0 / z.transition_gamma_ratio, 1e-9);
}

TEST(DampingZones, DecaysAtRestAreLeftOutAndTooFewPointsSayWhy) {
  std::vector<DecayResult> decays = {decay_with_step(0.0, 6.0, 1.3, 0.04, 0.006)};
  for (auto& p : decays[0].curve) p.gamma_ratio = std::numeric_limits<double>::infinity();
  std::vector<const DecayResult*> pointers = {&decays[0]};
  const DampingZones z = classify_damping_zones("B-3mm", pointers, std::nan(""));
  EXPECT_NE(z.status, "ok");
  EXPECT_EQ(z.points, 0u);
}

}  // namespace
}  // namespace damprig::rig
