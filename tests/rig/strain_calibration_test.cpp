#include "damprig/rig/strain_calibration.hpp"

#include <gtest/gtest.h>

#include "damprig/core/error.hpp"
#include "damprig/rig/virtual_rig.hpp"

namespace damprig::rig {
namespace {

std::pair<std::vector<double>, std::vector<double>> split(
    const std::vector<std::pair<double, double>>& rows) {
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

// The same points in units far from one: displacements times 1e300 or voltages times 1e-300 (and
// the reverse) give the gain and offset scaled accordingly, within the same standard errors, and
// the same R^2 and hysteresis (before the fit worked at unit scale they came out NaN); a gain
// beyond the range of a double is refused. A rig whose tip never moved has no gain, and is refused.
TEST(StaticCalibration, TheColumnsUnitsChangeNoResult) {
  const auto [y, v] = split(synthesize_static_calibration(2.5e-3, 0.08, 5e-3, 10, 0.01, 3e-4, 7));
  const StaticCalibration reference = fit_static_calibration(y, v, "test");
  for (const auto& [y_unit, v_unit] :
       {std::pair{1e300, 1.0}, std::pair{1.0, 1e-300}, std::pair{1e-150, 1e150}}) {
    SCOPED_TRACE(y_unit);
    std::vector<double> ys = y, vs = v;
    for (double& x : ys) x *= y_unit;
    for (double& x : vs) x *= v_unit;
    const StaticCalibration c = fit_static_calibration(ys, vs, "test");
    const double gain_unit = y_unit / v_unit;
    EXPECT_NEAR(
        c.gain_m_per_v / gain_unit, 2.5e-3, 4.0 * c.gain_standard_error_m_per_v / gain_unit);
    EXPECT_NEAR(c.gain_m_per_v / gain_unit, reference.gain_m_per_v, 1e-12 * reference.gain_m_per_v);
    EXPECT_NEAR(c.offset_m / y_unit, reference.offset_m, 1e-9 * std::abs(reference.offset_m));
    EXPECT_NEAR(c.r_squared, reference.r_squared, 1e-12);
    EXPECT_NEAR(c.hysteresis_fraction, reference.hysteresis_fraction, 1e-12);
  }
  // A gain of 2.5e-3 m/V times 1e-600 is below the smallest double: refused, not written as 0.
  std::vector<double> tiny = y, huge = v;
  for (double& x : tiny) x *= 1e-300;
  for (double& x : huge) x *= 1e300;
  EXPECT_THROW(fit_static_calibration(tiny, huge, "test"), Error);
  const std::vector<double> still(y.size(), 1e-3);
  try {
    fit_static_calibration(still, v, "still.csv");
    ADD_FAILURE() << "a tip that never moved was calibrated";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("still.csv: the tip displacement does not change"),
              std::string::npos)
        << e.what();
  }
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
