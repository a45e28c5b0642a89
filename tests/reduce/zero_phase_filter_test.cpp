#include "damprig/reduce/zero_phase_filter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "support/synthetic_signals.hpp"

namespace damprig::reduce {
namespace {

constexpr double kPi = std::numbers::pi;

// Closed-form squared magnitude of a bilinear-transform Butterworth low-pass of order n.
double butterworth_lowpass_power(double f, double fc, double fs, int n) {
  const double ratio = std::tan(kPi * f / fs) / std::tan(kPi * fc / fs);
  return 1.0 / (1.0 + std::pow(ratio, 2 * n));
}

// Amplitude and phase of the f-component of y over whole cycles in the middle of the record.
std::pair<double, double> tone_amplitude_phase(
    const std::vector<double>& y, double fs, double f, std::size_t from, std::size_t to) {
  double c = 0.0, s = 0.0;
  for (std::size_t k = from; k < to; ++k) {
    const double phase = 2.0 * kPi * f * static_cast<double>(k) / fs;
    c += y[k] * std::cos(phase);
    s += y[k] * std::sin(phase);
  }
  const double m = static_cast<double>(to - from);
  return {2.0 * std::hypot(c, s) / m, std::atan2(-s, c)};
}

TEST(ButterworthDesign, ResponseMatchesTheClosedForm) {
  const double fs = 1000.0, fc = 50.0;
  for (int order : {1, 2, 3, 4, 6}) {
    const auto sections = butterworth_lowpass(order, fc, fs);
    for (double f : {1.0, 20.0, 50.0, 80.0, 200.0, 450.0}) {
      const double power = std::norm(frequency_response(sections, f, fs));
      EXPECT_NEAR(power, butterworth_lowpass_power(f, fc, fs, order), 1e-10)
          << "order " << order << ", f = " << f;
    }
    const auto high = butterworth_highpass(order, fc, fs);
    for (double f : {1.0, 50.0, 200.0}) {
      const double power = std::norm(frequency_response(high, f, fs));
      // High-pass: the ratio inverted, 1 / (1 + (tan(pi fc/fs)/tan(pi f/fs))^{2n}).
      const double ratio = std::tan(kPi * fc / fs) / std::tan(kPi * f / fs);
      EXPECT_NEAR(power, 1.0 / (1.0 + std::pow(ratio, 2 * order)), 1e-10);
    }
  }
}

TEST(ZeroPhaseLowpass, MeasuredResponseIsTheSquaredMagnitudeWithZeroPhase) {
  const double fs = 1000.0, fc = 40.0;
  const std::size_t n = 10000;
  for (double f : {5.0, 30.0, 40.0, 55.0}) {
    const auto x = testing::tone(fs, n, f, 1.0, 0.7);
    const auto y = zero_phase_lowpass(x, fc, fs, 4);
    // Whole cycles of f in the middle half, clear of the ends.
    const std::size_t cycles =
        static_cast<std::size_t>(std::floor(0.5 * static_cast<double>(n) / fs * f));
    const std::size_t length =
        static_cast<std::size_t>(std::lround(static_cast<double>(cycles) * fs / f));
    const auto [amplitude, phase] = tone_amplitude_phase(y, fs, f, n / 4, n / 4 + length);
    EXPECT_NEAR(amplitude, butterworth_lowpass_power(f, fc, fs, 4), 2e-3) << "f = " << f;
    if (amplitude > 0.1) {
      EXPECT_NEAR(phase, 0.7, 2e-3) << "f = " << f;
    }
  }
}

TEST(ZeroPhaseLowpass, CutoffIsMinusSixDecibels) {
  const auto sections = butterworth_lowpass(4, 10.0, 500.0);
  EXPECT_NEAR(std::norm(frequency_response(sections, 10.0, 500.0)), 0.5, 1e-12);
}

TEST(ZeroPhaseLowpass, KeepsConstantsAndRampsExactlyWithoutLag) {
  // Zero phase and unit DC gain: a ramp passes unchanged (no delay), ends included, thanks to the
  // odd reflection and steady-state start.
  const std::size_t n = 3000;
  std::vector<double> ramp(n);
  for (std::size_t k = 0; k < n; ++k) ramp[k] = 2.0 + 0.01 * static_cast<double>(k);
  const auto y = zero_phase_lowpass(ramp, 5.0, 1000.0);
  for (std::size_t k = 0; k < n; ++k) EXPECT_NEAR(y[k], ramp[k], 1e-6);
}

TEST(ZeroPhaseBandpass, PassesTheBandAndStopsBothSides) {
  const double fs = 2000.0;
  const std::size_t n = 20000;
  auto x = testing::tone(fs, n, 100.0, 1.0);
  const auto low = testing::tone(fs, n, 10.0, 1.0);
  const auto high = testing::tone(fs, n, 600.0, 1.0);
  for (std::size_t k = 0; k < n; ++k) x[k] += low[k] + high[k];
  const auto y = zero_phase_bandpass(x, 50.0, 200.0, fs);
  const auto [passed, phase] = tone_amplitude_phase(y, fs, 100.0, n / 4, 3 * n / 4);
  const auto [leak_low, p1] = tone_amplitude_phase(y, fs, 10.0, n / 4, 3 * n / 4);
  const auto [leak_high, p2] = tone_amplitude_phase(y, fs, 600.0, n / 4, 3 * n / 4);
  (void)p1;
  (void)p2;
  // At 100 Hz both 4th-order edges contribute well under 1 % loss.
  EXPECT_NEAR(passed, 1.0, 0.01);
  EXPECT_NEAR(phase, 0.0, 1e-3);
  EXPECT_LT(leak_low, 1e-3);
  EXPECT_LT(leak_high, 1e-3);
}

TEST(ZeroPhaseLowpass, ComplexInputFiltersRealAndImaginaryPartsAlike) {
  const auto re = testing::tone(1000.0, 2000, 30.0, 1.0);
  const auto im = testing::tone(1000.0, 2000, 70.0, 0.5);
  std::vector<std::complex<double>> z(re.size());
  for (std::size_t k = 0; k < z.size(); ++k) z[k] = {re[k], im[k]};
  const auto filtered = zero_phase_lowpass(z, 50.0, 1000.0);
  const auto fre = zero_phase_lowpass(re, 50.0, 1000.0);
  const auto fim = zero_phase_lowpass(im, 50.0, 1000.0);
  for (std::size_t k = 0; k < z.size(); ++k) {
    EXPECT_NEAR(filtered[k].real(), fre[k], 1e-12);
    EXPECT_NEAR(filtered[k].imag(), fim[k], 1e-12);
  }
}

TEST(ButterworthDesign, RejectsACutoffAboveNyquist) {
  EXPECT_THROW(butterworth_lowpass(4, 600.0, 1000.0), std::logic_error);
}

}  // namespace
}  // namespace damprig::reduce
