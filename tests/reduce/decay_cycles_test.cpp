#include "damprig/reduce/decay_cycles.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "damprig/reduce/free_decay.hpp"
#include "support/synthetic_signals.hpp"

namespace damprig::reduce {
namespace {

constexpr double kPi = std::numbers::pi;

// Closed form: x = e^{-zeta wn t}(cos wd t + zeta wn / wd sin wd t); every window must give zeta
// and f_n of the model, from the first cycle to the last.
TEST(LocalFitCycles, ViscousDecayGivesZetaAndFnInEveryCycleFromTheFirst) {
  const double fs = 2000.0, fn = 12.0, zeta = 0.02;
  const auto x = testing::sdof_release(fs, 6000, fn, zeta, 1.0);
  for (double window : {1.0, 2.0}) {
    const auto cycles = local_fit_cycles(x, fs, fn, {window, 0.0});
    ASSERT_GT(cycles.size(), 30u);
    EXPECT_EQ(cycles.front().cycle, 0u);
    // The first window starts at the release: its centre is half a window later.
    EXPECT_NEAR(cycles.front().time_s, 0.5 * window / fn, 0.01 / fn);
    for (const DecayCycle& c : cycles) {
      EXPECT_NEAR(c.damping_ratio, zeta, 1e-4 * zeta) << c.cycle;
      EXPECT_NEAR(c.natural_frequency_hz, fn, 1e-6 * fn) << c.cycle;
      // The envelope of the closed form at the window's centre.
      const double envelope =
          std::exp(-zeta * 2.0 * kPi * fn * c.time_s) / std::sqrt(1.0 - zeta * zeta);
      EXPECT_NEAR(c.amplitude, envelope, 1e-6) << c.cycle;
    }
  }
}

// A sinusoid of amplitude A in white noise sigma over N samples: the frequency's Cramer-Rao bound
// is sqrt(24 sigma^2 / (A^2 N (N^2 - 1))) rad per sample (Kay 1993, 3.14, SNR A^2 / 2 sigma^2). A
// window fit of a barely damped decay states about that, and its stated errors hold the truth as a
// normal error would.
TEST(LocalFitCycles, EachPointsStandardErrorsFollowTheNoiseAndHoldTheTruth) {
  const double fs = 2000.0, fn = 12.0, noise = 0.01;
  int points = 0, zeta_within_2 = 0, f_within_2 = 0, f_within_1 = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const double zeta = seed % 2 == 0 ? 1e-4 : 0.01;
    auto x = testing::sdof_release(fs, 4000, fn, zeta, 1.0);
    testing::add_white_noise(x, noise, seed);
    const auto cycles = local_fit_cycles(x, fs, fn, {2.0, 0.05, noise});
    ASSERT_GT(cycles.size(), 10u);
    for (const DecayCycle& c : cycles) {
      ASSERT_TRUE(std::isfinite(c.damping_ratio_std_error) && c.damping_ratio_std_error > 0.0);
      ASSERT_TRUE(std::isfinite(c.natural_frequency_std_error_hz));
      if (zeta < 1e-3) {
        const double n = std::round(2.0 * fs / fn);
        const double bound =
            fs / (2.0 * kPi) *
            std::sqrt(24.0 * noise * noise / (c.amplitude * c.amplitude * n * (n * n - 1.0)));
        EXPECT_GT(c.natural_frequency_std_error_hz, 0.95 * bound) << c.cycle;
        EXPECT_LT(c.natural_frequency_std_error_hz, 1.3 * bound) << c.cycle;
      }
      ++points;
      zeta_within_2 += std::abs(c.damping_ratio - zeta) <= 2.0 * c.damping_ratio_std_error;
      f_within_2 += std::abs(c.natural_frequency_hz - fn) <= 2.0 * c.natural_frequency_std_error_hz;
      f_within_1 += std::abs(c.natural_frequency_hz - fn) <= c.natural_frequency_std_error_hz;
    }
  }
  ASSERT_GT(points, 300);
  // 95.4 % and 68.3 % for a normal error; the binomial scatter over a few hundred points (the
  // windows overlap, so fewer independent ones) is a few per cent.
  EXPECT_NEAR(static_cast<double>(zeta_within_2) / points, 0.954, 0.04);
  EXPECT_NEAR(static_cast<double>(f_within_2) / points, 0.954, 0.04);
  EXPECT_NEAR(static_cast<double>(f_within_1) / points, 0.683, 0.08);
}

TEST(CrestCycles, ViscousDecayGivesZetaFromTheHalfCycleDecrement) {
  const double fs = 5000.0, fn = 10.0, zeta = 0.03;
  const auto x = testing::sdof_release(fs, 15000, fn, zeta, 1.0);
  const auto cycles = crest_cycles(x, fs, fn);
  ASSERT_GT(cycles.size(), 20u);
  for (const DecayCycle& c : cycles) {
    EXPECT_NEAR(c.damping_ratio, zeta, 0.01 * zeta) << c.cycle;
    EXPECT_NEAR(c.natural_frequency_hz, fn, 2e-3 * fn) << c.cycle;
    // The crests state no standard errors.
    EXPECT_TRUE(std::isnan(c.damping_ratio_std_error));
    EXPECT_TRUE(std::isnan(c.natural_frequency_std_error_hz));
  }
}

TEST(LocalFitCycles, AmplitudeBelowTheLimitEndsTheCurve) {
  const double fs = 2000.0, fn = 12.0, zeta = 0.02;
  const auto x = testing::sdof_release(fs, 6000, fn, zeta, 1.0);
  const auto cycles = local_fit_cycles(x, fs, fn, {1.0, 0.2});
  ASSERT_FALSE(cycles.empty());
  // ln(1 / 0.2) / (2 pi zeta) = 12.8 cycles until the envelope reaches 0.2.
  EXPECT_NEAR(static_cast<double>(cycles.size()), 12.0, 1.0);
  EXPECT_GT(cycles.back().amplitude, 0.2);
}

// A ring-down whose first cycle carries a strike's transient (a 330 Hz burst on a 439 Hz decay, at
// 10 kHz, over the first period): the first window fits the burst's frequency, far from the
// decay's, and is passed over; the curve then runs through the decay instead of ending at once.
TEST(LocalFitCycles, AStrikeTransientInTheFirstCycleIsPassedOver) {
  const double fs = 10000.0, fn = 439.0, zeta = 0.002;
  auto x = testing::sdof_release(fs, 20000, fn, zeta, 1.0);
  for (std::size_t k = 0; k < static_cast<std::size_t>(fs / fn); ++k) {
    const double t = static_cast<double>(k) / fs;
    x[k] += 20.0 * std::sin(2.0 * kPi * 330.0 * t) * std::exp(-t * 1000.0);
  }
  const auto cycles = local_fit_cycles(x, fs, fn, {2.0, 0.0});
  ASSERT_GT(cycles.size(), 100u);
  EXPECT_GE(cycles.front().cycle, 1u);
  for (const DecayCycle& c : cycles) EXPECT_NEAR(c.natural_frequency_hz, fn, 0.25 * fn) << c.cycle;
  EXPECT_NEAR(cycles[cycles.size() / 2].damping_ratio, zeta, 0.02 * zeta);
  EXPECT_NEAR(cycles[cycles.size() / 2].natural_frequency_hz, fn, 1e-3 * fn);
}

// A hold at x0, then a release from rest: x = x0 cos(wt) e^{..}. The release time is known exactly.
TEST(LocateRelease, ReleaseFromAHoldIsFoundWithinAHundredthOfAPeriod) {
  const double fs = 5000.0, fn = 20.0;
  std::vector<double> x(1234, 0.7);
  const auto decay = testing::sdof_release(fs, 4000, fn, 0.01, 0.7);
  x.insert(x.end(), decay.begin(), decay.end());
  testing::add_white_noise(x, 1e-4, 3);
  const std::size_t r = locate_release(x, fs, fn, 0.7, 0.014, 1000);
  EXPECT_NEAR(static_cast<double>(r), 1234.0, 0.01 * fs / fn);
}

// An impact from rest: x = A sin(wt) after the impact, so |x - hold| grows linearly.
TEST(LocateRelease, ImpactAfterAQuietStretchIsFoundWithinAHundredthOfAPeriod) {
  const double fs = 5000.0, fn = 20.0, w = 2.0 * kPi * fn;
  std::vector<double> x(2000, 0.0);
  for (int k = 0; k < 4000; ++k) x.push_back(0.5 * std::exp(-0.5 * k / fs) * std::sin(w * k / fs));
  testing::add_white_noise(x, 1e-4, 4);
  const std::size_t r = locate_release(x, fs, fn, 0.5, 0.01, 1500);
  EXPECT_NEAR(static_cast<double>(r), 2000.0, 0.01 * fs / fn);
}

TEST(LocateRelease, RecordThatStartsMovingAtOnceGivesItsFirstSample) {
  const double fs = 5000.0, fn = 20.0;
  const auto x = testing::tone(fs, 4000, fn, 1.0, 0.5 * kPi);  // a sine through zero at full speed
  EXPECT_EQ(locate_release(x, fs, fn, 1.0, 0.02, 0), 0u);
}

// The case: a high-damping zone over the first four or five cycles (zeta 0.04 -> 0.006
// through a transition, f_n lower by 3 % above it), released after a hold. The curve must begin at
// the first cycle after the release and follow the known zeta(A) and f_n(A) through the zone.
TEST(FreeDecayEdges, HighDampingZoneInTheFirstCyclesShowsInTheCurves) {
  for (double hold : {0.2, 0.0}) {
    auto setup = testing::high_damping_zone_setup();
    setup.hold_s = hold;
    setup.noise = 1e-3;
    const auto d = testing::known_decay(setup);
    const FreeDecayResult r = analyze_free_decay(d.x, d.sample_rate_hz);
    ASSERT_EQ(r.status, DecayStatus::kOk) << r.message;
    const double period = 1.0 / setup.frequency_hz;
    SCOPED_TRACE(hold);
    // The release within a tenth of a period (the requirement).
    EXPECT_NEAR(r.start_time_s, d.release_time_s, 0.1 * period);
    ASSERT_GT(r.per_cycle.size(), 20u);
    EXPECT_EQ(r.per_cycle.front().cycle, 0u);
    EXPECT_LT(r.per_cycle.front().time_s - d.release_time_s, 1.5 * period);
    // Through the zone, cycle by cycle, zeta within 5 % and f_n within 0.2 % of the truth at the
    // reported amplitude; the first points are in the high zone.
    EXPECT_GT(r.per_cycle[0].damping_ratio, 0.035);
    EXPECT_GT(r.per_cycle[1].damping_ratio, 0.03);
    for (std::size_t i = 0; i < 8; ++i) {
      const DecayCycle& c = r.per_cycle[i];
      EXPECT_NEAR(
          c.damping_ratio, d.damping_ratio(c.amplitude), 0.05 * d.damping_ratio(c.amplitude))
          << i;
      EXPECT_NEAR(
          c.natural_frequency_hz, d.natural_frequency_hz(c.amplitude), 0.002 * setup.frequency_hz)
          << i;
    }
    // The release amplitude is the hold displacement.
    EXPECT_NEAR(r.initial_amplitude, setup.x0, 0.01 * setup.x0);
  }
}

// Coulomb friction plus light viscous damping: zeta_eq(A) = zeta_v + 2 F / (pi k A) must hold to
// 10 % down to the last cycles before the mass sticks (the envelope falls by 4 F/k a cycle).
TEST(FreeDecayEdges, CoulombDecayFollowsTheEquivalentLawDownToTheLastCycles) {
  auto setup = testing::KnownDecaySetup{};
  setup.viscous_damping_ratio = [](double) { return 0.002; };
  setup.friction_over_stiffness = 4e-3;
  setup.noise = 2e-4;
  const auto d = testing::known_decay(setup);
  const FreeDecayResult r = analyze_free_decay(d.x, d.sample_rate_hz);
  ASSERT_TRUE(r.status == DecayStatus::kOk || r.status == DecayStatus::kFitNotConverged)
      << r.message;
  ASSERT_GT(r.per_cycle.size(), 15u);
  // The mass sticks within a cycle of A = 4 F/k. A two-period window centred there reaches the
  // stick and is no cycle before it; every point centred earlier must follow the law.
  const double per_cycle_loss = 4.0 * setup.friction_over_stiffness;
  std::size_t checked = 0;
  double last_checked = 1.0;
  for (const DecayCycle& c : r.per_cycle) {
    if (c.amplitude < per_cycle_loss * 1.5) continue;
    const double expected = d.damping_ratio(c.amplitude);
    EXPECT_NEAR(c.damping_ratio, expected, 0.10 * expected)
        << "cycle " << c.cycle << ", A = " << c.amplitude;
    EXPECT_NEAR(c.natural_frequency_hz, setup.frequency_hz, 0.01 * setup.frequency_hz) << c.cycle;
    last_checked = std::min(last_checked, c.amplitude);
    ++checked;
  }
  EXPECT_GT(checked, 15u);
  // The checked points reach the last three cycles before sticking, where zeta_eq is several times
  // its value at the release.
  EXPECT_LT(last_checked, 3.0 * per_cycle_loss);
  EXPECT_GT(d.damping_ratio(last_checked), 4.0 * d.damping_ratio(r.per_cycle.front().amplitude));
}

}  // namespace
}  // namespace damprig::reduce
