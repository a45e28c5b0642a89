#include "damprig/reduce/free_decay.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "support/synthetic_signals.hpp"

namespace damprig::reduce {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kFs = 2000.0;

void expect_all_estimators_within(const FreeDecayResult& r, double fn, double zeta, double tolerance) {
  ASSERT_EQ(r.status, DecayStatus::kOk) << r.message;
  EXPECT_LT(testing::relative_error(r.damping_ratio, zeta), tolerance) << "least squares " << r.damping_ratio;
  EXPECT_LT(testing::relative_error(r.damping_ratio_logdec, zeta), tolerance) << "log dec " << r.damping_ratio_logdec;
  EXPECT_LT(testing::relative_error(r.damping_ratio_freevib, zeta), tolerance) << "FREEVIB " << r.damping_ratio_freevib;
  EXPECT_LT(testing::relative_error(r.natural_frequency_hz, fn), 1e-3);
  EXPECT_LT(testing::relative_error(r.natural_frequency_hz_logdec, fn), 1e-3);
  EXPECT_LT(testing::relative_error(r.natural_frequency_hz_freevib, fn), 1e-3);
}

// The target: a linear SDOF with noise, zeta recovered to 2 % by all three estimators.
TEST(FreeDecay, LinearSdofWithNoiseGivesZetaToTwoPercentByAllEstimators) {
  for (double zeta : {0.01, 0.05}) {
    auto x = testing::sdof_release(kFs, 40000, 15.0, zeta, 1.0);
    testing::add_white_noise(x, 2e-3, 17);
    const FreeDecayResult r = analyze_free_decay(x, kFs);
    SCOPED_TRACE(zeta);
    expect_all_estimators_within(r, 15.0, zeta, 0.02);
    EXPECT_LT(r.start_time_s, 1.5 / 15.0);
    EXPECT_GT(r.cycles, 10u);
  }
}

TEST(FreeDecay, CoulombFrictionDampingFollowsTwoFOverPiKA) {
  // x'' + w^2 x + (F/m) sign(x') = 0: the envelope drops by 4 F/k per cycle and the equivalent
  // viscous damping is zeta_eq(A) = 2 F / (pi k A) (equations.md). tanh smooths the sign.
  const double f = 10.0, w = 2.0 * kPi * f, friction_over_k = 2e-6;
  const auto accel = [&](double x, double v) {
    return -w * w * x - w * w * friction_over_k * std::tanh(v / 1e-6);
  };
  auto x = testing::integrate_oscillator(kFs, 30000, 1e-3, 0.0, accel, 16);
  testing::add_white_noise(x, 1e-7, 3);
  const FreeDecayResult r = analyze_free_decay(x, kFs);
  ASSERT_TRUE(r.status == DecayStatus::kOk || r.status == DecayStatus::kFitNotConverged) << r.message;
  std::size_t checked = 0;
  for (const DecayCycle& c : r.per_cycle) {
    if (c.amplitude < 2e-4 || c.amplitude > 9e-4) continue;
    const double expected = 2.0 * friction_over_k / (kPi * c.amplitude);
    EXPECT_NEAR(c.damping_ratio, expected, 0.05 * expected) << "A = " << c.amplitude;
    EXPECT_NEAR(c.natural_frequency_hz, f, 0.005 * f);
    ++checked;
  }
  EXPECT_GT(checked, 50u);
}

TEST(FreeDecay, HardeningDuffingBackboneFollowsHarmonicBalance) {
  // x'' + 2 zeta wn x' + wn^2 (x + kappa x^3) = 0: f(A) = f_n sqrt(1 + 3/4 kappa A^2). With
  // kappa A0^2 = 0.2 the harmonic-balance backbone is within 0.04 % of the exact (elliptic) one.
  const double fn = 12.0, wn = 2.0 * kPi * fn, zeta = 0.005, a0 = 1e-3, kappa = 0.2 / (a0 * a0);
  const auto accel = [&](double x, double v) { return -2.0 * zeta * wn * v - wn * wn * (x + kappa * x * x * x); };
  const auto x = testing::integrate_oscillator(kFs, 60000, a0, 0.0, accel, 8);
  const FreeDecayResult r = analyze_free_decay(x, kFs);
  ASSERT_TRUE(r.status == DecayStatus::kOk || r.status == DecayStatus::kFitNotConverged) << r.message;
  // The first cycles after the release carry the ringing of the low-pass filters over the joint
  // between the model extension and the record (the model is linear, the record is not): within 2 %
  // for the first five cycles kept, 0.5 % after.
  std::size_t checked = 0;
  for (std::size_t i = 0; i < r.per_cycle.size(); ++i) {
    const DecayCycle& c = r.per_cycle[i];
    if (c.amplitude < 2e-5) continue;
    const double expected = fn * std::sqrt(1.0 + 0.75 * kappa * c.amplitude * c.amplitude);
    const double tolerance = i < 5 ? 0.02 : 0.005;
    EXPECT_NEAR(c.natural_frequency_hz, expected, tolerance * expected) << "A = " << c.amplitude;
    ++checked;
  }
  EXPECT_GT(checked, 100u);
  // The damping stays the linear one: the cubic spring is conservative.
  EXPECT_NEAR(r.damping_ratio_freevib, zeta, 0.1 * zeta);
}

TEST(FreeDecay, RotationLinesAreRemovedBeforeTheAnalysis) {
  // Once- and twice-per-revolution lines at 6 and 12 Hz beside a 15 Hz mode.
  const double omega_rev_s = 6.0, zeta = 0.02;
  const std::size_t n = 30000;
  auto x = testing::sdof_release(kFs, n, 15.0, zeta, 1.0);
  const auto once = testing::tone(kFs, n, omega_rev_s, 0.03, 0.4);
  const auto twice = testing::tone(kFs, n, 2.0 * omega_rev_s, 0.015, 2.0);
  for (std::size_t k = 0; k < n; ++k) x[k] += once[k] + twice[k] + 0.1;
  testing::add_white_noise(x, 1e-3, 9);
  FreeDecayOptions options;
  options.rotation_speed_rev_s = omega_rev_s;
  const FreeDecayResult r = analyze_free_decay(x, kFs, 0.0, options);
  expect_all_estimators_within(r, 15.0, zeta, 0.02);
  ASSERT_EQ(r.line_frequency_hz.size(), 2u);
}

TEST(FreeDecay, DecayAfterACamHoldStartsAtTheRelease) {
  // Held at x0 for 1.5 s (the cam), then released.
  const double release_s = 1.5, zeta = 0.02;
  const std::size_t hold = static_cast<std::size_t>(release_s * kFs);
  const auto decay = testing::sdof_release(kFs, 30000, 15.0, zeta, 1.0);
  std::vector<double> x(hold, 1.0);
  x.insert(x.end(), decay.begin(), decay.end());
  testing::add_white_noise(x, 1e-3, 21);
  const FreeDecayResult r = analyze_free_decay(x, kFs, 10.0);
  expect_all_estimators_within(r, 15.0, zeta, 0.02);
  EXPECT_GE(r.start_time_s, 10.0 + release_s - 0.5 / 15.0);
  EXPECT_LE(r.start_time_s, 10.0 + release_s + 1.5 / 15.0);
}

TEST(FreeDecay, DecayAfterAQuietStretchAndAnImpactStartsAtTheFirstCrest) {
  // Noise only for 1 s, then an impulse response x = A e^{-sigma t} sin(wd t).
  const double zeta = 0.01, fn = 20.0, wn = 2.0 * kPi * fn, wd = wn * std::sqrt(1 - zeta * zeta);
  std::vector<double> x(2000, 0.0);
  for (std::size_t k = 0; k < 40000; ++k) {
    const double t = static_cast<double>(k) / kFs;
    x.push_back(std::exp(-zeta * wn * t) * std::sin(wd * t));
  }
  testing::add_white_noise(x, 1e-3, 5);
  const FreeDecayResult r = analyze_free_decay(x, kFs);
  expect_all_estimators_within(r, fn, zeta, 0.02);
  EXPECT_GE(r.start_time_s, 1.0);
  EXPECT_LE(r.start_time_s, 1.0 + 1.5 / fn);
}

TEST(FreeDecay, ReportsOutcomesAsStatuses) {
  const std::vector<double> short_record(10, 0.0);
  EXPECT_EQ(analyze_free_decay(short_record, kFs).status, DecayStatus::kTooShort);

  std::vector<double> noise(20000, 0.0);
  testing::add_white_noise(noise, 1.0, 1);
  EXPECT_EQ(analyze_free_decay(noise, kFs).status, DecayStatus::kNoDecayFound);

  const auto stationary = testing::tone(kFs, 20000, 15.0, 1.0);
  EXPECT_EQ(analyze_free_decay(stationary, kFs).status, DecayStatus::kNoDecayFound);

  // Lightly damped but cut short: four cycles of a 15 Hz decay, then the record ends.
  auto heavy = testing::sdof_release(kFs, 560, 15.0, 0.01, 1.0);
  testing::add_white_noise(heavy, 1e-3, 2);
  EXPECT_EQ(analyze_free_decay(heavy, kFs).status, DecayStatus::kTooFewCycles);
}

TEST(FreeDecay, SameInputGivesIdenticalResults) {
  auto x = testing::sdof_release(kFs, 20000, 15.0, 0.02, 1.0);
  testing::add_white_noise(x, 1e-3, 4);
  const FreeDecayResult a = analyze_free_decay(x, kFs);
  const FreeDecayResult b = analyze_free_decay(x, kFs);
  EXPECT_EQ(a.damping_ratio, b.damping_ratio);
  EXPECT_EQ(a.damping_ratio_freevib, b.damping_ratio_freevib);
  EXPECT_EQ(a.per_cycle.size(), b.per_cycle.size());
}

// Two modes, 8 Hz and 50 Hz, the second with a tenth of the first's displacement: in acceleration
// it has 3.9 times the amplitude (15 times the power). The analysed mode is the dominant one of the
// displacement: 8 Hz when the record is declared an acceleration, 50 Hz when it is taken as a
// displacement (what it then is: a record whose 50 Hz mode dominates).
TEST(FreeDecay, AnalysedModeIsTheDominantOneOfTheDisplacement) {
  const double fs = 2048.0, f1 = 8.0, f2 = 50.0;
  std::vector<double> a(static_cast<std::size_t>(10.0 * fs));
  for (std::size_t k = 0; k < a.size(); ++k) {
    const double t = static_cast<double>(k) / fs;
    const double w1 = 2.0 * kPi * f1, w2 = 2.0 * kPi * f2;
    a[k] = -w1 * w1 * std::exp(-0.01 * w1 * t) * std::cos(w1 * t) - w2 * w2 * 0.1 * std::exp(-0.002 * w2 * t) * std::cos(w2 * t);
  }
  testing::add_white_noise(a, 1.0, 9);
  FreeDecayOptions options;
  options.quantity = SignalQuantity::kAcceleration;
  EXPECT_NEAR(analyze_free_decay(a, fs, 0.0, options).dominant_frequency_hz, f1, 0.05);
  options.quantity = SignalQuantity::kDisplacement;
  EXPECT_NEAR(analyze_free_decay(a, fs, 0.0, options).dominant_frequency_hz, f2, 0.05);
}

}  // namespace
}  // namespace damprig::reduce
