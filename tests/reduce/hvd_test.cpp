#include "damprig/reduce/hvd.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "support/synthetic_signals.hpp"

namespace damprig::reduce {
namespace {

TEST(Hvd, SeparatesTwoTonesInAmplitudeAndFrequency) {
  // 10 Hz amplitude 1 plus 23 Hz amplitude 0.3; the targets: 1 % in amplitude and 0.5 % in
  // frequency away from the ends (here 10 %..90 % of the record).
  const double fs = 1000.0;
  const std::size_t n = 10000;
  auto x = testing::tone(fs, n, 10.0, 1.0, 0.2);
  const auto second = testing::tone(fs, n, 23.0, 0.3, 1.1);
  for (std::size_t k = 0; k < n; ++k) x[k] += second[k];
  HvdOptions options;
  options.max_components = 2;
  const HvdResult result = hvd(x, fs, options);
  ASSERT_EQ(result.components.size(), 2u);
  const auto& first = result.components[0];
  const auto& other = result.components[1];
  for (std::size_t k = n / 10; k < 9 * n / 10; ++k) {
    EXPECT_NEAR(first.amplitude[k], 1.0, 0.01) << k;
    EXPECT_NEAR(first.frequency_hz[k], 10.0, 0.05) << k;
    EXPECT_NEAR(other.amplitude[k], 0.3, 0.003) << k;
    EXPECT_NEAR(other.frequency_hz[k], 23.0, 0.115) << k;
  }
  EXPECT_NEAR(first.mean_frequency_hz, 10.0, 0.05);
  EXPECT_NEAR(other.mean_frequency_hz, 23.0, 0.115);
  // Energy fractions: 1 / 1.09 and 0.09 / 1.09 for uncorrelated tones of amplitude 1 and 0.3.
  EXPECT_NEAR(first.energy_fraction, 1.0 / 1.09, 0.01);
  EXPECT_NEAR(other.energy_fraction, 0.09 / 1.09, 0.005);
  // Components plus residual rebuild the record exactly.
  for (std::size_t k = 0; k < n; ++k) {
    EXPECT_NEAR(first.signal[k] + other.signal[k] + result.residual[k], x[k], 1e-12);
  }
}

// The two tones of the test above in units that make them 1e-300 or 1e300: the same two components,
// amplitudes to 1 % and frequencies to 0.5 % of the truth, in the record's unit. (Before the
// decomposition worked at unit scale, 1e300 stopped on a NaN cut-off and 1e-300 found nothing.)
TEST(Hvd, TheRecordsUnitChangesNoComponent) {
  const double fs = 1000.0;
  const std::size_t n = 10000;
  for (double unit : {1e-300, 1e300}) {
    SCOPED_TRACE(unit);
    auto x = testing::tone(fs, n, 10.0, unit, 0.2);
    const auto second = testing::tone(fs, n, 23.0, 0.3 * unit, 1.1);
    for (std::size_t k = 0; k < n; ++k) x[k] += second[k];
    HvdOptions options;
    options.max_components = 2;
    const HvdResult result = hvd(x, fs, options);
    ASSERT_EQ(result.components.size(), 2u);
    for (std::size_t k = n / 10; k < 9 * n / 10; k += 97) {
      EXPECT_NEAR(result.components[0].amplitude[k] / unit, 1.0, 0.01) << k;
      EXPECT_NEAR(result.components[0].frequency_hz[k], 10.0, 0.05) << k;
      EXPECT_NEAR(result.components[1].amplitude[k] / unit, 0.3, 0.003) << k;
      EXPECT_NEAR(result.components[1].frequency_hz[k], 23.0, 0.115) << k;
    }
  }
}

TEST(Hvd, SeparatesADecayingToneFromAConstantLine) {
  // e^{-0.1 t} cos(2 pi 15 t) over 10 s stays above the 0.2-amplitude line at 40 Hz, so it is
  // always the dominant component.
  const double fs = 1000.0;
  const std::size_t n = 10000;
  std::vector<double> x(n), envelope(n);
  const auto line = testing::tone(fs, n, 40.0, 0.2);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / fs;
    envelope[k] = std::exp(-0.1 * t);
    x[k] = envelope[k] * std::cos(2.0 * std::numbers::pi * 15.0 * t) + line[k];
  }
  HvdOptions options;
  options.max_components = 2;
  options.cutoff_hz = 5.0;
  const HvdResult result = hvd(x, fs, options);
  ASSERT_EQ(result.components.size(), 2u);
  for (std::size_t k = n / 10; k < 9 * n / 10; ++k) {
    EXPECT_NEAR(result.components[0].amplitude[k], envelope[k], 0.01 * envelope[k]) << k;
    EXPECT_NEAR(result.components[0].frequency_hz[k], 15.0, 0.075) << k;
    EXPECT_NEAR(result.components[1].amplitude[k], 0.2, 0.002) << k;
    EXPECT_NEAR(result.components[1].frequency_hz[k], 40.0, 0.2) << k;
  }
}

TEST(Hvd, StopsWhenTheResidualIsNegligible) {
  const auto x = testing::tone(1000.0, 4000, 50.0, 1.0);
  HvdOptions options;
  options.max_components = 5;
  // The first component leaves ~1e-3 of the energy, all of it within a few periods of the ends
  // (end effects); a threshold of 1 % must stop the decomposition after that one component.
  options.min_residual_energy_fraction = 1e-2;
  const HvdResult result = hvd(x, 1000.0, options);
  EXPECT_EQ(result.components.size(), 1u);
  EXPECT_NEAR(result.components.front().mean_frequency_hz, 50.0, 0.05);
}

// More components than a 16-sample record holds (the case: 64 gave energy fractions that
// summed to 5.8): the components after the first may not hold more energy than they removed from
// the record (to the 2 % the stopping rule allows for the envelope smoothing), so the fractions sum
// to at most 1.02.
TEST(Hvd, EnergyFractionsOfAShortRecordSumToAtMostOne) {
  // Seeds 48 and 160 gave sums of 2.2 and 2.4 before the stopping rule.
  for (std::uint64_t seed : {1u, 2u, 3u, 48u, 160u}) {
    std::vector<double> x(16, 0.0);
    testing::add_white_noise(x, 1.0, seed);
    const auto tone = testing::tone(100.0, 16, 7.0, 2.0);
    for (std::size_t k = 0; k < x.size(); ++k) x[k] += tone[k];
    HvdOptions options;
    options.max_components = 64;
    const HvdResult result = hvd(x, 100.0, options);
    double total = 0.0, residual = 0.0, fractions = 0.0;
    for (std::size_t k = 0; k < x.size(); ++k) {
      total += x[k] * x[k];
      residual += result.residual[k] * result.residual[k];
    }
    for (const HvdComponent& c : result.components) fractions += c.energy_fraction;
    const double first =
        result.components.empty() ? 0.0 : result.components.front().energy_fraction;
    EXPECT_LE(fractions, std::max(first, 1.02 * (1.0 - residual / total)) + 1e-12) << seed;
    EXPECT_LE(fractions, 1.02) << seed;
  }
}

}  // namespace
}  // namespace damprig::reduce
