// System characterisation (rig/system_characterization.hpp) of empty-container decays built by hand
// on the Southwell law f^2 = f0^2 + S Omega^2: exact data give S and f0 back, and k_e, c_e follow
// from the beam model's m_e with the measured f_n and zeta.
#include "damprig/rig/system_characterization.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "damprig/rig/virtual_rig.hpp"

namespace damprig::rig {
namespace {

RecordingReduction empty_runs(const std::vector<double>& speeds, double f0, double s) {
  RecordingReduction r;
  for (double omega : speeds) {
    for (int repeat = 0; repeat < 2; ++repeat) {  // two decays per speed
      DecayResult d;
      d.configuration = "B-empty";
      d.rotation_speed_rev_s = omega;
      d.analysis.natural_frequency_hz = std::sqrt(f0 * f0 + s * omega * omega);
      d.analysis.damping_ratio = 0.004;
      r.decays.push_back(d);
    }
  }
  DecayResult balls;  // a configuration with balls is not part of the system
  balls.configuration = "B-3mm";
  balls.analysis.natural_frequency_hz = 100.0;
  r.decays.push_back(balls);
  return r;
}

TEST(SystemCharacterization, SouthwellLawIsRecoveredFromExactPoints) {
  const BeamModel beam(sample_campaign(1).beam);
  const double f0 = 6.8, s = 1.36;
  const auto system = characterize_system({empty_runs({0.0, 1.0, 2.0, 3.0}, f0, s)}, beam);
  ASSERT_EQ(system.status, "ok");
  ASSERT_EQ(system.points.size(), 4u);
  EXPECT_NEAR(system.southwell_coefficient, s, 1e-9 * s);
  EXPECT_NEAR(system.natural_frequency_at_rest_hz, f0, 1e-6 * f0);
  for (const SystemPoint& p : system.points) {
    EXPECT_EQ(p.decays, 2u);
    EXPECT_DOUBLE_EQ(p.damping_ratio, 0.004);
    const double omega = 2.0 * std::numbers::pi * p.natural_frequency_hz;
    EXPECT_DOUBLE_EQ(p.equivalent_mass_kg, beam.at(p.rotation_speed_rev_s).modal_mass_kg);
    EXPECT_NEAR(p.equivalent_stiffness_n_m,
                p.equivalent_mass_kg * omega * omega,
                1e-12 * p.equivalent_stiffness_n_m);
    EXPECT_NEAR(p.equivalent_damping_n_s_m, 2.0 * 0.004 * p.equivalent_mass_kg * omega, 1e-15);
  }
}

TEST(SystemCharacterization, FewerThanThreeSpeedsSayWhy) {
  const BeamModel beam(sample_campaign(1).beam);
  const auto system = characterize_system({empty_runs({0.0, 2.0}, 6.8, 1.36)}, beam);
  EXPECT_NE(system.status.find("fewer than three rotation speeds"), std::string::npos)
      << system.status;
}

}  // namespace
}  // namespace damprig::rig
