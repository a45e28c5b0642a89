#include "damprig/reduce/dimensionless_groups.hpp"

#include <gtest/gtest.h>

namespace damprig::reduce {
namespace {

// Small inline table worked by hand: Gamma = A (2 pi f)^2 / 9.81, Gamma_R = R (2 pi Omega)^2
// / 9.81.
TEST(DimensionlessGroups, MatchHandWorkedValues) {
  EXPECT_NEAR(peak_acceleration_factor(1e-3, 20.0), 1.609721, 1e-6);
  EXPECT_NEAR(peak_acceleration_factor(5e-3, 10.0), 2.012152, 1e-6);
  EXPECT_NEAR(centrifugal_acceleration_factor(0.5, 10.0), 201.2152, 1e-4);
  EXPECT_NEAR(centrifugal_acceleration_factor(0.3, 1.0), 1.207291, 1e-6);
  EXPECT_DOUBLE_EQ(equivalent_layers(0.012, 0.003), 4.0);
}

TEST(DimensionlessGroups, GammaAlongADecayIsElementwise) {
  const std::vector<double> a{1e-3, 5e-3};
  const std::vector<double> f{20.0, 10.0};
  const auto gamma = peak_acceleration_factor(a, f);
  EXPECT_NEAR(gamma[0], 1.609721, 1e-6);
  EXPECT_NEAR(gamma[1], 2.012152, 1e-6);
}

}  // namespace
}  // namespace damprig::reduce
