#include "damprig/rig/strain_calibration.hpp"

#include <gtest/gtest.h>

#include "damprig/rig/virtual_rig.hpp"

namespace damprig::rig {
namespace {

std::pair<std::vector<double>, std::vector<double>> split(const std::vector<std::pair<double, double>>& rows) {
  std::vector<double> y, v;
  for (const auto& [a, b] : rows) {
    y.push_back(a);
    v.push_back(b);
  }
  return {y, v};
}

TEST(StaticCalibration, RecoversTheTrueGainWithinItsStandardError) {
  // Gain 2.5 mm/V, offset 0.08 V, noise 0.3 mV: the gain must come out within 4 standard errors.
  const auto [y, v] = split(synthesize_static_calibration(2.5e-3, 0.08, 5e-3, 10, 0.0, 3e-4, 7));
  const StaticCalibration c = fit_static_calibration(y, v, "test");
  EXPECT_NEAR(c.gain_m_per_v, 2.5e-3, 4.0 * c.gain_standard_error_m_per_v);
  EXPECT_NEAR(c.offset_m, -0.08 * 2.5e-3, 4.0 * c.offset_standard_error_m);
  EXPECT_GT(c.r_squared, 0.9999);
  EXPECT_FALSE(c.nonlinear);
  EXPECT_EQ(c.points, 21u);
}

TEST(StaticCalibration, MeasuresTheLoadingUnloadingHysteresis) {
  // Unloading reads up to 40 mV high at mid-range; full scale is 5 mm / 2.5 mm/V = 2 V: 2 %.
  const auto [y, v] = split(synthesize_static_calibration(2.5e-3, 0.0, 5e-3, 10, 0.04, 0.0, 1));
  const StaticCalibration c = fit_static_calibration(y, v, "test");
  EXPECT_NEAR(c.hysteresis_fraction, 0.04 / 2.0, 1e-3);
}

TEST(StaticCalibration, FlagsANonlinearResponse) {
  std::vector<double> y, v;
  for (int i = 0; i <= 10; ++i) {
    v.push_back(0.2 * i);
    y.push_back(2.5e-3 * v.back() + 3e-4 * v.back() * v.back());  // 12 % quadratic at full scale
  }
  const StaticCalibration c = fit_static_calibration(y, v, "test");
  EXPECT_TRUE(c.nonlinear);
  EXPECT_FALSE(c.warnings.empty());
}

}  // namespace
}  // namespace damprig::rig
