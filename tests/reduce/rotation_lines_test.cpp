#include "damprig/reduce/rotation_lines.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "support/synthetic_signals.hpp"

namespace damprig::reduce {
namespace {

TEST(RotationOrders, ListsOrdersBelowTheLimit) {
  const auto f = rotation_orders_hz(7.5, 4, 25.0);
  ASSERT_EQ(f.size(), 3u);
  EXPECT_DOUBLE_EQ(f[0], 7.5);
  EXPECT_DOUBLE_EQ(f[2], 22.5);
  EXPECT_TRUE(rotation_orders_hz(0.0, 3, 100.0).empty());
}

TEST(LineFit, RecoversAmplitudesPhasesAndOffsetOfKnownLines) {
  const double fs = 500.0;
  const std::size_t n = 5000;
  auto x = testing::tone(fs, n, 6.0, 0.3, 0.4);
  const auto second = testing::tone(fs, n, 12.0, 0.1, -1.0);
  for (std::size_t k = 0; k < n; ++k) x[k] += second[k] + 0.25;
  const std::vector<double> lines{6.0, 12.0};
  const LineFit fit = fit_lines(x, fs, lines);
  // A cos(w t + p) = A cos p cos w t - A sin p sin w t.
  EXPECT_NEAR(fit.offset, 0.25, 1e-10);
  EXPECT_NEAR(fit.cosine[0], 0.3 * std::cos(0.4), 1e-10);
  EXPECT_NEAR(fit.sine[0], -0.3 * std::sin(0.4), 1e-10);
  EXPECT_NEAR(fit.cosine[1], 0.1 * std::cos(-1.0), 1e-10);
  EXPECT_NEAR(fit.sine[1], -0.1 * std::sin(-1.0), 1e-10);
  const auto cleaned = subtract_lines(x, fs, fit, true);
  for (double v : cleaned) EXPECT_NEAR(v, 0.0, 1e-10);
}

}  // namespace
}  // namespace damprig::reduce
