#include "damprig/reduce/free_decay.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "support/synthetic_signals.hpp"

namespace damprig::reduce {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kFs = 2000.0;

void expect_all_estimators_within(const FreeDecayResult& r,
                                  double fn,
                                  double zeta,
                                  double tolerance) {
  ASSERT_EQ(r.status, DecayStatus::kOk) << r.message;
  EXPECT_LT(testing::relative_error(r.damping_ratio, zeta), tolerance)
      << "least squares " << r.damping_ratio;
  EXPECT_LT(testing::relative_error(r.damping_ratio_logdec, zeta), tolerance)
      << "log dec " << r.damping_ratio_logdec;
  EXPECT_LT(testing::relative_error(r.damping_ratio_freevib, zeta), tolerance)
      << "FREEVIB " << r.damping_ratio_freevib;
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
  ASSERT_TRUE(r.status == DecayStatus::kOk || r.status == DecayStatus::kFitNotConverged)
      << r.message;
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
  const auto accel = [&](double x, double v) {
    return -2.0 * zeta * wn * v - wn * wn * (x + kappa * x * x * x);
  };
  const auto x = testing::integrate_oscillator(kFs, 60000, a0, 0.0, accel, 8);
  const FreeDecayResult r = analyze_free_decay(x, kFs);
  ASSERT_TRUE(r.status == DecayStatus::kOk || r.status == DecayStatus::kFitNotConverged)
      << r.message;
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

  // A search band that is empty, and a mode that sits on a rotation order, say so.
  const auto decay = testing::sdof_release(kFs, 20000, 15.0, 0.01, 1.0);
  FreeDecayOptions above;
  above.min_frequency_hz = 2000.0;  // beyond 0.45 fs = 900 Hz
  const FreeDecayResult empty = analyze_free_decay(decay, kFs, 0.0, above);
  EXPECT_EQ(empty.status, DecayStatus::kNoDecayFound);
  EXPECT_NE(empty.message.find("the search band from 2000 Hz to 900 Hz is empty"),
            std::string::npos)
      << empty.message;
  FreeDecayOptions beyond;
  beyond.min_frequency_hz = 1200.0;  // both edges given, above the Nyquist frequency of 1000 Hz
  beyond.max_frequency_hz = 1800.0;
  const FreeDecayResult nyquist = analyze_free_decay(decay, kFs, 0.0, beyond);
  EXPECT_EQ(nyquist.status, DecayStatus::kNoDecayFound);
  EXPECT_NE(
      nyquist.message.find("from 1200 Hz to 1800 Hz lies above the Nyquist frequency (1000 Hz"),
      std::string::npos)
      << nyquist.message;
  FreeDecayOptions on_order;
  on_order.rotation_speed_rev_s = 7.5;  // orders at 7.5 and 15 Hz: the mode is the second
  const FreeDecayResult removed = analyze_free_decay(decay, kFs, 0.0, on_order);
  EXPECT_EQ(removed.status, DecayStatus::kNoDecayFound);
  EXPECT_NE(removed.message.find("once the rotation orders at 7.5, 15 Hz were removed"),
            std::string::npos)
      << removed.message;
}

// A machine running steadily (a bearing's vibration: a resonance excited by random forcing, its
// amplitude wandering but never decaying) has a spectral peak and an envelope that rises and falls,
// and a growing oscillation fits a negative damping: neither is a free decay.
TEST(FreeDecay, SteadyRandomVibrationAndAGrowingOscillationAreNoDecay) {
  // White noise through a lightly damped 1 kHz resonance (zeta 0.005) sampled at 12 kHz, an SDOF
  // driven by the noise (semi-implicit Euler at 20 substeps a sample): a narrow-band steady
  // vibration like a bearing's at its housing resonance.
  const double fs = 12000.0;
  std::vector<double> forcing(60000, 0.0);
  testing::add_white_noise(forcing, 1.0, 11);
  const double w = 2.0 * std::numbers::pi * 1000.0, zeta = 0.005, dt = 1.0 / fs / 20.0;
  std::vector<double> x(forcing.size(), 0.0);
  double y = 0.0, v = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    for (int s = 0; s < 20; ++s) {
      v += (forcing[k] - 2.0 * zeta * w * v - w * w * y) * dt;
      y += v * dt;
    }
    x[k] = y;
  }
  const FreeDecayResult steady = analyze_free_decay(x, fs);
  EXPECT_EQ(steady.status, DecayStatus::kNoDecayFound)
      << to_string(steady.status) << ": " << steady.message;
  // A 15 Hz oscillation growing at zeta = -0.005 after a release.
  const auto growing = testing::sdof_release(kFs, 20000, 15.0, -0.005, 1.0);
  const FreeDecayResult up = analyze_free_decay(growing, kFs);
  EXPECT_NE(up.status, DecayStatus::kOk) << up.message;
  EXPECT_NE(up.status, DecayStatus::kFitNotConverged) << up.message;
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

// A record's unit must not change its damping: the same noisy decay in units that make its
// amplitude 1e-300, 1e-9 (metres of a nanometre decay), 1, 1e9 or 1e300 gives zeta to 2 % by all
// three estimators, and amplitudes in the record's unit. (Before the analysis worked at unit
// scale, 1e-9 gave zeta 1.2 % off and 1e+-200 no decay at all.)
TEST(FreeDecay, TheRecordsUnitChangesNoEstimate) {
  auto x = testing::sdof_release(kFs, 20000, 15.0, 0.02, 1.0);
  testing::add_white_noise(x, 1e-3, 4);
  const FreeDecayResult reference = analyze_free_decay(x, kFs);
  ASSERT_EQ(reference.status, DecayStatus::kOk) << reference.message;
  for (double unit : {1e-300, 1e-9, 1.0, 1e9, 1e300}) {
    SCOPED_TRACE(unit);
    std::vector<double> scaled = x;
    for (double& v : scaled) v *= unit;
    const FreeDecayResult r = analyze_free_decay(scaled, kFs);
    expect_all_estimators_within(r, 15.0, 0.02, 0.02);
    EXPECT_NEAR(r.initial_amplitude / unit,
                reference.initial_amplitude,
                1e-6 * reference.initial_amplitude);
    EXPECT_NEAR(
        r.fit.initial_amplitude / unit, 1.0, 0.02);  // the decay starts at x0 = 1 before scaling
    ASSERT_FALSE(r.per_cycle.empty());
    EXPECT_NEAR(r.per_cycle.front().amplitude / unit,
                reference.per_cycle.front().amplitude,
                1e-6 * reference.per_cycle.front().amplitude);
  }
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
    a[k] = -w1 * w1 * std::exp(-0.01 * w1 * t) * std::cos(w1 * t) -
           w2 * w2 * 0.1 * std::exp(-0.002 * w2 * t) * std::cos(w2 * t);
  }
  testing::add_white_noise(a, 1.0, 9);
  FreeDecayOptions options;
  options.quantity = SignalQuantity::kAcceleration;
  EXPECT_NEAR(analyze_free_decay(a, fs, 0.0, options).dominant_frequency_hz, f1, 0.05);
  options.quantity = SignalQuantity::kDisplacement;
  EXPECT_NEAR(analyze_free_decay(a, fs, 0.0, options).dominant_frequency_hz, f2, 0.05);
}

// The same two modes: a search band that stops below the second (20 Hz) still has FREEVIB's
// higher-mode low-pass remove it, so the band changes none of the mode's estimates.
TEST(FreeDecay, ASearchBandBelowAHigherModeKeepsFreevibOnTheMode) {
  const double fs = 2048.0, f1 = 8.0, f2 = 50.0, zeta1 = 0.01;
  std::vector<double> a(static_cast<std::size_t>(10.0 * fs));
  for (std::size_t k = 0; k < a.size(); ++k) {
    const double t = static_cast<double>(k) / fs;
    const double w1 = 2.0 * kPi * f1, w2 = 2.0 * kPi * f2;
    a[k] = -w1 * w1 * std::exp(-zeta1 * w1 * t) * std::cos(w1 * t) -
           w2 * w2 * 0.1 * std::exp(-0.002 * w2 * t) * std::cos(w2 * t);
  }
  testing::add_white_noise(a, 1.0, 9);
  FreeDecayOptions options;
  options.quantity = SignalQuantity::kAcceleration;
  for (double max_hz : {0.0, 20.0}) {
    SCOPED_TRACE(max_hz);
    options.max_frequency_hz = max_hz;
    const FreeDecayResult r = analyze_free_decay(a, fs, 0.0, options);
    ASSERT_EQ(r.status, DecayStatus::kOk) << r.message;
    EXPECT_LT(testing::relative_error(r.damping_ratio_freevib, zeta1), 0.05)
        << "FREEVIB " << r.damping_ratio_freevib;
    EXPECT_LT(testing::relative_error(r.natural_frequency_hz_freevib, f1), 2e-3);
  }
}

// A struck ring-down: a lightly damped 440 Hz mode (zeta 2e-4) and, for its first few dozen
// cycles, a strongly damped 100 Hz motion of five times its amplitude (the strike's transient, as
// in a hammer-struck rod). The transient is a lower mode, not the decay: the per-cycle curves
// follow the 440 Hz decay from its first cycles to its end, and the crests give its damping to 2 %.
TEST(FreeDecay, AStrikesLowerTransientLeavesTheCurvesAndCrestsOnTheMode) {
  const double fs = 10000.0, f0 = 440.0, zeta = 2e-4, quiet_s = 0.2;
  std::vector<double> x(static_cast<std::size_t>(6.0 * fs), 0.0);
  for (std::size_t k = 0; k < x.size(); ++k) {
    const double t = static_cast<double>(k) / fs - quiet_s;
    if (t < 0.0) continue;
    const double w0 = 2.0 * kPi * f0, w1 = 2.0 * kPi * 100.0;
    x[k] = 0.02 * std::exp(-zeta * w0 * t) * std::sin(w0 * std::sqrt(1 - zeta * zeta) * t) +
           0.1 * std::exp(-0.05 * w1 * t) * std::sin(w1 * t);
  }
  testing::add_white_noise(x, 2e-5, 23);
  const FreeDecayResult r = analyze_free_decay(x, fs);
  ASSERT_EQ(r.status, DecayStatus::kOk) << r.message;
  EXPECT_LT(testing::relative_error(r.damping_ratio, zeta), 0.02);
  EXPECT_LT(testing::relative_error(r.damping_ratio_logdec, zeta), 0.02)
      << "log decrement " << r.damping_ratio_logdec;
  // The curves: from within 0.1 s of the strike to most of the record's 2500 cycles; the first
  // five windows still hold what is left of the transient and the filter's start-up (1.2 % here),
  // those after it the mode's frequency to 0.2 % where the noise is below a hundredth of the
  // amplitude.
  ASSERT_GT(r.per_cycle.size(), 2000u);
  EXPECT_LT(r.per_cycle.front().time_s, quiet_s + 0.1);
  for (const DecayCycle& c : r.per_cycle) {
    if (c.amplitude < 100 * 2e-5) continue;
    EXPECT_LT(testing::relative_error(c.natural_frequency_hz, f0), c.cycle <= 5 ? 0.02 : 2e-3)
        << "at " << c.time_s;
  }
}

// The standard errors are those of the noise: over 40 linear decays in independent white noise
// (zeta 0.01, 15 Hz, amplitude 1, noise 0.05), the least-squares and log-decrement estimates lie
// within 1.96 of their standard errors of the truth in 95 % of the records (at least 34 of 40:
// the binomial 1st percentile), and no record warns of a disagreement.
TEST(FreeDecay, TheStandardErrorsOfLinearDecaysCoverTheTruth) {
  const double zeta = 0.01;
  int ls_inside = 0, logdec_inside = 0, warned = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    auto x = testing::sdof_release(kFs, 20000, 15.0, zeta, 1.0);
    testing::add_white_noise(x, 0.05, seed);
    const FreeDecayResult r = analyze_free_decay(x, kFs);
    ASSERT_EQ(r.status, DecayStatus::kOk) << r.message;
    ASSERT_GT(r.damping_ratio_std_error, 0.0);
    ASSERT_GT(r.damping_ratio_logdec_std_error, 0.0);
    ASSERT_GT(r.damping_ratio_freevib_std_error, 0.0);
    ls_inside += std::abs(r.damping_ratio - zeta) < 1.96 * r.damping_ratio_std_error;
    logdec_inside +=
        std::abs(r.damping_ratio_logdec - zeta) < 1.96 * r.damping_ratio_logdec_std_error;
    warned += !r.warnings.empty();
  }
  EXPECT_GE(ls_inside, 34);
  EXPECT_GE(logdec_inside, 34);
  EXPECT_EQ(warned, 0);
}

// Two close modes (15 and 15.6 Hz, the second at 40 % of the first's amplitude) beat: the crests,
// the envelope's A^2-weighted mean and the least squares of one damped sinusoid each take another
// share of the beat for damping, and the result names the estimators that disagree.
TEST(FreeDecay, EstimatorsThatDisagreeOnABeatingDecayAreNamed) {
  auto x = testing::sdof_release(kFs, 20000, 15.0, 0.01, 1.0);
  const auto second = testing::sdof_release(kFs, 20000, 15.6, 0.01, 0.4);
  for (std::size_t k = 0; k < x.size(); ++k) x[k] += second[k];
  testing::add_white_noise(x, 1e-3, 5);
  const FreeDecayResult r = analyze_free_decay(x, kFs);
  ASSERT_TRUE(r.status == DecayStatus::kOk || r.status == DecayStatus::kFitNotConverged)
      << r.message;
  ASSERT_FALSE(r.warnings.empty())
      << "least squares " << r.damping_ratio << " +- " << r.damping_ratio_std_error
      << ", log decrement " << r.damping_ratio_logdec << " +- " << r.damping_ratio_logdec_std_error
      << ", FREEVIB " << r.damping_ratio_freevib << " +- " << r.damping_ratio_freevib_std_error;
  EXPECT_NE(r.warnings.front().find("combined standard errors"), std::string::npos);
  EXPECT_GT(r.estimator_spread, 0.1);
}

// The steps of analyze_free_decay, each on a record of known shape.

// The band is [f0/2, 3 f0/2] of order-4 Butterworth passes run forward and backward: at f0 its gain
// is the closed form |H|^2 = 1/(1 + (t(f0)/t(3f0/2))^8) x 1/(1 + (t(f0/2)/t(f0))^8), t(f) = tan(pi
// f/fs) (zero_phase_filter.hpp), 0.959 here: the band and the envelope of a tone are the tone times
// it.
TEST(FreeDecaySteps, BandEnvelopeOfAToneIsItsAmplitudeTimesTheBandsGain) {
  const double f0 = 20.0;
  const auto x = testing::tone(kFs, 8000, f0, 0.3);
  const BandEnvelope b = band_envelope(x, kFs, f0);
  const auto t = [](double f) { return std::tan(kPi * f / kFs); };
  const double gain =
      1.0 / (1.0 + std::pow(t(f0) / t(1.5 * f0), 8)) / (1.0 + std::pow(t(0.5 * f0) / t(f0), 8));
  for (std::size_t k = 1000; k < 7000; ++k) {
    // The Hilbert envelope of a tone that is not periodic in the record ripples by ~0.1 %.
    EXPECT_NEAR(b.envelope[k], 0.3 * gain, 1e-3 * 0.3) << k;
    EXPECT_NEAR(b.band[k], x[k] * gain, 1e-4) << k;
  }
}

TEST(FreeDecaySteps, DecayEndIsTheFirstSampleBelowTheThreshold) {
  std::vector<double> envelope(100);
  for (std::size_t k = 0; k < envelope.size(); ++k)
    envelope[k] = std::exp(-0.05 * static_cast<double>(k));
  // e^{-0.05 k} < 0.1 from k = 47 (0.0954) on; from = 50 gives 50; a threshold never reached, the
  // last.
  EXPECT_EQ(decay_end(envelope, 0, 0.1), 47u);
  EXPECT_EQ(decay_end(envelope, 50, 0.1), 50u);
  EXPECT_EQ(decay_end(envelope, 0, 1e-9), 99u);
}

// A hold at 1, released from rest at sample 3000, with rotation lines (1 and 2 rev/s, 5 % and 2 %
// of the amplitude) over the whole record: the coarse start lies within a period after the
// release, release_start finds it to a hundredth of a period.
TEST(FreeDecaySteps, CoarseStartThenReleaseStartWithRotationLinesInTheHold) {
  const double fs = 5000.0, fn = 20.0, zeta = 0.02;
  std::vector<double> x(3000, 1.0);
  const auto decay = testing::sdof_release(fs, 17000, fn, zeta, 1.0);
  x.insert(x.end(), decay.begin(), decay.end());
  for (std::size_t k = 0; k < x.size(); ++k) {
    const double t = static_cast<double>(k) / fs;
    x[k] += 0.05 * std::cos(2.0 * kPi * 1.0 * t + 0.4) + 0.02 * std::cos(2.0 * kPi * 2.0 * t + 1.1);
  }
  testing::add_white_noise(x, 1e-4, 8);
  const BandEnvelope b = band_envelope(x, fs, fn);
  const auto peak = static_cast<std::size_t>(
      std::max_element(b.envelope.begin() + 500, b.envelope.end() - 500) - b.envelope.begin());
  const std::size_t coarse = coarse_decay_start(b.band, fs, fn, peak);
  const double period = fs / fn;
  EXPECT_GE(static_cast<double>(coarse), 3000.0 - 0.1 * period);
  EXPECT_LE(static_cast<double>(coarse), 3000.0 + 1.0 * period);
  const double lines[] = {1.0, 2.0};
  const std::size_t release =
      release_start(x, fs, fn, lines, coarse, x.size() - 1, b.envelope, 1.0, 1e-4);
  EXPECT_NEAR(static_cast<double>(release), 3000.0, 0.01 * period);
}

// The extension of an exact viscous decay by its own fit continues the closed form both ways.
TEST(FreeDecaySteps, ExtensionByTheFittedModelContinuesTheClosedForm) {
  const double fn = 12.0, zeta = 0.03;
  const auto x = testing::sdof_release(kFs, 4000, fn, zeta, 1.0);
  const ViscousDecayFit fit = fit_viscous_decay(x, kFs, {zeta * 2.0 * kPi * fn, fn});
  const std::size_t extension = 300;
  const auto extended = extend_by_models(x, kFs, fit, fit, extension);
  ASSERT_EQ(extended.size(), x.size() + 2 * extension);
  const double wn = 2.0 * kPi * fn, wd = wn * std::sqrt(1.0 - zeta * zeta), sigma = zeta * wn;
  for (std::size_t k = 0; k < extended.size(); ++k) {
    const double t = (static_cast<double>(k) - static_cast<double>(extension)) / kFs;
    const double closed = std::exp(-sigma * t) * (std::cos(wd * t) + sigma / wd * std::sin(wd * t));
    EXPECT_NEAR(extended[k], closed, 1e-6) << k;
  }
}

}  // namespace
}  // namespace damprig::reduce
