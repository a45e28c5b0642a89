// Segmentation of recordings into free decays (rig/segmentation.hpp), against the virtual rig's
// release times and hand-made records.
#include "damprig/rig/segmentation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "damprig/rig/virtual_rig.hpp"
#include "support/synthetic_signals.hpp"

namespace damprig::rig {
namespace {

double truth(const Recording& r, const std::string& key) {
  return std::get<double>(r.truth.at(key));
}

const VirtualCampaign::Run& run_of(const VirtualCampaign& c, const std::string& name) {
  for (const auto& r : c.runs) {
    if (r.file.find(name) != std::string::npos) return r;
  }
  throw std::logic_error("no run " + name);
}

TEST(Segmentation, FindsEachReleaseOfAVirtualRecording) {
  const auto c = sample_campaign(3);
  const auto& run = run_of(c, "B-4mm_01.40");
  const Recording rec = synthesize_recording(c.beam, run.pd, run.test);
  const auto segments = segment_decays(rec.channel("strain").samples, rec.sample_rate_hz);
  std::vector<DecaySegment> accepted;
  for (const auto& s : segments) {
    if (s.accepted) accepted.push_back(s);
  }
  ASSERT_EQ(accepted.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    const double release = truth(rec, "first_release_s") + i * truth(rec, "release_interval_s");
    // The zero-phase band-pass spreads the release backwards by ~1/f_low, and the segment starts a
    // period before the threshold: within 0.5 s before the release (the decay analysis then finds
    // the release itself).
    const double first =
        static_cast<double>(accepted[static_cast<std::size_t>(i)].first) / rec.sample_rate_hz;
    EXPECT_GT(first, release - 0.5);
    EXPECT_LT(first, release + 0.05);
  }
}

// A rig that never moves: noise only, no decay to segment.
TEST(Segmentation, NoiseOnlyRecordHasNoDecay) {
  std::vector<double> x(20000, 0.0);
  testing::add_white_noise(x, 1e-4, 2);
  std::size_t accepted = 0;
  for (const auto& s : segment_decays(x, 5000.0, {10.0, 8.0, 8.0})) accepted += s.accepted ? 1 : 0;
  EXPECT_EQ(accepted, 0u);
}

// A record that never vibrates, at zero or at a constant offset (a bridge that never left zero,
// seen through the calibration's offset), holds no decay at all: before, the band-pass's rounding
// noise against a floor of zero made one, marked as vibrating at the start.
TEST(Segmentation, AConstantRecordHasNoDecay) {
  for (double level : {0.0, -2e-4, 1e300}) {
    SCOPED_TRACE(level);
    const std::vector<double> x(40000, level);
    EXPECT_TRUE(segment_decays(x, 5000.0, {10.0, 8.0, 8.0}).empty());
    EXPECT_TRUE(segment_decays(x, 5000.0).empty());
  }
}

// A record that begins inside a decay (its release before the first sample) holds a partial decay:
// rejected with that reason; one that is cut by the record's end is analysed and marked truncated.
TEST(Segmentation, DecaysCutByTheRecordsEdgesAreMarked) {
  const double fs = 5000.0, f = 10.0;
  std::vector<double> x(30000, 0.0);
  for (std::size_t k = 0; k < x.size(); ++k) {
    const double t = static_cast<double>(k) / fs;
    if (t < 1.5)
      x[k] = std::exp(-0.5 * (t + 0.5)) *
             std::cos(2.0 * std::numbers::pi * f * t);  // running at t = 0
    if (t >= 3.0)
      x[k] = std::exp(-0.2 * (t - 3.0)) * std::cos(2.0 * std::numbers::pi * f * (t - 3.0));
  }
  testing::add_white_noise(x, 1e-4, 3);
  const auto segments = segment_decays(x, fs, {f, 8.0, 8.0});
  ASSERT_EQ(segments.size(), 2u);
  EXPECT_FALSE(segments[0].accepted);
  EXPECT_NE(segments[0].reason.find("partial: vibrating when the recording starts"),
            std::string::npos);
  EXPECT_TRUE(segments[1].accepted);
  EXPECT_NE(segments[1].reason.find("truncated"), std::string::npos);
  EXPECT_EQ(segments[1].last, x.size() - 1);
}

// A cam that catches the decay three periods before the record's end and brings the tip back to the
// hold (a cosine ramp, as the rig's cam does) swings the raw record as much as vibration would, but
// does not oscillate: the decay ends before the catch, and is not taken for one cut by the end.
TEST(Segmentation, ACatchNearTheRecordsEndIsNotTakenForATruncatedDecay) {
  const double fs = 5000.0, f = 7.2, zeta = 0.003, x0 = 0.012;
  const double release_s = 0.5, catch_s = 4.5, ramp_s = 0.15, end_s = 4.9;
  const double w = 2.0 * std::numbers::pi * f;
  const double wd = w * std::sqrt(1.0 - zeta * zeta);
  const auto n = static_cast<std::size_t>(end_s * fs);
  std::vector<double> x(n, x0);
  double caught_at = x0;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / fs;
    if (t >= release_s && t < catch_s) {
      const double s = t - release_s;
      x[k] = x0 * std::exp(-zeta * w * s) * (std::cos(wd * s) + zeta * w / wd * std::sin(wd * s));
      caught_at = x[k];
    } else if (t >= catch_s) {
      const double r = std::min(1.0, (t - catch_s) / ramp_s);
      x[k] = caught_at + (x0 - caught_at) * 0.5 * (1.0 - std::cos(std::numbers::pi * r));
    }
  }
  testing::add_white_noise(x, 1e-6, 5);
  const auto segments = segment_decays(x, fs, {f, 8.0, 8.0});
  ASSERT_EQ(segments.size(), 1u);
  EXPECT_TRUE(segments[0].accepted);
  EXPECT_EQ(segments[0].reason.find("truncated"), std::string::npos) << segments[0].reason;
  EXPECT_LT(static_cast<double>(segments[0].last) / fs, catch_s);
}

}  // namespace
}  // namespace damprig::rig
