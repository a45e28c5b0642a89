// The posterior's quadrature against densities whose answers are known in closed form: a correlated
// Gaussian (quantiles mu + z_q sigma, correlation rho, the 95 % highest-density level at
// chi^2_2(0.95) / 2 below the peak), a Gaussian far narrower than the first grid's cells, a
// half-normal cut by the cube's face, a three-dimensional Gaussian on Sobol points, and a density
// that is zero everywhere.
#include "damprig/dem_fit/posterior.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "damprig/core/error.hpp"

namespace damprig::dem_fit {
namespace {

// ln of a bivariate normal density (unnormalised).
LogDensity gaussian_2d(double m0, double m1, double s0, double s1, double rho) {
  return [=](const Eigen::VectorXd& z) {
    const double a = (z(0) - m0) / s0;
    const double b = (z(1) - m1) / s1;
    return -0.5 * (a * a - 2 * rho * a * b + b * b) / (1 - rho * rho);
  };
}

TEST(Posterior, CorrelatedGaussianGivesItsAnalyticQuantilesAndCorrelation) {
  const WeightedPoints p = weighted_posterior(2, gaussian_2d(0.4, 0.6, 0.05, 0.02, 0.8));
  const MarginalSummary a = marginal(p, 0);
  const MarginalSummary b = marginal(p, 1);
  // Quadrature on 81 cells over about ten standard deviations: a few per cent of sigma.
  EXPECT_NEAR(a.mean, 0.4, 0.002 * 0.05);
  EXPECT_NEAR(a.standard_deviation, 0.05, 0.02 * 0.05);
  EXPECT_NEAR(a.q025, 0.4 - 1.959964 * 0.05, 0.03 * 0.05);
  EXPECT_NEAR(a.q975, 0.4 + 1.959964 * 0.05, 0.03 * 0.05);
  EXPECT_NEAR(a.q160, 0.4 - 0.994458 * 0.05, 0.03 * 0.05);
  EXPECT_NEAR(b.q840, 0.6 + 0.994458 * 0.02, 0.03 * 0.02);
  EXPECT_NEAR(b.q500, 0.6, 0.01 * 0.02);
  EXPECT_NEAR(posterior_correlation(p)(0, 1), 0.8, 0.01);
  // The 95 % region of a bivariate normal: chi^2 with 2 degrees of freedom below 5.9915.
  const double peak = p.log_density.maxCoeff();
  EXPECT_NEAR(highest_density_level(p, 0.95) - peak, -5.9915 / 2, 0.1);
  const Eigen::VectorXd mode = posterior_mode(p);
  EXPECT_NEAR(mode(0), 0.4, 0.05 / 8);
  EXPECT_NEAR(mode(1), 0.6, 0.02 / 8);
}

TEST(Posterior, ANarrowPeakIsRefinedUntilItIsResolved) {
  const double sigma = 1e-4;
  const WeightedPoints p = weighted_posterior(
      1, [&](const Eigen::VectorXd& z) { return -0.5 * std::pow((z(0) - 0.3217) / sigma, 2); });
  const MarginalSummary m = marginal(p, 0);
  EXPECT_NEAR(m.q500, 0.3217, 0.01 * sigma);
  EXPECT_NEAR(m.q975 - m.q025, 2 * 1.959964 * sigma, 0.03 * sigma);
  EXPECT_LT(p.box_upper(0) - p.box_lower(0), 0.01);
}

TEST(Posterior, AHalfNormalCutByTheFaceHasItsMedianInside) {
  // exp(-(1 - z)^2 / (2 s^2)) on [0, 1]: a half-normal from the face at 1, median 1 - 0.67449 s.
  const double s = 0.1;
  const WeightedPoints p = weighted_posterior(
      1, [&](const Eigen::VectorXd& z) { return -0.5 * std::pow((1.0 - z(0)) / s, 2); });
  const MarginalSummary m = marginal(p, 0);
  EXPECT_NEAR(m.q500, 1.0 - 0.67449 * s, 0.01 * s);
  EXPECT_NEAR(m.q025, 1.0 - 2.241403 * s, 0.02 * s);  // the half-normal's 97.5 % point
  EXPECT_LE(m.q975, 1.0);
}

TEST(Posterior, ThreeDimensionsOnSobolPoints) {
  const WeightedPoints p = weighted_posterior(3, [](const Eigen::VectorXd& z) {
    return -0.5 * (std::pow((z(0) - 0.5) / 0.08, 2) + std::pow((z(1) - 0.2) / 0.03, 2) +
                   std::pow((z(2) - 0.7) / 0.05, 2));
  });
  const MarginalSummary b = marginal(p, 1);
  EXPECT_NEAR(b.mean, 0.2, 0.02 * 0.03);
  EXPECT_NEAR(b.q975, 0.2 + 1.959964 * 0.03, 0.08 * 0.03);
  EXPECT_NEAR(marginal(p, 2).standard_deviation, 0.05, 0.05 * 0.05);
}

TEST(Posterior, ADensityThatIsZeroEverywhereIsAnError) {
  EXPECT_THROW(
      weighted_posterior(
          2, [](const Eigen::VectorXd&) { return -std::numeric_limits<double>::infinity(); }),
      Error);
  EXPECT_THROW(
      weighted_posterior(
          1, [](const Eigen::VectorXd&) { return std::numeric_limits<double>::quiet_NaN(); }),
      Error);
}

}  // namespace
}  // namespace damprig::dem_fit
