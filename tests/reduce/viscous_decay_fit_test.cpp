#include "damprig/reduce/viscous_decay_fit.hpp"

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
  const double* parameters[] = {p.data()};
  std::vector<double> residuals(count), jacobian(count * p.size());
  double* jacobians[] = {jacobian.data()};
  ASSERT_TRUE(cost.Evaluate(parameters, residuals.data(), jacobians));
  // Central differences straight from the definition (Ceres's GradientChecker is not used: its
  // result holds Eigen matrices allocated inside libceres, which an ASan build cannot free safely).
  for (std::size_t c = 0; c < p.size(); ++c) {
    const double h = 1e-6 * std::max(1.0, std::abs(p[c]));
    std::vector<double> plus = p, minus = p;
    plus[c] += h;
    minus[c] -= h;
    std::vector<double> r_plus(count), r_minus(count);
    const double* p_plus[] = {plus.data()};
    const double* p_minus[] = {minus.data()};
    ASSERT_TRUE(cost.Evaluate(p_plus, r_plus.data(), nullptr));
    ASSERT_TRUE(cost.Evaluate(p_minus, r_minus.data(), nullptr));
    for (std::size_t r = 0; r < count; ++r) {
      const double numeric = (r_plus[r] - r_minus[r]) / (2.0 * h);
      // Truncation error of the central difference ~ h^2 times the third derivative, round-off
      // ~ 1e-16 / h: 1e-7 relative (absolute below 1) covers both.
      EXPECT_NEAR(jacobian[r * p.size() + c], numeric, 1e-7 * std::max(1.0, std::abs(numeric)))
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
