// The plan of a DEM campaign (dem_recording/dem_campaign.hpp) against the beam model it is made
// on: each run's beam is the model's m_e and f_n at its speed with the given damping, every speed
// has its empty-container run, and the files are named by container, ball, speed and seed.
#include "damprig/dem_recording/dem_campaign.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "damprig/core/error.hpp"
#include "support/process.hpp"

namespace damprig::dem_recording {
namespace {

DemCampaignSpec one_ball_spec() {
  DemCampaignSpec spec;
  spec.case_file = testing::data_path("dem-campaign-one-ball/T_1ball.toml");
  spec.beam_file = testing::data_path("dem-campaign-one-ball/beam.toml");
  spec.speeds_rev_s = {0.0, 2.0};
  spec.seeds = {7, 8, 9};
  spec.damping_ratio = 0.004;
  return spec;
}

TEST(DemCampaignPlan, EachRunIsTheCaseOnTheBeamModelAtItsSpeed) {
  const DemCampaignPlan plan = plan_dem_campaign(one_ball_spec());
  ASSERT_EQ(plan.runs.size(), 6u);
  ASSERT_EQ(plan.empty_runs.size(), 2u);
  const rig::BeamModel model(rig::read_beam_description(one_ball_spec().beam_file));
  for (const auto& run : plan.runs) {
    const rig::BeamState state = model.at(run.c.rotation_speed_rev_s);
    EXPECT_EQ(run.c.equivalent_mass_kg, state.modal_mass_kg);
    EXPECT_EQ(run.c.natural_frequency_hz, state.natural_frequency_hz);
    EXPECT_EQ(run.c.damping_ratio, 0.004);
    EXPECT_EQ(run.test.rotation_speed_rev_s, run.c.rotation_speed_rev_s);
  }
  EXPECT_EQ(plan.runs[4].c.seed, 8u);
  EXPECT_EQ(plan.runs[4].c.rotation_speed_rev_s, 2.0);
  EXPECT_EQ(plan.runs[4].file.filename().string(), plan.base.container_id + "-3mm_2.00rps_s8.h5");
  EXPECT_EQ(plan.empty_runs[1].file.filename().string(),
            plan.base.container_id + "-empty_2.00rps.h5");
  EXPECT_EQ(plan.empty_runs[1].pd.ball_diameter_m, 0.0);
  // Every noise seed differs: no two recordings share their instruments' noise.
  std::vector<std::uint64_t> noise;
  for (const auto& run : plan.runs) noise.push_back(run.test.seed);
  for (const auto& run : plan.empty_runs) noise.push_back(run.test.seed);
  std::sort(noise.begin(), noise.end());
  EXPECT_EQ(std::adjacent_find(noise.begin(), noise.end()), noise.end());
}

TEST(DemCampaignPlan, ACaseThatDoesNotMoveOnTheBeamIsRefused) {
  const auto folder = std::filesystem::temp_directory_path() / "damprig_dem_campaign_test";
  std::filesystem::create_directories(folder);
  const auto held = folder / "held.toml";
  {
    std::ifstream in(one_ball_spec().case_file);
    std::ofstream out(held);
    for (std::string line; std::getline(in, line);)
      out << (line.rfind("motion", 0) == 0 ? "motion = \"fixed\"" : line) << "\n";
  }
  DemCampaignSpec spec = one_ball_spec();
  spec.case_file = held;
  try {
    plan_dem_campaign(spec);
    FAIL() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("held.toml: the campaign records the beam's tip"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace damprig::dem_recording
