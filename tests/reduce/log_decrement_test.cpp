#include "damprig/reduce/log_decrement.hpp"

#include <gtest/gtest.h>

#include "support/synthetic_signals.hpp"

namespace damprig::reduce {
namespace {

TEST(LogDecrement, RecoversDampingAndFrequencyOfACleanDecay) {
  const double fs = 5000.0;
  for (double zeta : {0.01, 0.05}) {
    const auto x = testing::sdof_release(fs, 20000, 15.0, zeta, 1.0);
    const PeakDecayEstimate e = log_decrement(x, fs, 15.0);
    ASSERT_EQ(e.status, PeakDecayStatus::kOk);
    EXPECT_LT(testing::relative_error(e.damping_ratio, zeta), 0.002) << zeta;
    // At zeta = 0.05 nearly all the weight sits on the first few crests, which the smoothing
    // filter's start-up near the record start shifts slightly: 1e-4 holds at 0.01, 5e-4 at 0.05.
    EXPECT_LT(testing::relative_error(e.natural_frequency_hz, 15.0), 5e-4) << zeta;
  }
}

TEST(LogDecrement, NoiseDoesNotBiasTheCrests) {
  // Noise at 1 % of the initial amplitude: the raw crests would be biased upwards near the end.
  const double fs = 5000.0;
  auto x = testing::sdof_release(fs, 40000, 15.0, 0.01, 1.0);
  testing::add_white_noise(x, 0.01, 7);
  const PeakDecayEstimate e = log_decrement(x, fs, 15.0);
  EXPECT_LT(testing::relative_error(e.damping_ratio, 0.01), 0.02);
}

TEST(LogDecrement, ReportsTooFewPeaks) {
  const auto x = testing::sdof_release(1000.0, 120, 10.0, 0.01, 1.0);
  EXPECT_EQ(log_decrement(x, 1000.0, 10.0).status, PeakDecayStatus::kTooFewPeaks);
}

}  // namespace
}  // namespace damprig::reduce
