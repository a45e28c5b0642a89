// The calibration end to end on a twin experiment: decays simulated at a known restitution (one
// ball bouncing in a vertical cavity on the SDOF beam, an impact damper whose damping falls steeply
// with e above 0.7), reduced into a results file, then fitted from elsewhere in the box with other
// insertion seeds. The truth is the restitution the decays were made with, not anything the fit
// computes. Also: the same inputs give the same fit on one or two threads, the run cache makes a
// repeated fit free, and failures name the target and the parameters.
#include "damprig/dem_fit/calibration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "damprig/core/error.hpp"
#include "damprig/dem/procedure.hpp"
#include "damprig/dem_recording/run_recording.hpp"
#include "damprig/rig/results.hpp"
#include "support/process.hpp"

namespace damprig::dem_fit {
namespace {

namespace fs = std::filesystem;
using damprig::testing::scratch_path;

constexpr double kTrueRestitution = 0.8;

// One 3 mm ball in a 10 mm cavity along the vibration axis, at rest (gravity holds it on the lower
// cap), released from 3 mm at 25 Hz: Gamma = 7.5, the ball flies between the caps. A soft modulus
// (2 GPa) makes the time step long; the decay's 15 cycles take well under a second to simulate.
std::string case_text(double restitution, double decay_s = 0.6) {
  return "[particles]\ncount = 1\ndiameter_m = 0.003\ndensity_kg_m3 = 7850.0\nyoungs_modulus_pa = "
         "2e9\npoisson_ratio = 0.3\n"
         "seed = 1\n[walls]\nyoungs_modulus_pa = 2e9\npoisson_ratio = 0.3\n[contact]\nmodel = "
         "\"hertz_mindlin\"\n"
         "restitution_ball_ball = " +
         std::to_string(restitution) + "\nrestitution_ball_wall = " + std::to_string(restitution) +
         "\nfriction_ball_ball = 0.05\nfriction_ball_wall = 0.05\n[cavity]\ncontainer_id = "
         "\"T\"\ndiameter_m = 0.010\n"
         "depth_m = 0.010\naxis = \"vibration\"\nradius_m = 0.3\n[frame]\nrotation_speed_rev_s = "
         "0.0\n[beam]\nmotion = \"sdof\"\n"
         "equivalent_mass_kg = 0.003\nnatural_frequency_hz = 25.0\ndamping_ratio = "
         "0.003\n[procedure]\nsettle_max_s = 0.05\n"
         "release_displacement_m = 0.003\nramp_s = 0.02\nhold_min_s = 0.1\nhold_max_s = "
         "0.1\ndecay_s = " +
         std::to_string(decay_s) + "\noutput_interval_s = 2e-4\n";
}

// A folder per test: ctest runs the tests of this file as separate processes, side by side.
fs::path folder() {
  return scratch_path(std::string("calibration_test_") +
                          ::testing::UnitTest::GetInstance()->current_test_info()->name(),
                      "x")
      .parent_path();
}

// The "measurement": four releases (insertion seeds 7 to 10) at the true restitution, reduced as
// damprig reduce does, in one results file.
const fs::path& measured_results() {
  static const fs::path path = [] {
    const fs::path truth_case = folder() / "truth.toml";
    std::ofstream(truth_case) << case_text(kTrueRestitution);
    std::vector<rig::RecordingReduction> reductions;
    for (std::uint64_t seed = 7; seed <= 10; ++seed) {
      dem::DemCase c = dem::read_dem_case(truth_case);
      c.seed = seed;
      const dem::DemRunResult run = dem::run_dem_case(c);
      rig::Recording recording = dem_recording::run_recording(c, run, {});
      recording.source = folder() / ("truth_" + std::to_string(seed) + ".h5");
      reductions.push_back(rig::reduce_recording(recording, {}));
      reductions.back().recording = recording.source.filename().string();
      for (auto& d : reductions.back().decays) d.recording = reductions.back().recording;
    }
    const fs::path out = folder() / "results.h5";
    rig::write_results(out, reductions, {}, {});
    return out;
  }();
  return path;
}

// The twin experiment's solver; the tests of the machinery (threads, cache) use a lighter one.
const std::string kTwinSolver =
    "explore_points_per_parameter = 4\nnoise_repeats = 4\nseeds_per_point = 4\nmax_iterations = "
    "10\n";
const std::string kLightSolver =
    "explore_points_per_parameter = 2\nnoise_repeats = 2\nseeds_per_point = 2\nstarts = "
    "1\nmax_iterations = 3\n";

fs::path fit_file(const std::string& name,
                  const std::string& solver = kLightSolver,
                  double decay_s = 0.6,
                  const std::string& configuration = "T-3mm") {
  const fs::path case_file = folder() / (name + ".case.toml");
  std::ofstream(case_file) << case_text(0.5, decay_s);  // the case's own restitution is replaced
  const fs::path p = folder() / (name + ".toml");
  std::ofstream(p)
      << "name = \"twin\"\nresults = \"" << measured_results().string() << "\"\nseed = 1\n"
      << "[[target]]\nname = \"one ball\"\ncase = \"" << case_file.filename().string() << "\"\n"
      << "configuration = \"" << configuration << "\"\nrotation_speed_rev_s = 0.0\n"
      << "[[parameter]]\nname = \"restitution\"\n"
      << "keys = [\"contact.restitution_ball_ball\", \"contact.restitution_ball_wall\"]\n"
      << "start = 0.65\nlower = 0.6\nupper = 0.97\n"
      << "[residuals]\nbins = 4\n"
      << "[solver]\n"
      << solver;
  return p;
}

TEST(Calibration, TwinExperimentRecoversTheRestitutionWithinItsUncertainty) {
  const FitConfig config = read_fit_config(fit_file("twin", kTwinSolver + "seed_refits = 2\n"));
  FitOptions options;
  options.threads = 2;
  const FitResult r = run_fit(config, options);
  ASSERT_EQ(r.values.size(), 1u);
  const double uncertainty = std::hypot(r.std_errors[0], r.seed_scatter[0]);
  EXPECT_LE(std::abs(r.values[0] - kTrueRestitution), 3.0 * uncertainty)
      << "e = " << r.values[0] << " +- " << r.std_errors[0] << " (seed scatter "
      << r.seed_scatter[0] << ")";
  // Not absurdly large: a twentieth of the box, and the fit is as good as the noise says.
  EXPECT_LT(uncertainty, 0.05 * (0.97 - 0.6));
  EXPECT_GT(uncertainty, 0.0);
  EXPECT_TRUE(r.consistent_with_noise) << r.reduced_chi_square;
  std::cout << "twin: e = " << r.values[0] << " +- " << r.std_errors[0] << " (seed scatter "
            << r.seed_scatter[0] << "), chi^2/dof " << r.reduced_chi_square << ", "
            << r.simulations.size() << " simulations\n";
  EXPECT_TRUE(r.status == "noise_floor" || r.status == "converged")
      << r.status << " after " << r.iterations << " iterations, chi^2/dof " << r.reduced_chi_square
      << "\n"
      << r.solver_report;
  ASSERT_EQ(r.singular_values.size(), 1u);
  EXPECT_GT(r.singular_values[0], 0.0);
  // The start was 0.65, the explored points spread over the box, and the per-target report fits.
  EXPECT_EQ(r.explored.size(), 4u);
  ASSERT_EQ(r.targets.size(), 1u);
  EXPECT_EQ(r.targets[0].residuals.size(), 2 * r.targets[0].amplitude_m.size());
  for (const auto& s : r.simulations) EXPECT_TRUE(s.ok) << s.error;
}

TEST(Calibration, SameInputsGiveTheSameFitOnOneOrTwoThreads) {
  const FitConfig config = read_fit_config(fit_file("determinism"));
  FitOptions one;
  one.threads = 1;
  FitOptions two;
  two.threads = 2;
  const FitResult a = run_fit(config, one);
  const FitResult b = run_fit(config, two);
  EXPECT_EQ(a.values, b.values);
  EXPECT_EQ(a.cost, b.cost);
  EXPECT_EQ(a.iterations, b.iterations);
  ASSERT_EQ(a.simulations.size(), b.simulations.size());
  for (std::size_t k = 0; k < a.simulations.size(); ++k)
    EXPECT_EQ(a.simulations[k].damping_ratio, b.simulations[k].damping_ratio);
  // FIT.h5 holds the fitted keys: both restitutions at the fitted value.
  const fs::path out = folder() / "determinism.h5";
  write_fit(out, config, a, "test", "none");
  const auto keys = read_fitted_keys(out);
  ASSERT_EQ(keys.size(), 2u);
  EXPECT_EQ(keys[0].first, "contact.restitution_ball_ball");
  EXPECT_EQ(keys[1].first, "contact.restitution_ball_wall");
  EXPECT_EQ(keys[0].second, a.values[0]);
}

TEST(Calibration, TheRunCacheMakesARepeatedFitFreeAndSurvivesADamagedEntry) {
  const FitConfig config = read_fit_config(fit_file("cache"));
  const fs::path cache = folder() / "cache";
  fs::remove_all(cache);
  FitOptions options;
  options.threads = 2;
  options.cache = cache;
  const FitResult first = run_fit(config, options);
  std::size_t ran = 0;
  for (const auto& s : first.simulations) ran += s.from_cache ? 0 : 1;
  EXPECT_GT(ran, 0u);
  const auto entries = static_cast<std::size_t>(
      std::distance(fs::directory_iterator(cache), fs::directory_iterator()));
  EXPECT_EQ(entries, ran);  // one entry per run, no temporaries left
  const FitResult again = run_fit(config, options);
  for (const auto& s : again.simulations) EXPECT_TRUE(s.from_cache);
  EXPECT_EQ(again.values, first.values);
  EXPECT_EQ(again.cost, first.cost);
  // A damaged entry (a fit killed by the disk filling up) is run again, with the same result.
  std::ofstream(fs::directory_iterator(cache)->path(), std::ios::trunc) << "{\"format\": ";
  const FitResult repaired = run_fit(config, options);
  EXPECT_EQ(repaired.values, first.values);
  std::size_t rerun = 0;
  for (const auto& s : repaired.simulations) rerun += s.from_cache ? 0 : 1;
  EXPECT_EQ(rerun, 1u);
}

TEST(Calibration, AFailedRunStopsTheFitNamingTheTargetAndTheParameters) {
  // 0.02 s of decay: half a cycle, the reduction finds no decay to compare.
  const FitConfig config = read_fit_config(fit_file("too_short", kLightSolver, 0.02));
  try {
    run_fit(config);
    FAIL() << "the fit went on";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("too_short.toml"), std::string::npos) << m;
    EXPECT_NE(m.find("one ball"), std::string::npos) << m;
    EXPECT_NE(m.find("restitution = 0.65"), std::string::npos) << m;
  }
}

TEST(Calibration, AMissingDecayIsRefusedBeforeAnyRun) {
  const FitConfig config = read_fit_config(fit_file("missing", kLightSolver, 0.6, "B-4mm"));
  try {
    prepare_targets(config);
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("missing.toml:4: target 'one ball'"), std::string::npos) << m;
    EXPECT_NE(m.find("no accepted decay of B-4mm at 0 rev/s"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace damprig::dem_fit
