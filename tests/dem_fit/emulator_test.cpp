// The Gaussian-process emulator against truths that do not come from it: the log marginal
// likelihood against a naive formula written here (explicit inverse and determinant), its gradient
// against central differences, exact interpolation without noise, the stated variance covering a
// known smooth function at held-out points, and the fitted nugget recovering a known noise level.
#include "damprig/dem_fit/emulator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace damprig::dem_fit {
namespace {

// Points spread over the unit square by a fixed-seed generator.
Eigen::MatrixXd random_points(Eigen::Index count, Eigen::Index n, unsigned seed) {
  std::mt19937_64 engine(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::MatrixXd z(count, n);
  for (Eigen::Index i = 0; i < count; ++i) {
    for (Eigen::Index k = 0; k < n; ++k) z(i, k) = u(engine);
  }
  return z;
}

double smooth_function(const Eigen::VectorXd& z) {
  return std::sin(2.0 * std::numbers::pi * z(0)) * std::cos(std::numbers::pi * z(1)) + 0.5 * z(1);
}

// The Matern 5/2 kernel and the GLS mean written out plainly, with an explicit inverse.
double naive_log_likelihood(const Eigen::MatrixXd& z,
                            const Eigen::VectorXd& y,
                            const Eigen::VectorXd& noise,
                            const GaussianProcessHyperparameters& h) {
  const Eigen::Index n = z.rows();
  Eigen::MatrixXd k(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) {
      double r2 = 0.0;
      for (Eigen::Index c = 0; c < z.cols(); ++c) {
        r2 += std::pow((z(i, c) - z(j, c)) / h.length_scales[static_cast<std::size_t>(c)], 2);
      }
      const double r = std::sqrt(r2);
      k(i, j) =
          h.signal_variance * (1 + std::sqrt(5.0) * r + 5 * r2 / 3) * std::exp(-std::sqrt(5.0) * r);
    }
    k(i, i) += noise(i) + h.nugget_variance;
  }
  const Eigen::MatrixXd inverse = k.inverse();
  const Eigen::VectorXd one = Eigen::VectorXd::Ones(n);
  const double beta = (one.transpose() * inverse * y)(0) / (one.transpose() * inverse * one)(0);
  const Eigen::VectorXd d = y - beta * one;
  return -0.5 * (d.transpose() * inverse * d)(0) - 0.5 * std::log(k.determinant()) -
         0.5 * static_cast<double>(n) * std::log(2 * std::numbers::pi);
}

TEST(GaussianProcess, LogLikelihoodEqualsTheNaiveFormula) {
  const Eigen::MatrixXd z = random_points(12, 2, 1);
  Eigen::VectorXd y(12);
  for (Eigen::Index i = 0; i < 12; ++i) y(i) = smooth_function(z.row(i).transpose());
  const Eigen::VectorXd noise = Eigen::VectorXd::Constant(12, 1e-3);
  const GaussianProcessHyperparameters h{{0.3, 0.7}, 0.8, 2e-3};
  EXPECT_NEAR(
      gaussian_process_log_likelihood(z, y, noise, h), naive_log_likelihood(z, y, noise, h), 1e-9);
}

TEST(GaussianProcess, LogLikelihoodGradientMatchesCentralDifferences) {
  const Eigen::MatrixXd z = random_points(15, 2, 2);
  Eigen::VectorXd y(15);
  for (Eigen::Index i = 0; i < 15; ++i) y(i) = smooth_function(z.row(i).transpose());
  const Eigen::VectorXd noise = Eigen::VectorXd::Constant(15, 1e-2);
  const GaussianProcessHyperparameters h{{0.4, 0.25}, 1.3, 5e-3};
  std::vector<double> gradient;
  gaussian_process_log_likelihood(z, y, noise, h, &gradient);
  ASSERT_EQ(gradient.size(), 4u);
  const double step = 1e-5;
  for (std::size_t p = 0; p < 4; ++p) {
    auto shifted = [&](double sign) {
      GaussianProcessHyperparameters g = h;
      const auto scale = std::exp(sign * step);
      if (p < 2) g.length_scales[p] *= scale;
      if (p == 2) g.signal_variance *= scale;
      if (p == 3) g.nugget_variance *= scale;
      return gaussian_process_log_likelihood(z, y, noise, g);
    };
    const double numeric = (shifted(1.0) - shifted(-1.0)) / (2 * step);
    EXPECT_NEAR(gradient[p], numeric, 1e-5 * std::max(1.0, std::abs(numeric))) << "parameter " << p;
  }
}

TEST(GaussianProcess, InterpolatesItsTrainingDataWithoutNoise) {
  const Eigen::MatrixXd z = random_points(20, 2, 3);
  Eigen::VectorXd y(20);
  for (Eigen::Index i = 0; i < 20; ++i) y(i) = smooth_function(z.row(i).transpose());
  const GaussianProcess gp(z, y, Eigen::VectorXd::Zero(20), {{0.3, 0.3}, 1.0, 0.0});
  for (Eigen::Index i = 0; i < 20; ++i) {
    const auto p = gp.predict(z.row(i).transpose());
    EXPECT_NEAR(p.mean, y(i), 1e-8);
    EXPECT_LT(p.variance, 1e-8);
  }
  // Far from every point the variance returns to the signal variance (and the mean's share).
  EXPECT_GT(gp.predict(Eigen::Vector2d(30.0, 30.0)).variance, 1.0);
}

TEST(GaussianProcess, StatedVarianceCoversAKnownFunctionAtHeldOutPoints) {
  const Eigen::MatrixXd z = random_points(40, 2, 4);
  const double sigma = 0.01;
  std::mt19937_64 engine(5);
  std::normal_distribution<double> noise(0.0, sigma);
  Eigen::VectorXd y(40);
  for (Eigen::Index i = 0; i < 40; ++i)
    y(i) = smooth_function(z.row(i).transpose()) + noise(engine);
  const GaussianProcess gp =
      GaussianProcess::fit(z, y, Eigen::VectorXd::Constant(40, sigma * sigma));
  const Eigen::MatrixXd held_out = random_points(400, 2, 6);
  int inside = 0;
  double squared = 0.0;
  for (Eigen::Index i = 0; i < held_out.rows(); ++i) {
    const Eigen::VectorXd x = held_out.row(i).transpose();
    const auto p = gp.predict(x);
    const double e = p.mean - smooth_function(x);
    squared += e * e;
    if (std::abs(e) <= 2.0 * std::sqrt(p.variance)) ++inside;
  }
  // The function spans about 2.5; 40 points resolve it to a few per cent.
  EXPECT_LT(std::sqrt(squared / 400.0), 0.05);
  // A Gaussian's 2 sigma holds 95 %: allow for a kernel that is not the function's own.
  EXPECT_GE(inside, 340) << inside << " of 400 inside 2 sigma";
}

TEST(GaussianProcess, FittedNuggetRecoversAnUnknownNoiseLevel) {
  // A plane plus noise of 0.05 that the process is not told about: the nugget must take it.
  const Eigen::MatrixXd z = random_points(80, 2, 7);
  std::mt19937_64 engine(8);
  std::normal_distribution<double> noise(0.0, 0.05);
  Eigen::VectorXd y(80);
  for (Eigen::Index i = 0; i < 80; ++i) y(i) = 0.3 * z(i, 0) - 0.2 * z(i, 1) + noise(engine);
  const GaussianProcess gp = GaussianProcess::fit(z, y, Eigen::VectorXd::Zero(80));
  const double sd = std::sqrt(gp.hyperparameters().nugget_variance);
  // 80 points estimate a standard deviation to about 8 % (1 / sqrt(2 N)): 25 % is 3 of those.
  EXPECT_NEAR(sd, 0.05, 0.0125);
}

TEST(Emulator, PredictsEachOutputWithItsOwnProcess) {
  const Eigen::MatrixXd z = random_points(25, 2, 9);
  Eigen::MatrixXd y(25, 2);
  for (Eigen::Index i = 0; i < 25; ++i) {
    y(i, 0) = smooth_function(z.row(i).transpose());
    y(i, 1) = 3.0 + 0.1 * z(i, 0);
  }
  const Emulator e = Emulator::fit(z, y, Eigen::MatrixXd::Constant(25, 2, 1e-8));
  Eigen::VectorXd mean;
  Eigen::VectorXd variance;
  const Eigen::Vector2d x(0.37, 0.61);
  e.predict(x, mean, variance);
  ASSERT_EQ(mean.size(), 2);
  EXPECT_NEAR(mean(0), smooth_function(x), 0.1);
  EXPECT_NEAR(mean(1), 3.037, 1e-3);
}

}  // namespace
}  // namespace damprig::dem_fit
