// Amplitude bins of a damping curve: the edges against the logarithmic spacing, each bin's mean and
// standard error against hand sums, a simulated curve's empty bins filled by the interpolation in
// ln A (exact for a curve linear in ln A) and by the nearest point beyond its ends.
#include "damprig/dem_fit/damping_curve.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "damprig/core/error.hpp"

namespace damprig::dem_fit {
namespace {

rig::DecayCurvePoint point(double amplitude, double f, double zeta) {
  rig::DecayCurvePoint p;
  p.amplitude_m = amplitude;
  p.natural_frequency_hz = f;
  p.damping_ratio = zeta;
  return p;
}

TEST(AmplitudeBins, AreLogarithmicallySpaced) {
  const auto e = amplitude_bin_edges(1e-4, 1e-2, 4);
  ASSERT_EQ(e.size(), 5u);
  for (std::size_t k = 0; k < e.size(); ++k)
    EXPECT_NEAR(e[k], 1e-4 * std::pow(10.0, 0.5 * static_cast<double>(k)), 1e-16);
  EXPECT_EQ(e.front(), 1e-4);
  EXPECT_EQ(e.back(), 1e-2);  // exactly, so that the largest point is not lost to rounding
  // The callers check the range first: a bad one here is a programming error.
  EXPECT_THROW(amplitude_bin_edges(0.0, 1e-2, 4), std::logic_error);
  EXPECT_THROW(amplitude_bin_edges(1e-2, 1e-3, 4), std::logic_error);
  EXPECT_THROW(amplitude_bin_edges(1e-3, 1e-2, 0), std::logic_error);
}

TEST(MeasuredCurve, BinMeansAndStandardErrors) {
  const auto edges = amplitude_bin_edges(1e-3, 4e-3, 2);  // [1, 2) and [2, 4] mm
  // Bin 0: zeta 0.01, 0.02, 0.03 (mean 0.02, s = 0.01, standard error 0.01 / sqrt 3);
  // f 10, 10, 13 (mean 11, s = sqrt 3). Bin 1: one point only, below min_points. A NaN point
  // and one outside the range count nowhere.
  const std::vector<rig::DecayCurvePoint> points = {
      point(1.1e-3, 10.0, 0.01),
      point(1.5e-3, 10.0, 0.02),
      point(1.9e-3, 13.0, 0.03),
      point(3e-3, 9.0, 0.05),
      point(1.2e-3, std::numeric_limits<double>::quiet_NaN(), 0.5),
      point(5e-3, 1.0, 1.0)};
  const BinnedCurve c = bin_measured_curve(points, edges, 2);
  ASSERT_EQ(c.damping_ratio.size(), 2u);
  EXPECT_EQ(c.points[0], 3u);
  EXPECT_EQ(c.points[1], 1u);
  EXPECT_NEAR(c.amplitude_m[0], std::sqrt(2.0) * 1e-3, 1e-18);
  EXPECT_NEAR(c.damping_ratio[0], 0.02, 1e-17);
  EXPECT_NEAR(c.damping_scatter[0], 0.01 / std::sqrt(3.0), 1e-17);
  EXPECT_NEAR(c.frequency_hz[0], 11.0, 1e-14);
  EXPECT_NEAR(c.frequency_scatter[0], std::sqrt(3.0) / std::sqrt(3.0) / 11.0, 1e-15);
  EXPECT_TRUE(std::isnan(c.damping_ratio[1]));
  EXPECT_TRUE(std::isnan(c.damping_scatter[1]));
}

TEST(SimulatedCurve, EmptyBinsAreInterpolatedInLogAmplitude) {
  const auto edges =
      amplitude_bin_edges(1e-4, 1.6e-3, 4);  // centres 1.41e-4, 2.83e-4, 5.66e-4, 1.13e-3
  // zeta = 0.01 + 0.002 ln(A / 1e-4), f = 20 - ln(A / 1e-4): linear in ln A, so the interpolation
  // is exact. Points only in the first and last bins; the middle two are interpolated.
  auto zeta = [](double a) { return 0.01 + 0.002 * std::log(a / 1e-4); };
  auto f = [](double a) { return 20.0 - std::log(a / 1e-4); };
  const std::vector<double> a = {1.41421356e-4, 1.13137085e-3};
  const auto s = simulated_on_bins(a, {f(a[0]), f(a[1])}, {zeta(a[0]), zeta(a[1])}, edges);
  ASSERT_EQ(s.damping_ratio.size(), 4u);
  EXPECT_EQ(s.extrapolated, 0u);
  for (std::size_t b = 1; b < 3; ++b) {
    const double centre = std::sqrt(edges[b] * edges[b + 1]);
    EXPECT_NEAR(s.damping_ratio[b], zeta(centre), 1e-12);
    EXPECT_NEAR(s.frequency_hz[b], f(centre), 1e-10);
  }
  // A curve that covers only the middle: the outer bins take the nearest point's values.
  const std::vector<double> mid = {3e-4, 5e-4};
  const auto t =
      simulated_on_bins(mid, {f(mid[0]), f(mid[1])}, {zeta(mid[0]), zeta(mid[1])}, edges);
  EXPECT_EQ(t.extrapolated, 2u);
  EXPECT_EQ(t.damping_ratio[0], zeta(3e-4));
  EXPECT_EQ(t.damping_ratio[3], zeta(5e-4));
  // Nothing usable: refused.
  EXPECT_THROW(simulated_on_bins({}, {}, {}, edges), Error);
  EXPECT_THROW(simulated_on_bins({std::numeric_limits<double>::quiet_NaN()}, {1.0}, {0.1}, edges),
               Error);
}

}  // namespace
}  // namespace damprig::dem_fit
