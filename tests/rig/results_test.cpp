// The results file (rig/results.hpp): what is written is read back, value for value, with the
// provenance added; Gamma/Gamma_R at rest (infinite) survives as infinite.
#include "damprig/rig/results.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "support/process.hpp"

namespace damprig::rig {
namespace {

TEST(Results, WriteThenReadGivesBackEveryDecayCurveAndZone) {
  RecordingReduction r;
  r.recording = "B-3mm_02.00rps.h5";
  r.sha256 = std::string(64, 'a');
  DecayResult d;
  d.recording = r.recording;
  d.index = 1;
  d.configuration = "B-3mm";
  d.container_id = "B";
  d.ball_diameter_m = 0.003;
  d.radius_m = 0.45;
  d.rotation_speed_rev_s = 2.0;
  d.gamma_r = 7.24;
  d.release_gamma = 11.5;
  d.analysis.natural_frequency_hz = 7.123456789012345;
  d.analysis.damping_ratio = 0.0123;
  d.analysis.initial_amplitude = 0.008;
  d.segment_start_s = 0.5;
  d.sample_rate_hz = 5000.0;
  d.tip_displacement_m = {0.008, 0.007, -0.006};
  d.curve.push_back({0.55, 0.0075, 7.1, 0.04, 1.5, 1.5 / 7.24, 0, 0.003, 0.0021});
  d.curve.push_back({0.69, 0.0060, 7.2, 0.02, 1.2, std::numeric_limits<double>::infinity(), 1});
  r.decays.push_back(d);
  DampingZones z;
  z.configuration = "B-3mm";
  z.transition_gamma_ratio = 1.3;
  z.high_zone_damping_ratio = 0.04;
  z.low_zone_limit_gamma_r = std::nan("");
  const auto path = damprig::testing::scratch_path("damprig_results_test", "results.h5");
  write_results(path, {r}, {z}, {{"command", std::string("test")}});
  const ResultsFile back = read_results(path);
  ASSERT_EQ(back.decays.size(), 1u);
  const DecayResult& b = back.decays[0];
  EXPECT_EQ(b.configuration, "B-3mm");
  EXPECT_EQ(b.analysis.natural_frequency_hz, d.analysis.natural_frequency_hz);  // bit for bit
  EXPECT_EQ(b.gamma_r, d.gamma_r);
  EXPECT_EQ(b.tip_displacement_m, d.tip_displacement_m);
  ASSERT_EQ(b.curve.size(), 2u);
  EXPECT_EQ(b.curve[0].damping_ratio, 0.04);
  EXPECT_EQ(b.curve[1].cycle, 1u);
  EXPECT_TRUE(std::isinf(b.curve[1].gamma_ratio));
  // The points' standard errors, and none where the cycle method gave none.
  EXPECT_EQ(b.curve[0].natural_frequency_std_error_hz, 0.003);
  EXPECT_EQ(b.curve[0].damping_ratio_std_error, 0.0021);
  EXPECT_TRUE(std::isnan(b.curve[1].damping_ratio_std_error));
  ASSERT_EQ(back.zones.size(), 1u);
  EXPECT_EQ(back.zones[0].transition_gamma_ratio, 1.3);
  EXPECT_TRUE(std::isnan(back.zones[0].low_zone_limit_gamma_r));
  EXPECT_EQ(std::get<std::string>(back.provenance.at("command")), "test");
  EXPECT_TRUE(back.provenance.count("version"));
}

}  // namespace
}  // namespace damprig::rig
