// The calibration end to end on twin experiments: decays simulated at a known restitution (one
// ball bouncing in a vertical cavity on the SDOF beam, an impact damper whose damping falls steeply
// with e above 0.7), reduced into a results file, then fitted from elsewhere in the box with other
// insertion seeds. The truth is the restitution the decays were made with, not anything the fit
// computes. Also: the same inputs give the same fit on one or two threads; the run cache makes a
// repeated fit free, reruns a damaged or altered entry and keeps each run as it ends; a run that
// fails is retried and never aborts the fit; a fit that cannot run says so as a result; decays
// selected twice and a box whose corner would take hours are refused before any run.
#include "damprig/dem_fit/calibration.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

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

// The "measurement": four releases (insertion seeds 7 to 10) at a restitution, reduced as damprig
// reduce does, in one results file per truth.
fs::path measured_results(double restitution = kTrueRestitution) {
  static std::map<double, fs::path> made;
  if (const auto it = made.find(restitution); it != made.end()) return it->second;
  const std::string tag = std::to_string(static_cast<int>(std::lround(restitution * 1000)));
  const fs::path truth_case = folder() / ("truth_" + tag + ".toml");
  std::ofstream(truth_case) << case_text(restitution);
  std::vector<rig::RecordingReduction> reductions;
  for (std::uint64_t seed = 7; seed <= 10; ++seed) {
    dem::DemCase c = dem::read_dem_case(truth_case);
    c.seed = seed;
    const dem::DemRunResult run = dem::run_dem_case(c);
    rig::Recording recording = dem_recording::run_recording(c, run, {});
    recording.source = folder() / ("truth_" + tag + "_" + std::to_string(seed) + ".h5");
    reductions.push_back(rig::reduce_recording(recording, {}));
    reductions.back().recording = recording.source.filename().string();
    for (auto& d : reductions.back().decays) d.recording = reductions.back().recording;
  }
  const fs::path out = folder() / ("results_" + tag + ".h5");
  rig::write_results(out, reductions, {}, {});
  made[restitution] = out;
  return out;
}

// The twin experiment's solver; the tests of the machinery (threads, cache) use a lighter one.
const std::string kTwinSolver = "explore_points_per_parameter = 6\nseeds_per_point = 2\n";
const std::string kLightSolver =
    "explore_points_per_parameter = 3\nnoise_repeats = 2\nseeds_per_point = 2\nmin_rounds = "
    "1\nmax_rounds = 1\n";

fs::path fit_file(const std::string& name,
                  const std::string& solver = kLightSolver,
                  double decay_s = 0.6,
                  const std::string& configuration = "T-3mm",
                  double restitution = kTrueRestitution,
                  const std::string& parameter_extra = "",
                  const std::string& targets_extra = "") {
  const fs::path case_file = folder() / (name + ".case.toml");
  std::ofstream(case_file) << case_text(0.5, decay_s);  // the case's own restitution is replaced
  const fs::path p = folder() / (name + ".toml");
  std::ofstream(p)
      << "name = \"twin\"\nresults = \"" << measured_results(restitution).string()
      << "\"\nseed = 1\n"
      << "[[target]]\nname = \"one ball\"\ncase = \"" << case_file.filename().string() << "\"\n"
      << "configuration = \"" << configuration << "\"\nrotation_speed_rev_s = 0.0\n"
      << targets_extra << "[[parameter]]\nname = \"restitution\"\n"
      << "keys = [\"contact.restitution_ball_ball\", \"contact.restitution_ball_wall\"]\n"
      << "start = 0.65\nlower = 0.6\nupper = 0.97\n"
      << parameter_extra << "[residuals]\nbins = 4\n"
      << "[solver]\n"
      << solver;
  return p;
}

// A runner on this process's thread that lets a test see and change what the fit asks for.
RunBatch runner(const TrialSimulator& simulator,
                const std::function<bool(const RunRequest&, std::size_t)>& fail = {}) {
  return [&simulator, fail](const std::vector<RunRequest>& requests,
                            std::vector<SimulatedDecay>& results,
                            const std::function<void(std::size_t)>& done) {
    for (std::size_t k = 0; k < requests.size(); ++k) {
      if (fail && fail(requests[k], k)) {
        results[k].ok = false;
        results[k].error = "injected failure";
      } else {
        results[k] = simulator.simulate(requests[k]);
      }
      done(k);
    }
  };
}

TEST(Calibration, TwinExperimentsRecoverTheRestitutionWithinTheir95PercentIntervals) {
  // The sample's truth and one away from it; the interval must hold each truth and be useful.
  for (double truth : {kTrueRestitution, 0.7}) {
    const FitConfig config = read_fit_config(
        fit_file("twin_" + std::to_string(truth), kTwinSolver, 0.6, "T-3mm", truth));
    FitOptions options;
    options.threads = 2;
    const FitResult r = run_fit(config, options);
    ASSERT_EQ(r.values.size(), 1u);
    std::cout << "twin at e = " << truth << ": " << r.status << ", best " << r.values[0]
              << ", 95 % [" << r.lower_95[0] << ", " << r.upper_95[0] << "], 68 % ["
              << r.lower_68[0] << ", " << r.upper_68[0] << "], chi^2/dof " << r.reduced_chi_square
              << ", " << r.simulations.size() << " runs\n";
    EXPECT_NE(r.status, "failed") << r.message;
    EXPECT_LE(r.lower_95[0], truth);
    EXPECT_GE(r.upper_95[0], truth);
    EXPECT_LE(r.lower_95[0], r.lower_68[0]);
    EXPECT_GE(r.upper_95[0], r.upper_68[0]);
    // Useful: a quarter of the box at most (the coverage benchmark's criterion), and not zero.
    EXPECT_LT(r.upper_95[0] - r.lower_95[0], 0.25 * (0.97 - 0.6));
    EXPECT_GT(r.upper_95[0] - r.lower_95[0], 0.0);
    EXPECT_TRUE(std::isfinite(r.reduced_chi_square));
    EXPECT_GE(r.discrepancy_scale, 1.0);
    // The reported point lies in the box and is the one the check ran at.
    EXPECT_GE(r.values[0], 0.6);
    EXPECT_LE(r.values[0], 0.97);
    ASSERT_FALSE(r.design.empty());
    EXPECT_EQ(r.design.back().phase, "check");
    EXPECT_EQ(r.design.back().parameters, r.values);
    // A round's point is new: a point run again at the same seeds repeats the same runs, which the
    // emulator would take as fresh evidence and grow sure of the valley there.
    for (std::size_t i = 0; i < r.design.size(); ++i) {
      if (r.design[i].phase != "refine") continue;
      for (std::size_t j = 0; j < i; ++j)
        EXPECT_NE(r.design[i].parameters, r.design[j].parameters)
            << "design points " << j << ", " << i;
    }
    for (const auto& s : r.simulations) {
      if (s.phase == "check") {
        EXPECT_GE(s.seed, config.seed + kCheckSeedOffset);
      }
    }
    ASSERT_EQ(r.targets.size(), 1u);
    EXPECT_EQ(r.targets[0].residuals.size(), 2 * r.targets[0].amplitude_m.size());
    double weight = 0.0;
    for (double w : r.posterior.weight) weight += w;
    EXPECT_NEAR(weight, 1.0, 1e-12);
  }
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
  EXPECT_EQ(a.lower_95, b.lower_95);
  EXPECT_EQ(a.posterior.weight, b.posterior.weight);
  EXPECT_EQ(a.rounds, b.rounds);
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
  // The posterior's draws are points of its support, the same for the same file.
  const FitSummary summary = read_fit(out);
  const auto draws = posterior_draws(summary, 5);
  ASSERT_EQ(draws.size(), 5u);
  EXPECT_EQ(draws, posterior_draws(summary, 5));
  for (const auto& d : draws) {
    EXPECT_GE(d[0].second, 0.6);
    EXPECT_LE(d[0].second, 0.97);
  }
}

TEST(Calibration, TheRunCacheMakesARepeatedFitFreeAndRerunsADamagedOrAlteredEntry) {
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
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(cache)) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::ofstream(files[0], std::ios::trunc) << "{\"format\": ";
  // An entry whose numbers were changed but whose JSON is valid: it does not match its checksum.
  {
    std::ifstream in(files[1]);
    nlohmann::json j = nlohmann::json::parse(in);
    auto& zeta = j["run"]["damping_ratio"];
    if (!zeta.empty()) zeta[0] = zeta[0].get<double>() * 2.0 + 0.01;
    j["run"]["steps"] = j["run"]["steps"].get<long>() + 1;
    std::ofstream(files[1], std::ios::trunc) << j.dump();
  }
  const FitResult repaired = run_fit(config, options);
  EXPECT_EQ(repaired.values, first.values);
  std::size_t rerun = 0;
  for (const auto& s : repaired.simulations) rerun += s.from_cache ? 0 : 1;
  EXPECT_EQ(rerun, 2u);
}

TEST(Calibration, EachRunIsCachedAsItEndsNotAtTheEndOfItsBatch) {
  const FitConfig config = read_fit_config(fit_file("killed"));
  const std::vector<PreparedTarget> targets = prepare_targets(config);
  const TrialSimulator simulator(config, targets, reduction_settings(config));
  const fs::path cache = folder() / "killed_cache";
  fs::remove_all(cache);
  FitOptions options;
  options.cache = cache;
  // The fit is killed in the exploration's batch, after its fifth run in all.
  std::size_t finished = 0;
  options.runner = [&](const std::vector<RunRequest>& requests,
                       std::vector<SimulatedDecay>& results,
                       const std::function<void(std::size_t)>& done) {
    for (std::size_t k = 0; k < requests.size(); ++k) {
      if (finished == 5) throw std::runtime_error("killed");
      results[k] = simulator.simulate(requests[k]);
      done(k);
      ++finished;
    }
  };
  EXPECT_THROW(run_fit(config, options), std::runtime_error);
  const auto entries = static_cast<std::size_t>(
      std::distance(fs::directory_iterator(cache), fs::directory_iterator()));
  EXPECT_EQ(entries, 5u);
}

TEST(Calibration, AFailedRunIsRetriedAtAnotherSeedAndNeverAbortsTheFit) {
  const FitConfig config = read_fit_config(fit_file("retry"));
  const std::vector<PreparedTarget> targets = prepare_targets(config);
  const TrialSimulator simulator(config, targets, reduction_settings(config));
  FitOptions options;
  // Every run at the fit's second seed fails (as a reduction that rejects a decay would): each is
  // retried at seed 2 + kRetrySeedOffset.
  options.runner = runner(
      simulator, [&](const RunRequest& r, std::size_t) { return r.seed == config.seed + 1; });
  const FitResult r = run_fit(config, options);
  EXPECT_NE(r.status, "failed") << r.message;
  std::size_t failed = 0;
  std::size_t retried = 0;
  for (const auto& s : r.simulations) {
    if (!s.ok) {
      ++failed;
      EXPECT_EQ(s.error, "injected failure");
      EXPECT_TRUE(std::isinf(s.cost));
    }
    if (s.seed == config.seed + 1 + kRetrySeedOffset) ++retried;
  }
  EXPECT_GT(failed, 0u);
  EXPECT_GE(retried, failed);
  EXPECT_LE(r.lower_95[0], r.upper_95[0]);
}

TEST(Calibration, AFitThatCannotRunSaysSoAsAResultNamingTheTargetTheValuesAndTheSeed) {
  // 0.02 s of decay: half a cycle, the reduction finds no decay at any point.
  const FitConfig config = read_fit_config(fit_file("too_short", kLightSolver, 0.02));
  const FitResult r = run_fit(config);
  EXPECT_EQ(r.status, "failed");
  EXPECT_NE(r.message.find("too_short.toml"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("one ball"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("restitution = "), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("seed "), std::string::npos) << r.message;
  EXPECT_FALSE(r.simulations.empty());  // what ran is kept, for FIT.h5
  for (const auto& s : r.simulations) EXPECT_FALSE(s.ok);
  // FIT.h5 of a failed fit is written and refused by predict's reader, naming why.
  const fs::path out = folder() / "too_short.h5";
  write_fit(out, config, r, "test", "none");
  try {
    read_fitted_keys(out);
    FAIL() << "a failed fit's parameters were read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("the fit failed"), std::string::npos) << e.what();
  }
}

TEST(Calibration, AShortTargetIsComparedInFewerBinsNotRefused) {
  // A decay of a few cycles spread far apart in amplitude fills none of the bins with enough
  // cycles; one bin over its whole range holds every cycle. Here the need is set to all of them.
  FitConfig config = read_fit_config(fit_file("short"));
  const std::size_t cycles = prepare_targets(config).front().measured_points.size();
  ASSERT_GT(cycles, 8u);
  config.residuals.min_points_per_bin = static_cast<int>(cycles);
  const std::vector<PreparedTarget> one = prepare_targets(config);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one.front().bins, 1u);
  ASSERT_EQ(one.front().used_bins.size(), 1u);
  EXPECT_EQ(one.front().measured.points[0], cycles);
  // Where not even one bin holds them, the target is refused, naming the need.
  config.residuals.min_points_per_bin = static_cast<int>(cycles) + 1;
  try {
    prepare_targets(config);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no amplitude bin holds " + std::to_string(cycles + 1)),
              std::string::npos)
        << e.what();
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

TEST(Calibration, TheSameDecaysUnderTwoTargetNamesAreRefused) {
  // Counted twice, they would shrink the errors by sqrt(2).
  const FitConfig config = read_fit_config(
      fit_file("twice",
               kLightSolver,
               0.6,
               "T-3mm",
               kTrueRestitution,
               "",
               "[[target]]\nname = \"the same ball\"\ncase = \"twice.case.toml\"\nconfiguration = "
               "\"T-3mm\"\nrotation_speed_rev_s = 0.0\n"));
  try {
    prepare_targets(config);
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("twice.toml"), std::string::npos) << m;
    EXPECT_NE(m.find("'the same ball'"), std::string::npos) << m;
    EXPECT_NE(m.find("'one ball'"), std::string::npos) << m;
  }
}

TEST(Calibration, ABoxWhoseCornerWouldTakeHoursIsRefusedBeforeAnyRun) {
  // A modulus scale up to 1e12 shortens the time step by (1e12)^0.4: runs of hours.
  const FitConfig config = read_fit_config(fit_file(
      "stiff",
      kLightSolver,
      0.6,
      "T-3mm",
      kTrueRestitution,
      "[[parameter]]\nname = \"stiffness\"\nkeys = [\"contact.youngs_modulus_scale\"]\nstart = "
      "1.0\nlower = 0.5\nupper = 1e12\n"));
  const std::vector<PreparedTarget> targets = prepare_targets(config);
  const TrialSimulator simulator(config, targets, reduction_settings(config));
  std::size_t runs = 0;
  FitOptions options;
  options.runner = [&](const std::vector<RunRequest>& requests,
                       std::vector<SimulatedDecay>&,
                       const std::function<void(std::size_t)>&) { runs += requests.size(); };
  try {
    run_fit(config, options);
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("stiff.toml"), std::string::npos) << m;
    EXPECT_NE(m.find("corner"), std::string::npos) << m;
    EXPECT_NE(m.find("stiffness = 1e+12"), std::string::npos) << m;
  }
  EXPECT_EQ(runs, 0u);
}

}  // namespace
}  // namespace damprig::dem_fit
