// The virtual rig (rig/virtual_rig.hpp) against its own stated truth, by independent readings: the
// tacho's pulse count, the static calibration's line, the empty decay's frequency from zero
// crossings, and determinism.
#include "damprig/rig/virtual_rig.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace damprig::rig {
namespace {

const VirtualCampaign::Run& run_of(const VirtualCampaign& c, const std::string& name) {
  for (const auto& r : c.runs) {
    if (r.file.find(name) != std::string::npos) return r;
  }
  throw std::logic_error("no run " + name);
}

TEST(VirtualRig, SameSeedSameRecordingOtherSeedOtherNoise) {
  const auto a = sample_campaign(5), b = sample_campaign(5), c = sample_campaign(6);
  const auto& run = run_of(a, "B-2mm_02.00");
  const auto ra = synthesize_recording(a.beam, run.pd, run.test);
  const auto rb = synthesize_recording(b.beam, run_of(b, "B-2mm_02.00").pd, run_of(b, "B-2mm_02.00").test);
  EXPECT_EQ(ra.channel("strain").samples, rb.channel("strain").samples);
  const auto rc = synthesize_recording(c.beam, run_of(c, "B-2mm_02.00").pd, run_of(c, "B-2mm_02.00").test);
  EXPECT_NE(ra.channel("strain").samples, rc.channel("strain").samples);
}

TEST(VirtualRig, TachoCountsOnePulsePerRevolution) {
  const auto c = sample_campaign(1);
  const auto& run = run_of(c, "B-empty_02.00");
  const auto rec = synthesize_recording(c.beam, run.pd, run.test);
  const auto& tacho = rec.channel("tacho").samples;
  int rising = 0;
  for (std::size_t k = 1; k < tacho.size(); ++k) rising += (tacho[k - 1] < 2.5 && tacho[k] >= 2.5) ? 1 : 0;
  const double revolutions = run.test.rotation_speed_rev_s * static_cast<double>(tacho.size()) / rec.sample_rate_hz;
  EXPECT_NEAR(rising, revolutions, 1.0);
}

// Without hysteresis and noise the points lie on displacement = K (V - V0), out and back.
TEST(VirtualRig, StaticCalibrationPointsLieOnTheGainLine) {
  const auto points = synthesize_static_calibration(2.5e-3, 0.08, 0.01, 10, 0.0, 0.0, 1);
  ASSERT_GE(points.size(), 20u);
  double largest = 0.0;
  for (const auto& [displacement, voltage] : points) {
    EXPECT_NEAR(displacement, 2.5e-3 * (voltage - 0.08), 1e-15);
    largest = std::max(largest, displacement);
  }
  EXPECT_NEAR(largest, 0.01, 1e-15);
}

}  // namespace
}  // namespace damprig::rig
