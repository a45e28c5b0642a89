// FIT.toml: what it reads, and every bad file refused before any simulation with the file, line and
// key; the parameter transforms against their closed forms.
#include "damprig/dem_fit/fit_config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "damprig/core/error.hpp"
#include "support/process.hpp"

namespace damprig::dem_fit {
namespace {

namespace fs = std::filesystem;
using damprig::testing::scratch_path;

// A folder with a case file and a (stand-in) results file: read_fit_config only checks that the
// results file exists; prepare_targets reads it (calibration_test).
// A folder per test: ctest runs the tests of this file as separate processes, side by side.
fs::path folder() {
  const fs::path dir =
      scratch_path(std::string("fit_config_test_") +
                       ::testing::UnitTest::GetInstance()->current_test_info()->name(),
                   "x")
          .parent_path();
  std::ofstream(dir / "results.h5") << "stand-in";
  std::ofstream(dir / "case.toml") << "[particles]\ncount = 1\n";
  return dir;
}

fs::path write(const std::string& name, const std::string& text) {
  const fs::path p = folder() / name;
  std::ofstream(p) << text;
  return p;
}

const std::string kTarget =
    "[[target]]\ncase = \"case.toml\"\nconfiguration = \"T-3mm\"\nrotation_speed_rev_s = 0.0\n";
const std::string kParameter =
    "[[parameter]]\nname = \"restitution\"\nkeys = [\"contact.restitution_ball_ball\", "
    "\"contact.restitution_ball_wall\"]\n"
    "start = 0.7\nlower = 0.5\nupper = 0.95\n";

// The message of the error read_fit_config throws, "" when it does not.
std::string refusal(const std::string& text) {
  const fs::path p = write("fit.toml", text);
  try {
    read_fit_config(p);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(FitConfig, ReadsTargetsParametersAndSettings) {
  const fs::path p =
      write("fit.toml",
            "name = \"twin\"\nresults = \"results.h5\"\nseed = 5\n" + kTarget + kParameter +
                "[[parameter]]\nkeys = [\"contact.youngs_modulus_scale\"]\nstart = 1.0\n"
                "lower = 0.01\nupper = 2.0\n[residuals]\nbins = 5\ndamping_weight = 2.0\n"
                "[solver]\nseeds_per_point = 3\nmax_rounds = 4\nreuse_settled_bed = false\n");
  const FitConfig f = read_fit_config(p);
  EXPECT_EQ(f.name, "twin");
  EXPECT_EQ(f.seed, 5u);
  EXPECT_EQ(f.results, p.parent_path() / "results.h5");
  ASSERT_EQ(f.targets.size(), 1u);
  EXPECT_EQ(f.targets[0].configuration, "T-3mm");
  EXPECT_EQ(f.targets[0].rotation_speed_rev_s, 0.0);
  ASSERT_EQ(f.parameters.size(), 2u);
  EXPECT_EQ(f.parameters[0].keys.size(), 2u);
  EXPECT_EQ(f.parameters[0].transform, Transform::kLinear);
  EXPECT_EQ(f.parameters[1].name, "contact.youngs_modulus_scale");  // named after its key
  EXPECT_EQ(f.parameters[1].transform, Transform::kLog);
  EXPECT_EQ(f.residuals.bins, 5);
  EXPECT_EQ(f.residuals.damping_weight, 2.0);
  EXPECT_EQ(f.solver.seeds_per_point, 3);
  EXPECT_EQ(f.solver.max_rounds, 4);
  EXPECT_FALSE(f.solver.reuse_settled_bed);
}

TEST(FitConfig, RefusesBadFilesNamingFileLineAndKey) {
  const std::string head = "results = \"results.h5\"\n";
  // Unknown key, with the nearest known one.
  auto m = refusal(head + kTarget + kParameter + "[solver]\nmax_round = 3\n");
  EXPECT_NE(m.find("fit.toml:"), std::string::npos) << m;
  EXPECT_NE(m.find("max_round"), std::string::npos) << m;
  EXPECT_NE(m.find("max_rounds"), std::string::npos) << m;
  // Bounds in the wrong order (line 9: the parameter's 'lower').
  m = refusal(head + kTarget +
              "[[parameter]]\nkeys = [\"contact.friction_ball_ball\"]\nstart = 0.3\nlower = "
              "0.9\nupper = 0.1\n");
  EXPECT_NE(m.find("fit.toml:9:"), std::string::npos) << m;
  EXPECT_NE(m.find("'lower' must be below 'upper'"), std::string::npos) << m;
  // Start outside the bounds, and on a bound.
  m = refusal(head + kTarget +
              "[[parameter]]\nkeys = [\"contact.friction_ball_ball\"]\nstart = 0.9\nlower = "
              "0.1\nupper = 0.5\n");
  EXPECT_NE(m.find("fit.toml:8:"), std::string::npos) << m;
  EXPECT_NE(m.find("'start' must lie strictly between"), std::string::npos) << m;
  EXPECT_NE(refusal(head + kTarget +
                    "[[parameter]]\nkeys = [\"contact.friction_ball_ball\"]\nstart = 0.1\nlower = "
                    "0.1\nupper = 0.5\n"),
            "");
  // A key that is not a parameter, and one key in two parameters.
  m = refusal(head + kTarget +
              "[[parameter]]\nkeys = [\"contact.restitution_ball_bal\"]\nstart = 0.5\nlower = "
              "0.1\nupper = 0.9\n");
  EXPECT_NE(m.find("cannot be fitted"), std::string::npos) << m;
  EXPECT_NE(m.find("contact.restitution_ball_ball"), std::string::npos) << m;  // the nearest
  m = refusal(head + kTarget + kParameter +
              "[[parameter]]\nkeys = [\"contact.restitution_ball_wall\"]\nstart = 0.5\nlower = "
              "0.1\nupper = 0.9\n");
  EXPECT_NE(m.find("set by two parameters"), std::string::npos) << m;
  // Coefficients and moduli tied together; a modulus with a bound at 0.
  EXPECT_NE(
      refusal(
          head + kTarget +
          "[[parameter]]\nkeys = [\"contact.friction_ball_ball\", \"walls.youngs_modulus_pa\"]\n"
          "start = 0.5\nlower = 0.1\nupper = 0.9\n")
          .find("coefficients or moduli"),
      std::string::npos);
  EXPECT_NE(refusal(head + kTarget +
                    "[[parameter]]\nkeys = [\"contact.youngs_modulus_scale\"]\nstart = 0.5\nlower "
                    "= 0.0\nupper = 2.0\n")
                .find("'lower' > 0"),
            std::string::npos);
  // A bound the case itself refuses (restitution above 1).
  EXPECT_NE(refusal(head + kTarget +
                    "[[parameter]]\nkeys = [\"contact.restitution_ball_ball\"]\nstart = 0.5\nlower "
                    "= 0.1\nupper = 1.5\n")
                .find("not a valid case value"),
            std::string::npos);
  // Missing results file, missing case file, a target named twice over.
  m = refusal("results = \"nowhere.h5\"\n" + kTarget + kParameter);
  EXPECT_NE(m.find("nowhere.h5 does not exist"), std::string::npos) << m;
  m = refusal(head +
              "[[target]]\ncase = \"nocase.toml\"\nconfiguration = \"T-3mm\"\nrotation_speed_rev_s "
              "= 0.0\n" +
              kParameter);
  EXPECT_NE(m.find("nocase.toml does not exist"), std::string::npos) << m;
  m = refusal(head +
              "[[target]]\ncase = \"case.toml\"\nconfiguration = \"T-3mm\"\nrotation_speed_rev_s = "
              "0.0\nrecording = \"a.h5\"\n"
              "decay = 1\n" +
              kParameter);
  EXPECT_NE(m.find("either"), std::string::npos) << m;
  // No targets, no parameters, bad solver and residual settings.
  EXPECT_NE(refusal(head + kParameter).find("[[target]]"), std::string::npos);
  EXPECT_NE(refusal(head + kTarget).find("[[parameter]]"), std::string::npos);
  EXPECT_NE(
      refusal(head + kTarget + kParameter + "[solver]\nnoise_repeats = 1\n").find("noise_repeats"),
      std::string::npos);
  EXPECT_NE(refusal(head + kTarget + kParameter +
                    "[residuals]\namplitude_min_m = 2e-3\namplitude_max_m = 1e-3\n")
                .find("below 'amplitude_max_m'"),
            std::string::npos);
  EXPECT_NE(refusal(head + kTarget + kParameter +
                    "[residuals]\ndamping_weight = 0.0\nfrequency_weight = 0.0\n")
                .find("weights"),
            std::string::npos);
  EXPECT_NE(refusal("results = [1\n").find("fit.toml:1"), std::string::npos);  // not TOML
  m = refusal(head + "seed = nan\n" + kTarget + kParameter);
  EXPECT_NE(m.find("fit.toml:2:"), std::string::npos) << m;
  EXPECT_NE(m.find("finite"), std::string::npos) << m;
}

TEST(FitConfig, MissingFileIsNamed) {
  try {
    read_fit_config("/nonexistent/fit.toml");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/fit.toml: no such file"), std::string::npos);
  }
}

TEST(FitConfig, CountsMustBeWholeNumbers) {
  // A fractional count is refused (truncated without a word, 2.5 seeds would give 2), naming the
  // file, the line and the key.
  const std::string head = "results = \"results.h5\"\n";
  for (const std::string& setting : {std::string("[solver]\nseeds_per_point = 2.5\n"),
                                     std::string("[residuals]\nbins = 2.5\n"),
                                     std::string("[solver]\nmax_runs = 100.5\n"),
                                     std::string("[residuals]\nmin_points_per_bin = 3.25\n")}) {
    const std::string m = refusal(head + kTarget + kParameter + setting);
    EXPECT_NE(m.find("fit.toml:"), std::string::npos) << m;
    EXPECT_NE(m.find("must be a whole number"), std::string::npos) << m;
    const std::string key =
        setting.substr(setting.find('\n') + 1, setting.find(" =") - setting.find('\n') - 1);
    EXPECT_NE(m.find("'" + key + "'"), std::string::npos) << m;
  }
  // Whole numbers written as floats are whole numbers.
  const fs::path p =
      write("fit.toml", head + kTarget + kParameter + "[solver]\nseeds_per_point = 3.0\n");
  EXPECT_EQ(read_fit_config(p).solver.seeds_per_point, 3);
}

TEST(FitConfig, TransformsMapTheBoxOntoTheUnitInterval) {
  FitParameter p;
  p.lower = 0.2;
  p.upper = 0.9;
  p.transform = Transform::kLinear;
  // Closed forms: z = (p - a) / (b - a); the box's ends are 0 and 1.
  EXPECT_EQ(to_unit(p, 0.2), 0.0);
  EXPECT_NEAR(to_unit(p, 0.55), 0.5, 1e-15);
  EXPECT_NEAR(to_unit(p, 0.9), 1.0, 1e-15);
  for (double z : {0.0, 0.25, 0.7, 1.0}) EXPECT_NEAR(to_unit(p, from_unit(p, z)), z, 1e-15);
  // z = ln(p / a) / ln(b / a): the geometric midpoint maps to 0.5.
  p.transform = Transform::kLog;
  p.lower = 1e-2;
  p.upper = 1e2;
  EXPECT_NEAR(to_unit(p, 1.0), 0.5, 1e-15);
  EXPECT_NEAR(from_unit(p, 0.75), 10.0, 1e-13);
  EXPECT_EQ(from_unit(p, 0.0), 1e-2);
}

TEST(FitConfig, ParametersWriteTheirCaseKeys) {
  dem::DemCase base;
  base.ball_material.youngs_modulus_pa = 200e9;
  base.wall_material.youngs_modulus_pa = 70e9;
  dem::DemCase c = base;
  apply_parameter(c, "contact.restitution_ball_wall", 0.42, base);
  apply_parameter(c, "contact.rolling_friction_ball_ball", 0.01, base);
  apply_parameter(c, "contact.youngs_modulus_scale", 0.01, base);
  EXPECT_EQ(c.ball_wall.restitution, 0.42);
  EXPECT_EQ(c.ball_ball.restitution, base.ball_ball.restitution);
  EXPECT_EQ(c.ball_ball.rolling_friction, 0.01);
  EXPECT_DOUBLE_EQ(c.ball_material.youngs_modulus_pa, 2e9);
  EXPECT_DOUBLE_EQ(c.wall_material.youngs_modulus_pa, 0.7e9);
  EXPECT_THROW(apply_parameter(c, "frame.rotation_speed_rev_s", 1.0, base), Error);
  EXPECT_TRUE(is_fittable_key("walls.youngs_modulus_pa"));
  EXPECT_FALSE(is_fittable_key("particles.count"));
}

}  // namespace
}  // namespace damprig::dem_fit
