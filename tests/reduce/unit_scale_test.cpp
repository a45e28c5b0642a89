// Unit scale: the exponent that brings a record's largest sample into [0.5, 1), and the scaling by
// a power of two, which must change no digit.
#include "damprig/reduce/unit_scale.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace damprig::reduce {
namespace {

TEST(UnitScale, TheLargestSampleLandsInAHalfOpenOctaveBelowOne) {
  for (double peak : {1e-300,
                      3e-9,
                      0.5,
                      0.75,
                      1.0,
                      6.0,
                      1e300,
                      std::numeric_limits<double>::max(),
                      std::numeric_limits<double>::denorm_min()}) {
    SCOPED_TRACE(peak);
    const std::vector<double> x = {0.25 * peak, -peak, 0.0};
    const int e = unit_exponent(x);
    const double scaled = std::abs(scaled_by_power_of_two(x, -e)[1]);
    EXPECT_GE(scaled, 0.5);
    EXPECT_LT(scaled, 1.0);
  }
  EXPECT_EQ(unit_exponent(std::vector<double>{0.0, -0.0}), 0);
  EXPECT_EQ(unit_exponent(std::vector<double>{}), 0);
}

TEST(UnitScale, ScalingThereAndBackGivesTheSameBits) {
  const std::vector<double> x = {0.1, -3.7e-12, 2.0 / 3.0, 123456.789, -0.0};
  for (int e : {-980, -60, -1, 1, 60, 1000}) {  // every value stays a normal double
    SCOPED_TRACE(e);
    const std::vector<double> back = scaled_by_power_of_two(scaled_by_power_of_two(x, e), -e);
    for (std::size_t k = 0; k < x.size(); ++k) EXPECT_EQ(back[k], x[k]) << k;
  }
}

}  // namespace
}  // namespace damprig::reduce
