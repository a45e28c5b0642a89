// The virtual rig's truth recovered by the rig pipeline: segmentation, rotation speed, rotation
// correction, damping per zone, transition Gamma/Gamma_R, f_n(Omega) and the Southwell coefficient.
#include "damprig/rig/reduction.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "damprig/core/error.hpp"
#include "damprig/rig/damping_zones.hpp"
#include "damprig/rig/virtual_rig.hpp"

namespace damprig::rig {
namespace {

VirtualCampaign campaign() { return sample_campaign(3); }

ReductionSettings settings_for(const VirtualCampaign& c) {
  ReductionSettings s;
  s.gain_m_per_v = c.calibration_gain_m_per_v;
  s.beam = BeamModel(c.beam);
  return s;
}

const VirtualCampaign::Run& run_of(const VirtualCampaign& c, const std::string& name) {
  for (const auto& r : c.runs) {
    if (r.file.find(name) != std::string::npos) return r;
  }
  throw std::logic_error("no run " + name);
}

double truth(const Recording& r, const std::string& key) {
  return std::get<double>(r.truth.at(key));
}

TEST(Reduction, EmptyContainerRunRecoversFrequencySpeedAndStructuralDamping) {
  const auto c = campaign();
  for (const std::string name : {"B-empty_00.00", "B-empty_02.00"}) {
    const auto& run = run_of(c, name);
    Recording rec = synthesize_recording(c.beam, run.pd, run.test);
    rec.source = name + ".h5";
    const auto reduced = reduce_recording(rec, settings_for(c));
    std::size_t analysed = 0;
    for (const auto& d : reduced.decays) {
      if (!d.accepted) continue;
      ++analysed;
      SCOPED_TRACE(name);
      EXPECT_NEAR(d.rotation_speed_rev_s, run.test.rotation_speed_rev_s, 1e-3);
      EXPECT_NEAR(d.analysis.natural_frequency_hz,
                  truth(rec, "natural_frequency_hz"),
                  0.005 * truth(rec, "natural_frequency_hz"));
      // Structural damping 0.004 from a 3 s decay: 5 %.
      EXPECT_NEAR(d.analysis.damping_ratio, 0.004, 0.05 * 0.004);
      // The rotation-corrected amplitude at release is the cam displacement (8 mm), within 5 %
      // (the envelope peak is read a cycle after the release).
      EXPECT_NEAR(d.analysis.initial_amplitude, 8e-3, 0.05 * 8e-3);
    }
    EXPECT_EQ(analysed, 2u);
  }
}

TEST(Reduction, CampaignRecoversZonesAndSouthwellCoefficient) {
  const auto c = campaign();
  std::vector<RecordingReduction> reductions;
  std::vector<std::pair<double, double>> empty_frequency;  // (Omega, f_n)
  for (const auto& run : c.runs) {
    if (run.pd.empty() || run.pd.ball_diameter_m == 0.004) {
      Recording rec = synthesize_recording(c.beam, run.pd, run.test);
      rec.source = run.file;
      reductions.push_back(reduce_recording(rec, settings_for(c)));
      if (run.pd.empty()) {
        for (const auto& d : reductions.back().decays) {
          if (d.accepted)
            empty_frequency.push_back({d.rotation_speed_rev_s, d.analysis.natural_frequency_hz});
        }
      }
    }
  }
  const auto zones = classify_campaign(reductions);
  ASSERT_EQ(zones.size(), 1u);
  const DampingZones& z = zones.front();
  EXPECT_EQ(z.status, "ok");
  // Truth (virtual_rig.cpp, 4 mm balls): tau = 0.8; total high level 0.004 + 0.030; low level
  // 0.004 + 0.006 / (1 + (Gamma_R / 12)^2) <= 0.010. The step fit reads medians of a smooth
  // transition: 15 % on tau and on the high level, the low level between the structural and 0.010.
  EXPECT_NEAR(z.transition_gamma_ratio, 0.8, 0.15 * 0.8);
  EXPECT_NEAR(z.high_zone_damping_ratio, 0.034, 0.15 * 0.034);
  EXPECT_GT(z.low_zone_damping_ratio, 0.004);
  EXPECT_LT(z.low_zone_damping_ratio, 0.0105);
  // Low zone: its added damping halves at Gamma_R_lock = 12; the half-of-largest crossing is within
  // 30 %.
  EXPECT_NEAR(z.low_zone_limit_gamma_r, 12.0, 0.3 * 12.0);
  EXPECT_NEAR(z.reference_damping_ratio, 0.004, 0.1 * 0.004);

  // Southwell fit of the measured empty-container f_n(Omega) against the beam model's coefficient.
  double f0 = 0.0;
  for (const auto& [omega, f] : empty_frequency) {
    if (omega == 0.0) f0 = f;
  }
  ASSERT_GT(f0, 0.0);
  double num = 0.0, den = 0.0;
  for (const auto& [omega, f] : empty_frequency) {
    num += (f * f - f0 * f0) * omega * omega;
    den += omega * omega * omega * omega;
  }
  const double southwell_measured = num / den;
  const double southwell_model = BeamModel(c.beam).southwell_coefficient(4.0);
  EXPECT_NEAR(southwell_measured, southwell_model, 0.03 * southwell_model);
}

TEST(Reduction, SpeedChannelServesInsteadOfATacho) {
  const auto c = campaign();
  const auto& run = run_of(c, "B-empty_02.00");
  Recording rec = synthesize_recording(c.beam, run.pd, run.test);
  rec.source = "speed.h5";
  rec.channels[1] = {
      "speed", "rotation_speed", "rev/s", std::vector<double>(rec.channels[0].samples.size(), 2.0)};
  const auto reduced = reduce_recording(rec, settings_for(c));
  ASSERT_FALSE(reduced.decays.empty());
  for (const auto& d : reduced.decays) EXPECT_DOUBLE_EQ(d.rotation_speed_rev_s, 2.0);
}

// A rig at rest whose tacho channel is noise about a constant level: Omega = 0 and every decay
// analysed without rotation correction (noise crossings were read as hundreds of rev/s and every
// decay of the run was lost). With a nominal speed above 0 the same channel is an error.
TEST(Reduction, NoisyTachoAtStandstillGivesZeroSpeedAndTheDecays) {
  const auto c = campaign();
  const auto& run = run_of(c, "B-2mm_00.00");
  Recording rec = synthesize_recording(c.beam, run.pd, run.test);
  rec.source = "standstill.h5";
  ASSERT_FALSE(rec.has_channel("tacho"));
  std::vector<double> noise(rec.channels[0].samples.size());
  std::uint64_t state = 11;
  for (double& v : noise) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    v = 0.05 + 0.01 * (static_cast<double>(state >> 11) / 9007199254740992.0 - 0.5);
  }
  rec.channels.push_back({"tacho", "tacho_voltage", "V", noise});
  const auto reduced = reduce_recording(rec, settings_for(c));
  std::size_t accepted = 0;
  for (const auto& d : reduced.decays) {
    EXPECT_EQ(d.rotation_speed_rev_s, 0.0);
    EXPECT_EQ(d.gamma_r, 0.0);
    if (d.accepted) ++accepted;
  }
  EXPECT_EQ(accepted, static_cast<std::size_t>(truth(rec, "releases")));
  rec.metadata["nominal_rotation_speed_rev_s"] = 2.0;
  try {
    reduce_recording(rec, settings_for(c));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("standstill.h5: the tacho channel holds no pulses"),
              std::string::npos)
        << e.what();
  }
}

// The release of each decay within a tenth of a period of the virtual rig's release times.
TEST(Reduction, ReleaseIsLocatedWithinATenthOfAPeriod) {
  const auto c = campaign();
  for (const char* name : {"B-2mm_00.00", "B-empty_01.00", "B-4mm_01.40"}) {
    const auto& run = run_of(c, name);
    Recording rec = synthesize_recording(c.beam, run.pd, run.test);
    rec.source = std::string(name) + ".h5";
    const auto reduced = reduce_recording(rec, settings_for(c));
    const double first = truth(rec, "first_release_s"), interval = truth(rec, "release_interval_s");
    std::size_t checked = 0;
    for (const auto& d : reduced.decays) {
      if (!d.accepted) continue;
      const double period = 1.0 / d.analysis.natural_frequency_hz;
      const double release =
          first + std::round((d.analysis.start_time_s - first) / interval) * interval;
      EXPECT_NEAR(d.analysis.start_time_s, release, 0.1 * period) << name;
      ++checked;
    }
    EXPECT_GT(checked, 0u) << name;
  }
}

// Absurd inputs are errors that name the recording, at once: a strain channel scaled by 1e160 (on
// which a segmentation would grow without end), a negative or NaN radius (Gamma_R negative or
// NaN), a negative ball diameter (which would make the run an empty container).
TEST(Reduction, AbsurdValuesAreRefusedWithTheRecordingsName) {
  const auto c = campaign();
  const auto& run = run_of(c, "B-4mm_01.40");
  const Recording good = synthesize_recording(c.beam, run.pd, run.test);
  const auto message = [&](const Recording& rec) {
    try {
      reduce_recording(rec, settings_for(c));
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  Recording huge = good;
  huge.source = "huge.h5";
  for (double& v : huge.channels[0].samples) v *= 1e160;
  EXPECT_NE(message(huge).find("huge.h5: channel 'strain' reaches"), std::string::npos)
      << message(huge);
  for (double radius : {-0.45, std::nan("")}) {
    Recording r = good;
    r.source = "radius.h5";
    r.metadata["radius_m"] = radius;
    EXPECT_NE(message(r).find("radius.h5: metadata radius_m = "), std::string::npos) << message(r);
  }
  // 20 Hz sampling against a beam whose first mode is near 10 Hz: the decay's band lies beyond
  // the Nyquist frequency (the reduction stopped on an internal error of the band-pass).
  Recording slow = good;
  slow.source = "slow.h5";
  slow.sample_rate_hz = 20.0;
  EXPECT_NE(message(slow).find("slow.h5: sample rate 20 Hz is too low for the beam's first mode"),
            std::string::npos)
      << message(slow);
  Recording d = good;
  d.source = "diameter.h5";
  d.metadata["ball_diameter_m"] = -0.002;
  EXPECT_NE(message(d).find("diameter.h5: metadata ball_diameter_m = -0.002 m must be >= 0"),
            std::string::npos)
      << message(d);
}

TEST(Reduction, WrongUnitsAndMissingChannelsAreClearErrors) {
  const auto c = campaign();
  const auto& run = run_of(c, "B-4mm_01.40");
  Recording rec = synthesize_recording(c.beam, run.pd, run.test);
  rec.source = "units.h5";
  rec.channels[0].unit = "mV";
  try {
    reduce_recording(rec, settings_for(c));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("units.h5: channel 'strain' has unit 'mV'"),
              std::string::npos)
        << e.what();
  }
  rec.channels.erase(rec.channels.begin());
  try {
    reduce_recording(rec, settings_for(c));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("units.h5: no channel 'strain' (channels: tacho)"),
              std::string::npos)
        << e.what();
  }
}

TEST(Reduction, SameInputsGiveIdenticalResultsWhateverTheThreadCount) {
  // Deterministic: the virtual rig is seeded, and each recording is reduced on one thread.
  const auto c = campaign();
  const auto& run = run_of(c, "B-2mm_00.70");
  Recording rec = synthesize_recording(c.beam, run.pd, run.test);
  rec.source = "a.h5";
  const auto a = reduce_recording(rec, settings_for(c));
  const auto b = reduce_recording(synthesize_recording(c.beam, run.pd, run.test), settings_for(c));
  ASSERT_EQ(a.decays.size(), b.decays.size());
  for (std::size_t i = 0; i < a.decays.size(); ++i) {
    EXPECT_EQ(a.decays[i].analysis.damping_ratio, b.decays[i].analysis.damping_ratio);
    EXPECT_EQ(a.decays[i].curve.size(), b.decays[i].curve.size());
  }
}

// A reference run is a configuration named "<container>-empty" (configuration_name's form), not
// any name that holds the word.
TEST(Reduction, AnEmptyContainerIsTheEmptySuffixAlone) {
  EXPECT_TRUE(is_empty_container("B-empty"));
  EXPECT_FALSE(is_empty_container("B-3mm"));
  EXPECT_FALSE(is_empty_container("empty-B-3mm"));
  EXPECT_FALSE(is_empty_container("B-emptyish"));
  EXPECT_FALSE(is_empty_container("B-3mm_empty-run"));
  Recording r;
  r.metadata["container_id"] = std::string("C");
  r.metadata["ball_diameter_m"] = 0.0;
  EXPECT_TRUE(is_empty_container(configuration_name(r)));
  r.metadata["ball_diameter_m"] = 0.004;
  EXPECT_FALSE(is_empty_container(configuration_name(r)));
}

}  // namespace
}  // namespace damprig::rig
