#include "damprig/reduce/freevib.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace damprig::reduce {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Freevib, ExponentialEnvelopeGivesSigmaAndTheUndampedFrequency) {
  // A = A0 e^{-sigma t}, omega = omega_d: h = sigma, omega0^2 = omega_d^2 + sigma^2 (equations.md).
  const double fs = 2000.0, fd = 12.0, sigma = 3.0;
  const std::size_t n = 8000;
  std::vector<double> amplitude(n), frequency(n, fd);
  for (std::size_t k = 0; k < n; ++k)
    amplitude[k] = 0.5 * std::exp(-sigma * static_cast<double>(k) / fs);
  const FreevibCurves c = freevib(amplitude, frequency, fs);
  const double wd = 2.0 * kPi * fd;
  const double w0 = std::sqrt(wd * wd + sigma * sigma);
  for (std::size_t k = 100; k + 100 < n; ++k) {
    EXPECT_NEAR(c.damping_1_s[k], sigma, 1e-6) << k;
    EXPECT_NEAR(c.natural_frequency_hz[k], w0 / (2.0 * kPi), 1e-6) << k;
    EXPECT_NEAR(c.damping_ratio[k], sigma / w0, 1e-8) << k;
  }
}

TEST(Freevib, ConstantAmplitudeWithDriftingFrequencyHasOnlyTheFrequencyTerm) {
  // A constant, omega = a + b t: h = -omega'/(2 omega) = -b / (2 omega), omega0 = omega.
  const double fs = 2000.0, a = 2.0 * kPi * 20.0, b = 2.0;
  const std::size_t n = 6000;
  std::vector<double> amplitude(n, 1.0), frequency(n);
  for (std::size_t k = 0; k < n; ++k)
    frequency[k] = (a + b * static_cast<double>(k) / fs) / (2.0 * kPi);
  const FreevibCurves c = freevib(amplitude, frequency, fs);
  for (std::size_t k = 200; k + 200 < n; ++k) {
    const double omega = a + b * static_cast<double>(k) / fs;
    EXPECT_NEAR(c.damping_1_s[k], -b / (2.0 * omega), 1e-6) << k;
    EXPECT_NEAR(c.natural_frequency_hz[k], omega / (2.0 * kPi), 1e-6) << k;
  }
}

}  // namespace
}  // namespace damprig::reduce
