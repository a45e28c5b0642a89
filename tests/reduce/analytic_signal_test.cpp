#include "damprig/reduce/analytic_signal.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <thread>

#include "support/synthetic_signals.hpp"

namespace damprig::reduce {
namespace {

using Complex = std::complex<double>;
constexpr double kPi = std::numbers::pi;

// Naive O(N^2) analytic signal straight from the definition: DFT, one-sided weights, inverse DFT.
std::vector<Complex> naive_analytic_signal(const std::vector<double>& x) {
  const std::size_t n = x.size();
  std::vector<Complex> spectrum(n);
  for (std::size_t k = 0; k < n; ++k) {
    for (std::size_t j = 0; j < n; ++j) {
      spectrum[k] +=
          x[j] *
          std::polar(1.0, -2.0 * kPi * static_cast<double>(k * j % n) / static_cast<double>(n));
    }
  }
  for (std::size_t k = 0; k < n; ++k) {
    double h = 0.0;
    if (k == 0 || (n % 2 == 0 && k == n / 2)) {
      h = 1.0;
    } else if (k < (n + 1) / 2) {
      h = 2.0;
    }
    spectrum[k] *= h;
  }
  std::vector<Complex> out(n);
  for (std::size_t j = 0; j < n; ++j) {
    for (std::size_t k = 0; k < n; ++k) {
      out[j] +=
          spectrum[k] *
          std::polar(1.0, 2.0 * kPi * static_cast<double>(k * j % n) / static_cast<double>(n));
    }
    out[j] /= static_cast<double>(n);
  }
  return out;
}

std::vector<double> random_record(std::size_t n, unsigned seed) {
  std::mt19937 generator(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> x(n);
  for (double& v : x) v = normal(generator);
  return x;
}

TEST(AnalyticSignal, CosineGivesSineQuadrature) {
  // 7 whole cycles in 256 samples: the record is periodic, so H[cos] = sin holds to rounding.
  const std::size_t n = 256;
  const auto x = testing::tone(256.0, n, 7.0, 1.0);
  const auto z = analytic_signal(x);
  for (std::size_t k = 0; k < n; ++k) {
    EXPECT_NEAR(z[k].real(), x[k], 1e-12);
    EXPECT_NEAR(z[k].imag(), std::sin(2.0 * kPi * 7.0 * static_cast<double>(k) / 256.0), 1e-12);
  }
}

TEST(AnalyticSignal, UnitToneHasUnitAmplitude) {
  const auto x = testing::tone(1000.0, 1000, 50.0, 1.0, 0.3);
  const auto amplitude = instantaneous_amplitude(analytic_signal(x));
  for (double a : amplitude) EXPECT_NEAR(a, 1.0, 1e-12);
}

TEST(AnalyticSignal, PhaseOfCosineAndSineRampsLinearly) {
  // The cases of scipy's TestHilbert: over a periodic record the unwrapped phase of cos(w t) is w t
  // and that of sin(w t) is w t - pi/2.
  const std::size_t n = 500;
  const double fs = 500.0, f = 5.0;
  const auto cosine = testing::tone(fs, n, f, 1.0);
  const auto sine = testing::tone(fs, n, f, 1.0, -kPi / 2.0);
  const auto phase_cos = unwrapped_phase(analytic_signal(cosine));
  const auto phase_sin = unwrapped_phase(analytic_signal(sine));
  for (std::size_t k = 0; k < n; ++k) {
    const double expected = 2.0 * kPi * f * static_cast<double>(k) / fs;
    EXPECT_NEAR(phase_cos[k], expected, 1e-10);
    EXPECT_NEAR(phase_sin[k], expected - kPi / 2.0, 1e-10);
  }
}

TEST(AnalyticSignal, MatchesNaiveDftForOddEvenAndPrimeLengths) {
  for (std::size_t n : {1u, 2u, 3u, 15u, 16u, 17u, 97u, 128u, 251u, 360u}) {
    const auto x = random_record(n, static_cast<unsigned>(n));
    const auto fast = analytic_signal(x);
    const auto naive = naive_analytic_signal(x);
    ASSERT_EQ(fast.size(), n);
    for (std::size_t k = 0; k < n; ++k) {
      EXPECT_NEAR(fast[k].real(), naive[k].real(), 1e-10) << "N = " << n << ", k = " << k;
      EXPECT_NEAR(fast[k].imag(), naive[k].imag(), 1e-10) << "N = " << n << ", k = " << k;
    }
  }
}

TEST(AnalyticSignal, RealPartIsTheRecord) {
  const auto x = random_record(1001, 3);
  const auto z = analytic_signal(x);
  for (std::size_t k = 0; k < x.size(); ++k) EXPECT_NEAR(z[k].real(), x[k], 1e-12);
}

TEST(AnalyticSignal, ParsevalDoublesTheEnergyOfTheAcComponents) {
  // sum |z|^2 = 2 sum x^2 - (X_0^2 + X_{N/2}^2) / N, with X_0 = sum x and X_{N/2} = sum (-1)^j x_j.
  for (std::size_t n : {1000u, 1001u}) {
    const auto x = random_record(n, 11);
    const auto z = analytic_signal(x);
    double energy_x = 0.0, energy_z = 0.0, dc = 0.0, nyquist = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      energy_x += x[j] * x[j];
      energy_z += std::norm(z[j]);
      dc += x[j];
      nyquist += (j % 2 == 0 ? 1.0 : -1.0) * x[j];
    }
    double expected = 2.0 * energy_x - dc * dc / static_cast<double>(n);
    if (n % 2 == 0) expected -= nyquist * nyquist / static_cast<double>(n);
    EXPECT_NEAR(energy_z, expected, 1e-9 * expected) << "N = " << n;
  }
}

TEST(InstantaneousFrequency, ToneNearNyquistHasNoWrapAroundErrors) {
  // 0.45 fs: the phase advances by 0.9 pi per sample; a central arg(X_{k+1} conj X_{k-1}) would
  // wrap.
  const double fs = 1000.0;
  const auto x = testing::tone(fs, 2000, 450.0, 1.0);
  const auto f = instantaneous_frequency_hz(analytic_signal(x), fs);
  for (std::size_t k = 0; k < f.size(); ++k) EXPECT_NEAR(f[k], 450.0, 1e-8);
}

TEST(InstantaneousFrequency, LinearChirpFollowsItsSweep) {
  // x = cos(2 pi (f0 t + c t^2 / 2)): f(t) = f0 + c t, away from the ends (the chirp is not
  // periodic).
  const double fs = 2000.0, f0 = 50.0, c = 20.0;
  const std::size_t n = 8000;
  std::vector<double> x(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / fs;
    x[k] = std::cos(2.0 * kPi * (f0 * t + 0.5 * c * t * t));
  }
  const auto f = instantaneous_frequency_hz(analytic_signal(x), fs);
  for (std::size_t k = n / 10; k < 9 * n / 10; ++k) {
    EXPECT_NEAR(f[k], f0 + c * static_cast<double>(k) / fs, 0.05);
  }
}

TEST(AnalyticSignal, MirrorExtensionReducesEndErrorsOfADecay) {
  // A decaying tone is not periodic; its true envelope is e^{-sigma t}. Mirroring must shrink the
  // worst envelope error over the first and last cycles.
  const double fs = 1000.0, f = 20.0, sigma = 1.5;
  const std::size_t n = 2000;
  std::vector<double> x(n), truth(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / fs;
    truth[k] = std::exp(-sigma * t);
    x[k] = truth[k] * std::cos(2.0 * kPi * f * t);
  }
  const auto plain = instantaneous_amplitude(analytic_signal(x));
  const auto mirrored = instantaneous_amplitude(analytic_signal(x, {EndTreatment::kMirror, 0}));
  double worst_plain = 0.0, worst_mirror = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    if (k > 50 && k < n - 50) continue;
    worst_plain = std::max(worst_plain, std::abs(plain[k] - truth[k]) / truth[k]);
    worst_mirror = std::max(worst_mirror, std::abs(mirrored[k] - truth[k]) / truth[k]);
  }
  EXPECT_LT(worst_mirror, 0.5 * worst_plain);
  // Away from the ends both agree with the true envelope (Bedrosian: the envelope is slow).
  EXPECT_NEAR(mirrored[n / 2], truth[n / 2], 0.01 * truth[n / 2]);
}

TEST(AnalyticSignal, ConcurrentCallsGiveTheSerialResult) {
  // Lengths not planned before: both threads make their plans at the same time, through the cache.
  const auto a = random_record(4111, 1);
  const auto b = random_record(4127, 2);
  std::vector<Complex> parallel_a, parallel_b;
  std::thread first([&] {
    for (int i = 0; i < 20; ++i) parallel_a = analytic_signal(a);
  });
  std::thread second([&] {
    for (int i = 0; i < 20; ++i) parallel_b = analytic_signal(b);
  });
  first.join();
  second.join();
  EXPECT_EQ(parallel_a, analytic_signal(a));
  EXPECT_EQ(parallel_b, analytic_signal(b));
}

// Values at the limits of a double: a tone of amplitude 1e307 (the transform's sums overflowed and
// the amplitude and frequency were NaN) or 1e-200 (its squares underflow) has the amplitude and the
// frequency of the same tone at amplitude 1, scaled.
TEST(AnalyticSignal, TonesNearTheLimitsOfADoubleKeepTheirAmplitudeAndFrequency) {
  const double fs = 1000.0, f = 37.0;
  const auto unit = analytic_signal(testing::tone(fs, 4096, f, 1.0), {EndTreatment::kMirror, 0});
  const auto unit_amplitude = instantaneous_amplitude(unit);
  const auto unit_frequency = instantaneous_frequency_hz(unit, fs);
  for (double amplitude : {1e307, 1.7e308, 1e-200}) {
    const auto x = testing::tone(fs, 4096, f, amplitude);
    const auto z = analytic_signal(x, {EndTreatment::kMirror, 0});
    const auto a = instantaneous_amplitude(z);
    const auto freq = instantaneous_frequency_hz(z, fs);
    for (std::size_t k = 0; k < x.size(); ++k) {
      ASSERT_TRUE(std::isfinite(a[k]) && std::isfinite(freq[k])) << amplitude << " at " << k;
      EXPECT_NEAR(a[k] / amplitude, unit_amplitude[k], 1e-9) << amplitude << " at " << k;
      EXPECT_NEAR(freq[k], unit_frequency[k], 1e-6) << amplitude << " at " << k;
    }
  }
}

}  // namespace
}  // namespace damprig::reduce
