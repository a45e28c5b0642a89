#include "damprig/rig/tacho.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "damprig/reduce/error.hpp"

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
  for (std::size_t k = static_cast<std::size_t>(4.9 * 5000); k < static_cast<std::size_t>(5.3 * 5000); ++k) x[k] = 0.0;
  for (std::size_t k = static_cast<std::size_t>(7.2 * 5000); k < static_cast<std::size_t>(7.2 * 5000) + 20; ++k) x[k] = 5.0;
  const TachoPulses p = tacho_pulses(x, 5000.0, "test");
  EXPECT_EQ(p.missing, 1);
  EXPECT_EQ(p.doubled, 1);
  EXPECT_NEAR(rotation_speed_rev_s(p, 0.0, 10.0), 2.0, 1e-3);
}

TEST(Tacho, NoPulsesIsAClearError) {
  const std::vector<double> flat(10000, 0.01);
  try {
    tacho_pulses(flat, 5000.0, "run.h5 (channel 'tacho')");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("run.h5 (channel 'tacho'): the tacho channel has no pulses"), std::string::npos);
  }
}

}  // namespace
}  // namespace damprig::rig
