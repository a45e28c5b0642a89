// damprig dem run on a small case, and damprig reduce on its output (the recording format).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "support/process.hpp"

namespace damprig::testing {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) { return scratch_path("damprig_dem_cli_test", name); }

// An empty container on the SDOF beam with one ball that never moves relative to it (no rotation,
// gravity presses it on the cap, Gamma = 0.5 < 1): the decay is the beam's own.
const char* kCase = R"(
[particles]
count = 1
diameter_m = 0.003
[cavity]
diameter_m = 0.012
depth_m = 0.016
axis = "vibration"
radius_m = 0.45
[frame]
rotation_speed_rev_s = 0.0
[beam]
motion = "sdof"
equivalent_mass_kg = 0.0943
natural_frequency_hz = 20.0
damping_ratio = 0.01
[procedure]
settle_max_s = 0.05
release_displacement_m = 0.0003
ramp_s = 0.01
hold_max_s = 0.1
decay_s = 1.2
output_interval_s = 2e-4
)";

TEST(CliDem, RunWritesARecordingThatReduceAnalyses) {
  const auto case_file = scratch("case.toml");
  std::ofstream(case_file) << kCase;
  const auto run = scratch("run.h5");
  const auto r = run_damprig({"dem", "run", case_file.string(), "-o", run.string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"steps", "time_step_s", "particle_steps_per_second", "energy_balance_error", "wall_time_s"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_LT(j["energy_balance_error"].get<double>(), 1e-3);

  const auto reduced = run_damprig({"reduce", run.string(), "-o", scratch("results.h5").string(), "--json"});
  ASSERT_EQ(reduced.exit_code, 0) << reduced.err;
  const auto decays = nlohmann::json::parse(reduced.out)["decays"];
  ASSERT_EQ(decays.size(), 1u);
  // The ball (0.11 g on 94.3 g) moves with the container: f = 20 Hz sqrt(m_e / (m_e + m_b)), and the
  // damping is the beam's 0.01 (the ball dissipates nothing while it stays on the cap).
  const double m_e = 0.0943, m_b = 7850.0 * 4.0 / 3.0 * 3.14159265358979 * std::pow(1.5e-3, 3);
  EXPECT_NEAR(decays[0]["natural_frequency_hz"].get<double>(), 20.0 * std::sqrt(m_e / (m_e + m_b)), 0.01);
  EXPECT_NEAR(decays[0]["damping_ratio"].get<double>(), 0.01 * std::sqrt(m_e / (m_e + m_b)), 5e-4);
}

TEST(CliDem, BadCaseFileNamesTheKey) {
  const auto case_file = scratch("bad.toml");
  std::ofstream(case_file) << "[contact]\nmodel = \"glue\"\n";
  const auto r = run_damprig({"dem", "run", case_file.string(), "-o", scratch("x.h5").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("[contact] model 'glue'"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace damprig::testing
