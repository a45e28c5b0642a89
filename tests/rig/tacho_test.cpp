#include "damprig/rig/tacho.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "damprig/core/error.hpp"

namespace damprig::rig {
namespace {

// One 5 V pulse of 2 % duty per revolution at `speed` rev/s.
std::vector<double> pulse_train(double speed, double fs, double duration) {
  std::vector<double> x(static_cast<std::size_t>(fs * duration));
  for (std::size_t k = 0; k < x.size(); ++k) {
    const double rev = speed * static_cast<double>(k) / fs + 0.1;
    x[k] = (rev - std::floor(rev) < 0.02) ? 5.0 : 0.0;
  }
  return x;
}

TEST(Tacho, CleanPulseTrainGivesItsSpeed) {
  const auto x = pulse_train(3.7, 5000.0, 10.0);
  const TachoPulses p = tacho_pulses(x, 5000.0, "test");
  // Interpolated crossings: error below a sample over 37 revolutions, ~ 1e-5 relative.
  EXPECT_NEAR(rotation_speed_rev_s(p, 0.0, 10.0), 3.7, 1e-3);
  EXPECT_EQ(p.missing, 0);
  EXPECT_EQ(p.doubled, 0);
}

TEST(Tacho, MissingAndDoubledPulsesAreRepaired) {
  auto x = pulse_train(2.0, 5000.0, 10.0);
  // Drop the pulse near t = 5.0 s and add a glitch pulse near t = 7.2 s.
  for (std::size_t k = static_cast<std::size_t>(4.9 * 5000);
       k < static_cast<std::size_t>(5.3 * 5000);
       ++k)
    x[k] = 0.0;
  for (std::size_t k = static_cast<std::size_t>(7.2 * 5000);
       k < static_cast<std::size_t>(7.2 * 5000) + 20;
       ++k)
    x[k] = 5.0;
  const TachoPulses p = tacho_pulses(x, 5000.0, "test");
  EXPECT_EQ(p.missing, 1);
  EXPECT_EQ(p.doubled, 1);
  EXPECT_NEAR(rotation_speed_rev_s(p, 0.0, 10.0), 2.0, 1e-3);
}

// At standstill the tacho is a constant level, or noise about it: no pulses, speed 0 (noise
// crossings read as pulses would give hundreds of rev/s).
TEST(Tacho, FlatOrNoisyChannelIsAStandstill) {
  const std::vector<double> flat(10000, 0.01);
  const TachoPulses a = tacho_pulses(flat, 5000.0, "run.h5 (channel 'tacho')");
  EXPECT_TRUE(a.standstill);
  EXPECT_EQ(rotation_speed_rev_s(a, 0.0, 2.0), 0.0);
  std::vector<double> noisy(50000);
  std::uint64_t state = 7;
  for (double& v :
       noisy) {  // uniform noise of 0.02 V about 0.3 V, by a linear congruential generator
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    v = 0.3 + 0.02 * (static_cast<double>(state >> 11) / 9007199254740992.0 - 0.5);
  }
  const TachoPulses b = tacho_pulses(noisy, 5000.0, "run.h5 (channel 'tacho')");
  EXPECT_TRUE(b.standstill);
  EXPECT_EQ(rotation_speed_rev_s(b, 0.0, 10.0), 0.0);
  // The same noise on a pulse train is no standstill.
  auto train = pulse_train(3.0, 5000.0, 10.0);
  for (std::size_t k = 0; k < train.size(); ++k) train[k] += noisy[k] - 0.3;
  const TachoPulses c = tacho_pulses(train, 5000.0, "run.h5 (channel 'tacho')");
  EXPECT_FALSE(c.standstill);
  EXPECT_NEAR(rotation_speed_rev_s(c, 0.0, 10.0), 3.0, 1e-3);
}

TEST(Tacho, OnePulseIsAClearError) {
  auto x = pulse_train(0.15, 5000.0, 8.0);  // one pulse in 8 s
  try {
    tacho_pulses(x, 5000.0, "run.h5 (channel 'tacho')");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(
        std::string(e.what()).find("run.h5 (channel 'tacho'): the tacho channel has 1 pulse(s)"),
        std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace damprig::rig
