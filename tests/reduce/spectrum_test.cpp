#include "damprig/reduce/spectrum.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "support/synthetic_signals.hpp"

namespace damprig::reduce {
namespace {

TEST(WelchPsd, WhiteNoiseLevelIsTwiceTheVarianceOverTheSampleRate) {
  const double fs = 1000.0, std_dev = 0.5;
  std::vector<double> x(200000, 0.0);
  testing::add_white_noise(x, std_dev, 42);
  const auto psd = welch_psd(x, fs, 1024);
  // Mean level over the band away from DC and Nyquist; ~390 averages give a 1 % scatter per bin,
  // so the band mean is good to well under 2 %.
  double mean = 0.0;
  std::size_t bins = 0;
  for (std::size_t k = 10; k + 10 < psd.psd.size(); ++k, ++bins) mean += psd.psd[k];
  mean /= static_cast<double>(bins);
  EXPECT_NEAR(mean, 2.0 * std_dev * std_dev / fs, 0.02 * 2.0 * std_dev * std_dev / fs);
}

TEST(WelchPsd, ToneCarriesHalfItsSquaredAmplitude) {
  const double fs = 1000.0;
  const auto x = testing::tone(fs, 100000, 123.4, 2.0);
  const auto psd = welch_psd(x, fs, 2048);
  const double power = std::accumulate(psd.psd.begin(), psd.psd.end(), 0.0) * psd.resolution_hz;
  EXPECT_NEAR(power, 2.0, 0.01);  // A^2 / 2 with A = 2
}

TEST(SpectralPeak, FindsAToneBetweenBins) {
  const double fs = 1000.0;
  const auto x = testing::tone(fs, 100000, 123.4, 1.0);
  const auto psd = welch_psd(x, fs, 4096);
  // The parabolic refinement on a Hann log-spectrum is good to a small fraction of a bin (0.24 Hz).
  EXPECT_NEAR(spectral_peak_hz(psd, 1.0, 499.0), 123.4, 0.05 * psd.resolution_hz + 0.02);
}

TEST(SpectralPeak, ExcludedLinesAreSkipped) {
  const double fs = 1000.0;
  auto x = testing::tone(fs, 100000, 50.0, 10.0);
  const auto mode = testing::tone(fs, 100000, 80.0, 1.0);
  for (std::size_t k = 0; k < x.size(); ++k) x[k] += mode[k];
  const auto psd = welch_psd(x, fs, 4096);
  const std::vector<double> lines{50.0};
  EXPECT_NEAR(spectral_peak_hz(psd, 1.0, 499.0, lines, 1.0), 80.0, 0.1);
}

TEST(ProminentPeak, IsNotFooledByTheSpectrumOfAStep) {
  // A large step (cam hold and release) has far more low-frequency power than a small resonance.
  const double fs = 1000.0;
  const std::size_t n = 20000;
  auto x = testing::tone(fs, n, 37.0, 0.01);
  for (std::size_t k = 0; k < n / 4; ++k) x[k] += 1.0;
  testing::add_white_noise(x, 1e-4, 5);
  const auto psd = welch_psd(x, fs, 4096);
  EXPECT_LT(spectral_peak_hz(psd, 0.5, 499.0), 5.0);  // the largest bin is the step's
  EXPECT_NEAR(prominent_peak_hz(psd, 0.5, 499.0), 37.0, 0.2);
}

}  // namespace
}  // namespace damprig::reduce
