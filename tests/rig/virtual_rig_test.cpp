// The virtual rig (rig/virtual_rig.hpp) against its own stated truth, by independent readings: the
// tacho's pulse count, the static calibration's line, the empty decay's frequency from zero
// crossings, and determinism; its instruments on a given tip displacement.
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
  const auto rb =
      synthesize_recording(b.beam, run_of(b, "B-2mm_02.00").pd, run_of(b, "B-2mm_02.00").test);
  EXPECT_EQ(ra.channel("strain").samples, rb.channel("strain").samples);
  const auto rc =
      synthesize_recording(c.beam, run_of(c, "B-2mm_02.00").pd, run_of(c, "B-2mm_02.00").test);
  EXPECT_NE(ra.channel("strain").samples, rc.channel("strain").samples);
}

TEST(VirtualRig, TachoCountsOnePulsePerRevolution) {
  const auto c = sample_campaign(1);
  const auto& run = run_of(c, "B-empty_02.00");
  const auto rec = synthesize_recording(c.beam, run.pd, run.test);
  const auto& tacho = rec.channel("tacho").samples;
  int rising = 0;
  for (std::size_t k = 1; k < tacho.size(); ++k)
    rising += (tacho[k - 1] < 2.5 && tacho[k] >= 2.5) ? 1 : 0;
  const double revolutions =
      run.test.rotation_speed_rev_s * static_cast<double>(tacho.size()) / rec.sample_rate_hz;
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

// A given tip displacement through the instruments: without noise and lines the bridge reads
// (ratio x + sag) / K + V0 sample by sample (the beam model's ratio and sag at the speed, checked
// in beam_model_test); the noise has the stated deviation; the tacho pulses once per revolution.
TEST(VirtualRig, InstrumentsReadAGivenTipDisplacementThroughTheBridge) {
  const auto c = sample_campaign(1);
  VirtualTest test;
  test.rotation_speed_rev_s = 1.5;
  test.once_per_rev_m = 0.0;
  test.twice_per_rev_m = 0.0;
  test.strain_noise_v = 0.0;
  std::vector<double> tip(20000);
  for (std::size_t k = 0; k < tip.size(); ++k)
    tip[k] = 3e-3 * std::sin(0.01 * static_cast<double>(k));
  const auto channels = instrument_tip_displacement(c.beam, tip, test);
  ASSERT_EQ(channels.size(), 2u);
  ASSERT_EQ(channels[0].name, "strain");
  ASSERT_EQ(channels[0].unit, "V");
  const BeamState state = BeamModel(c.beam).at(1.5);
  for (std::size_t k = 0; k < tip.size(); k += 97) {
    const double expected = (state.strain_to_tip_ratio * tip[k] + state.static_tip_offset_m) /
                                test.calibration_gain_m_per_v +
                            test.bridge_offset_v;
    EXPECT_NEAR(channels[0].samples[k], expected, 1e-12);
  }
  int rising = 0;
  const auto& tacho = channels[1].samples;
  for (std::size_t k = 1; k < tacho.size(); ++k)
    rising += (tacho[k - 1] < 2.5 && tacho[k] >= 2.5) ? 1 : 0;
  EXPECT_NEAR(rising, 1.5 * static_cast<double>(tip.size()) / test.sample_rate_hz, 1.0);

  test.rotation_speed_rev_s = 0.0;
  test.strain_noise_v = 1e-3;
  const auto noisy = instrument_tip_displacement(c.beam, std::vector<double>(20000, 0.0), test);
  ASSERT_EQ(noisy.size(), 1u);  // no tacho at rest
  double mean = 0.0, square = 0.0;
  for (double v : noisy[0].samples) mean += v;
  mean /= 20000.0;
  for (double v : noisy[0].samples) square += (v - mean) * (v - mean);
  EXPECT_NEAR(std::sqrt(square / 19999.0), 1e-3, 0.03e-3);  // 20000 samples: relative scatter 0.5 %
}

}  // namespace
}  // namespace damprig::rig
