// A DEM run as a recording (dem_recording/run_recording.hpp), against the run it came from: every
// channel sample for sample, the release time, the metadata the reduction reads; the cam's
// lead-in repeats each channel's first sample for its length and moves the release by it, exactly.
#include "damprig/dem_recording/run_recording.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace damprig::dem_recording {
namespace {

// A run made up by hand: 11 samples at 1 kHz of a tip moving from 2 mm, released at sample 3.
dem::DemRunResult made_up_run() {
  dem::DemRunResult r;
  r.sample_rate_hz = 1000.0;
  for (int k = 0; k <= 10; ++k) {
    r.tip_displacement_m.push_back(k < 3 ? 2e-3 : 2e-3 * std::cos(0.5 * (k - 3)));
    r.kinetic_energy_j.push_back(1e-6 * k);
    r.granular_temperature_j.push_back(0.0);
    r.energy.emplace_back();
  }
  r.release_index = 3;
  r.release_time_s = 3e-3;
  r.record_start_time_s = 0.25;
  r.steps = 1234;
  r.time_step_s = 1e-6;
  return r;
}

dem::DemCase made_up_case() {
  dem::DemCase c;
  c.count = 3;
  c.ball_diameter_m = 0.003;
  c.container_id = "T";
  c.radius_m = 0.3;
  c.rotation_speed_rev_s = 1.5;
  c.energy_books = false;
  return c;
}

TEST(RunRecording, ChannelsAndMetadataAreTheRunsOwn) {
  const dem::DemRunResult run = made_up_run();
  const rig::Recording rec =
      run_recording(made_up_case(), run, {"damprig test", "1", "abc", "sha", "", ""});
  EXPECT_EQ(rec.sample_rate_hz, 1000.0);
  EXPECT_EQ(rec.channel("tip_displacement").samples, run.tip_displacement_m);
  EXPECT_EQ(rec.channel("tip_displacement").unit, "m");
  // A constant speed channel at the case's speed, as long as the tip's.
  const auto& speed = rec.channel("speed").samples;
  ASSERT_EQ(speed.size(), run.tip_displacement_m.size());
  for (double s : speed) EXPECT_EQ(s, 1.5);
  // Without the energy books there is no dissipation channel.
  EXPECT_FALSE(rec.has_channel("dissipated_energy"));
  EXPECT_EQ(rec.number("dem_release_time_s"), 3e-3);
  EXPECT_EQ(rec.number("radius_m"), 0.3);
  EXPECT_EQ(rec.number("ball_diameter_m"), 0.003);
  EXPECT_EQ(rec.text("container_id"), "T");
  EXPECT_EQ(rec.text("dem_energy_books"), "off");
}

TEST(RunRecording, TheLeadInHoldsEachChannelsFirstSampleAndMovesTheRelease) {
  const dem::DemRunResult run = made_up_run();
  const rig::Recording rec = run_recording(made_up_case(), run, {});
  const rig::Recording held = with_lead_in(rec, 0.0055);  // 5.5 samples: rounded to 6
  const std::size_t lead = 6;
  for (const auto& c : rec.channels) {
    const auto& h = held.channel(c.name).samples;
    ASSERT_EQ(h.size(), c.samples.size() + lead) << c.name;
    for (std::size_t k = 0; k < lead; ++k) EXPECT_EQ(h[k], c.samples.front()) << c.name << " " << k;
    for (std::size_t k = 0; k < c.samples.size(); ++k)
      EXPECT_EQ(h[lead + k], c.samples[k]) << c.name;
  }
  EXPECT_DOUBLE_EQ(held.number("dem_release_time_s"), 3e-3 + 6e-3);
  EXPECT_DOUBLE_EQ(held.number("dem_lead_in_s"), 6e-3);
  EXPECT_TRUE(held.arrays.empty());  // the energy series do not cover the lead-in
  // No lead-in is the recording itself.
  const rig::Recording none = with_lead_in(rec, 0.0);
  EXPECT_EQ(none.channel("tip_displacement").samples, rec.channel("tip_displacement").samples);
  EXPECT_EQ(none.number("dem_release_time_s"), rec.number("dem_release_time_s"));
}

}  // namespace
}  // namespace damprig::dem_recording
