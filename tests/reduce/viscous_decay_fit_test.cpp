#include "damprig/reduce/viscous_decay_fit.hpp"

#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "support/synthetic_signals.hpp"
#include "viscous_decay_cost.hpp"

namespace damprig::reduce {
namespace {

TEST(ViscousDecayCost, AnalyticJacobianMatchesNumericDifferentiation) {
  const double fs = 1000.0;
  const auto y = testing::sdof_release(fs, 3000, 12.0, 0.03, 1.0);
  const int lines = 2;
  const std::size_t first = 1500, count = 64;
  std::vector<double> basis(count * 2 * lines);
  for (std::size_t k = 0; k < count; ++k) {
    const double t = static_cast<double>(first + k) / fs;
    for (int j = 0; j < lines; ++j) {
      basis[k * 2 * lines + 2 * j] = std::cos(2.0 * std::numbers::pi * (5.0 + 5.0 * j) * t);
      basis[k * 2 * lines + 2 * j + 1] = std::sin(2.0 * std::numbers::pi * (5.0 + 5.0 * j) * t);
    }
  }
  detail::ViscousDecayCost cost(y, first, count, 1.0 / fs, basis, lines);
  std::vector<double> p{2.1, 75.0, 0.9, 0.1, 0.01, 0.02, -0.03, 0.005, 0.001};
  std::vector<const double*> parameters{p.data()};
  // GradientChecker differentiates with Ridders' method, whose default first step (1 % of omega)
  // spans a radian of phase at t = 1.5 s: start it small enough for an oscillatory model.
  ceres::NumericDiffOptions numeric;
  numeric.ridders_relative_initial_step_size = 1e-5;
  const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
  ceres::GradientChecker checker(&cost, no_manifolds, numeric);
  ceres::GradientChecker::ProbeResults results;
  checker.Probe(parameters.data(), 1e-7, &results);
  // Ceres's own verdict is relative per entry, which fails on entries that are zero up to rounding
  // (sin(15 pi) ~ 1e-15); compare with an absolute floor instead.
  const auto& user = results.jacobians[0];
  const auto& numeric_jacobian = results.numeric_jacobians[0];
  ASSERT_EQ(user.rows(), 64);
  ASSERT_EQ(user.cols(), 9);
  for (Eigen::Index r = 0; r < user.rows(); ++r) {
    for (Eigen::Index c = 0; c < user.cols(); ++c) {
      EXPECT_NEAR(user(r, c), numeric_jacobian(r, c), 1e-8 * std::max(1.0, std::abs(numeric_jacobian(r, c))))
          << "row " << r << ", column " << c;
    }
  }
}

TEST(ViscousDecayFit, RecoversAnExactDecayWithLines) {
  const double fs = 2000.0, fn = 18.0, zeta = 0.02;
  const std::size_t n = 10000;
  auto x = testing::sdof_release(fs, n, fn, zeta, 2.0);
  const auto line1 = testing::tone(fs, n, 4.0, 0.1, 0.5);
  const auto line2 = testing::tone(fs, n, 8.0, 0.05, -0.2);
  for (std::size_t k = 0; k < n; ++k) x[k] += line1[k] + line2[k] + 0.3;
  const std::vector<double> lines{4.0, 8.0};
  // A rough guess, 5 % off in frequency and 50 % in decay rate.
  const ViscousDecayGuess guess{0.5 * zeta * 2.0 * std::numbers::pi * fn, 0.95 * fn};
  const ViscousDecayFit fit = fit_viscous_decay(x, fs, guess, lines);
  EXPECT_EQ(fit.status, FitStatus::kConverged) << fit.message;
  EXPECT_NEAR(fit.natural_frequency_hz, fn, 1e-8);
  EXPECT_NEAR(fit.damping_ratio, zeta, 1e-9);
  EXPECT_NEAR(fit.offset, 0.3, 1e-9);
  EXPECT_NEAR(std::hypot(fit.line_cosine[0], fit.line_sine[0]), 0.1, 1e-9);
  EXPECT_NEAR(std::hypot(fit.line_cosine[1], fit.line_sine[1]), 0.05, 1e-9);
  const auto model = viscous_decay_model(fit, fs, n);
  for (std::size_t k = 0; k < n; k += 97) EXPECT_NEAR(model[k], x[k], 1e-8);
}

}  // namespace
}  // namespace damprig::reduce
