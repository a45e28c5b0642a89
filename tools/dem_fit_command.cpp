// damprig dem fit FIT.toml -o FIT.h5: the DEM's contact parameters fitted to measured decays
// (docs/dem-fit.md). damprig dem predict FIT.h5 SWEEP.toml -o DIR: the fitted parameters applied to
// a sweep's cases and speeds, written as a campaign that `damprig reduce` reads. The work is in
// dem_fit and dem_recording; this file parses, calls and prints.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "cli_support.hpp"
#include "damprig/core/error.hpp"
#include "damprig/core/version.hpp"
#include "damprig/dem_fit/calibration.hpp"
#include "damprig/dem_fit/prediction.hpp"
#include "damprig/dem_recording/sweep.hpp"
#include "mpi_runs.hpp"

namespace damprig::tools {
namespace {

namespace fs = std::filesystem;
using damprig::detail::message;

struct FitOptions {
  std::string input;
  std::string output;
  std::string cache;
  std::string results;
  std::string system;
  std::string sweep;
  bool json = false;
  int threads = 1;
  int draws = 8;
};

nlohmann::json finite_or_null(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

// The --json keys of `dem fit` (docs/dem-fit.md lists them with their meaning; --help prints them).
constexpr const char* kFitJsonKeys =
    "status, message, parameters (per name: value, posterior_mean, std_error, lower_95, upper_95, "
    "lower_68, upper_68), correlation, cost, reduced_chi_square, consistent_with_noise, "
    "discrepancy_scale, emulator_share, rounds, simulations, simulations_run, singular_values, "
    "wall_time_s, ranks, output";

nlohmann::json fit_json(const dem_fit::FitResult& r,
                        std::size_t ran,
                        int ranks,
                        const std::string& output) {
  nlohmann::json parameters = nlohmann::json::object();
  const auto at = [](const std::vector<double>& v, std::size_t k) {
    return finite_or_null(k < v.size() ? v[k] : std::nan(""));
  };
  for (std::size_t k = 0; k < r.names.size(); ++k) {
    parameters[r.names[k]] = {{"value", at(r.values, k)},
                              {"posterior_mean", at(r.posterior_mean, k)},
                              {"std_error", at(r.std_errors, k)},
                              {"lower_95", at(r.lower_95, k)},
                              {"upper_95", at(r.upper_95, k)},
                              {"lower_68", at(r.lower_68, k)},
                              {"upper_68", at(r.upper_68, k)}};
  }
  nlohmann::json correlation = nlohmann::json::array();
  for (double c : r.correlation) correlation.push_back(finite_or_null(c));
  return {{"status", r.status},
          {"message", r.message},
          {"parameters", parameters},
          {"correlation", correlation},
          {"cost", finite_or_null(r.cost)},
          {"reduced_chi_square", finite_or_null(r.reduced_chi_square)},
          {"consistent_with_noise", r.consistent_with_noise},
          {"discrepancy_scale", r.discrepancy_scale},
          {"emulator_share", r.emulator_share},
          {"rounds", r.rounds},
          {"simulations", r.simulations.size()},
          {"simulations_run", ran},
          {"singular_values", r.singular_values},
          {"wall_time_s", r.wall_time_s},
          {"ranks", ranks},
          {"output", output}};
}

void print_fit(const dem_fit::FitResult& r,
               std::size_t ran,
               const std::string& output,
               int requested_bins) {
  std::cout << "damprig dem fit: " << r.status << " after " << r.rounds << " rounds, "
            << r.simulations.size() << " simulations (" << ran << " run), " << std::fixed
            << std::setprecision(1) << r.wall_time_s << " s\n"
            << std::defaultfloat << std::setprecision(4);
  if (r.status == "budget") {
    std::cout << "  note: the run budget ended the search; the intervals include the emulator's\n"
              << "    variance, " << r.emulator_share << " of the data's over the posterior\n";
  }
  for (const auto& t : r.targets) {
    if (t.bins < static_cast<std::size_t>(requested_bins))
      std::cout << "  note: target '" << t.name << "' is compared in " << t.bins
                << " amplitude bins, not " << requested_bins
                << ": its decays leave no finer bin enough cycles\n";
  }
  const std::size_t dof = r.residual_count - r.names.size();
  if (std::isfinite(r.reduced_chi_square)) {
    std::cout << "  check at the best point (fresh seeds): chi^2/dof " << r.reduced_chi_square
              << " over " << dof << " dof"
              << (r.consistent_with_noise ? ", consistent with the noise\n" : "\n");
  } else {
    std::cout << "  check at the best point: " << r.message << "\n";
  }
  if (r.discrepancy_scale > 1.0) {
    if (!r.consistent_with_noise)
      std::cout << "  warning: the misfit is larger than the noise explains\n";
    std::cout << "  intervals widened by the model-discrepancy factor sqrt(" << r.discrepancy_scale
              << ") = " << std::sqrt(r.discrepancy_scale) << " on the data's sigma\n";
  }
  for (std::size_t k = 0; k < r.names.size(); ++k) {
    std::cout << "  " << r.names[k] << " = " << r.values[k] << ", 95 % interval [" << r.lower_95[k]
              << ", " << r.upper_95[k] << "], 68 % [" << r.lower_68[k] << ", " << r.upper_68[k]
              << "]\n";
  }
  const std::size_t n = r.names.size();
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t b = a + 1; b < n; ++b) {
      std::cout << "  correlation " << r.names[a] << " - " << r.names[b] << ": "
                << std::setprecision(2) << r.correlation[a * n + b] << std::setprecision(4) << "\n";
    }
  }
  std::cout << "  written to " << output << "\n";
}

int run_fit(const FitOptions& options) {
  // Under mpirun every rank reads the same files; rank 0 fits, the others run its simulations.
  std::unique_ptr<MpiRuns> mpi;
  if (started_by_mpirun()) mpi = std::make_unique<MpiRuns>();
  const dem_fit::FitConfig config =
      dem_fit::read_fit_config(options.input, options.results, options.system);
  if (mpi && mpi->rank() != 0) {
    const std::vector<dem_fit::PreparedTarget> targets = dem_fit::prepare_targets(config);
    const dem_fit::TrialSimulator simulator(config, targets, dem_fit::reduction_settings(config));
    mpi->serve(simulator);
    return kSuccess;
  }
  std::vector<fs::path> inputs{options.input, config.results};
  if (!config.system.empty()) inputs.push_back(config.system);
  for (const auto& t : config.targets) inputs.push_back(t.case_file);
  refuse_output_over_inputs({options.output}, inputs);
  check_output_file(options.output);
  if (!options.cache.empty()) {
    // The cache is a folder of its own: FIT.h5 there, or the cache in place of FIT.h5, would be
    // found out only when the fit is written.
    std::error_code ec;
    const fs::path cache = fs::weakly_canonical(options.cache, ec);
    const fs::path output = fs::weakly_canonical(options.output, ec);
    if (cache == output || output.parent_path() == cache) {
      throw CLI::ValidationError(
          "--cache",
          "'" + options.cache + "' is -o's file or its folder; give the cache a folder of its own");
    }
    check_output_folder(options.cache);
  }

  const bool terminal = ::isatty(STDERR_FILENO) != 0;
  std::mutex print;
  dem_fit::FitOptions fit;
  fit.threads = std::max(1, options.threads);
  fit.cache = options.cache;
  if (mpi) fit.runner = mpi->runner();
  fit.estimate = [&](const dem_fit::FitEstimate& e) {
    if (e.slowest_corner_factor > 10.0) {
      std::cerr << "damprig dem fit: warning: a run at the box's slowest corner takes about "
                << std::setprecision(3) << e.slowest_corner_factor
                << " times the time steps of one at the start\n";
    }
    if (!terminal) return;
    std::lock_guard<std::mutex> lock(print);
    std::cerr << "damprig dem fit: at most " << e.runs_planned << " DEM runs of about "
              << std::setprecision(3) << e.seconds_per_run << " s each: about " << std::fixed
              << std::setprecision(0) << e.estimated_wall_s / 60.0 << " min on "
              << (mpi ? mpi->size() - 1 : fit.threads) << (mpi ? " ranks" : " threads") << "\n"
              << std::defaultfloat;
  };
  if (terminal) {
    fit.progress = [&](const dem_fit::FitProgress& p) {
      std::lock_guard<std::mutex> lock(print);
      std::ostringstream line;
      line << "\rdamprig dem fit: " << p.phase;
      if (p.round > 0) line << " round " << p.round;
      line << " [";
      for (std::size_t k = 0; k < p.parameters.size(); ++k)
        line << (k ? " " : "") << std::setprecision(4) << p.parameters[k];
      line << "], " << p.runs_done << " of at most " << p.runs_planned << " runs, "
           << p.runs_running << " running, " << std::fixed << std::setprecision(0) << p.elapsed_s
           << " s, about " << p.left_s << " s left   ";
      std::cerr << line.str() << std::flush;
    };
  }
  const dem_fit::FitResult r = dem_fit::run_fit(config, fit);
  if (terminal) std::cerr << "\n";
  dem_fit::write_fit(options.output, config, r, damprig::version(), damprig::git_commit());

  std::size_t ran = 0;
  for (const auto& s : r.simulations) ran += s.from_cache ? 0 : 1;
  if (r.status == "failed") {
    if (options.json)
      std::cout << fit_json(r, ran, mpi ? mpi->size() : 1, options.output).dump(2) << "\n";
    std::cerr << "damprig: error: " << r.message << " (what ran is in " << options.output << ")\n";
    return kNumericalFailure;
  }
  if (options.json) {
    std::cout << fit_json(r, ran, mpi ? mpi->size() : 1, options.output).dump(2) << "\n";
  } else {
    print_fit(r, ran, options.output, config.residuals.bins);
  }
  return kSuccess;
}

int run_predict(const FitOptions& options) {
  const dem_fit::FitSummary fit = dem_fit::read_fit(options.input);
  const dem_recording::Sweep sweep = dem_recording::read_sweep(options.sweep);
  std::optional<rig::SystemCharacterization> system;
  if (!options.system.empty()) system = rig::read_system(options.system);
  std::optional<rig::ResultsFile> measured;
  if (!options.results.empty()) measured = rig::read_results(options.results);
  std::vector<fs::path> inputs{options.input, options.sweep};
  if (system) inputs.push_back(options.system);
  if (measured) inputs.push_back(options.results);
  for (const auto& c : sweep.cases) inputs.push_back(c);
  refuse_output_over_inputs({options.output}, inputs);
  // The folder is written into: an input inside it could be replaced by a run of the same name.
  {
    std::error_code ec;
    const fs::path folder = fs::weakly_canonical(fs::absolute(options.output), ec);
    for (const auto& input : inputs) {
      const fs::path in = fs::weakly_canonical(fs::absolute(input), ec);
      const auto [f, i] = std::mismatch(folder.begin(), folder.end(), in.begin(), in.end());
      if (f == folder.end()) {
        throw CLI::ValidationError("-o",
                                   "'" + options.output + "' holds the input " + input.string() +
                                       "; write the prediction to a folder of its own");
      }
    }
  }
  check_output_folder(options.output);
  const bool terminal = ::isatty(STDERR_FILENO) != 0;
  dem_fit::PredictionSettings settings;
  settings.draws = options.draws;
  settings.threads = std::max(1, options.threads);
  settings.system = system ? &*system : nullptr;
  settings.measured = measured ? &*measured : nullptr;
  settings.progress = [terminal](std::size_t done, std::size_t total) {
    if (terminal)
      std::cerr << "\rdamprig dem predict: " << done << " of " << total << " runs" << std::flush;
  };
  const dem_fit::Prediction p = dem_fit::predict(options.input,
                                                 fit,
                                                 sweep,
                                                 options.output,
                                                 settings,
                                                 damprig::version(),
                                                 damprig::git_commit());
  if (terminal) std::cerr << "\n";
  const fs::path manifest = fs::path(options.output) / "campaign.toml";
  const fs::path bands = fs::path(options.output) / "prediction.h5";
  if (options.json) {
    nlohmann::json keys = nlohmann::json::object();
    for (std::size_t k = 0; k < fit.names.size(); ++k) {
      for (const auto& key : fit.keys[k]) keys[key] = fit.values[k];
    }
    nlohmann::json curves = nlohmann::json::array();
    for (const auto& c : p.curves) {
      curves.push_back({{"configuration", c.configuration},
                        {"rotation_speed_rev_s", c.rotation_speed_rev_s},
                        {"runs", c.runs},
                        {"failed_runs", c.failed_runs},
                        {"measured_decays", c.measured_decays},
                        {"error", c.error}});
    }
    nlohmann::json report = {{"runs", p.recordings.size()},
                             {"manifest", manifest.string()},
                             {"prediction", bands.string()},
                             {"parameters", keys},
                             {"curves", curves}};
    if (measured) report["coverage"] = {{"bins", p.measured_bins}, {"inside", p.inside}};
    std::cout << report.dump(2) << "\n";
  } else {
    std::cout << "damprig dem predict: " << p.recordings.size() << " runs at the best point, "
              << options.draws << " posterior draws per case and speed; " << manifest.string()
              << ", " << bands.string() << "\n";
    for (const auto& c : p.curves) {
      if (!c.error.empty())
        std::cout << "  " << c.configuration << " at " << c.rotation_speed_rev_s
                  << " rev/s: " << c.error << "\n";
    }
    if (measured) {
      std::cout << "  measured bins inside the 95 % band: " << p.inside << " of " << p.measured_bins
                << "\n";
    }
  }
  return kSuccess;
}

}  // namespace

void register_dem_fit_commands(CLI::App& dem, int& exit_code) {
  auto options = std::make_shared<FitOptions>();
  CLI::App* fit = dem.add_subcommand(
      "fit", "Fit the DEM's contact parameters to measured decays (docs/dem-fit.md)");
  fit->add_option("FIT", options->input, "FIT.toml: results, targets, parameters (docs/dem-fit.md)")
      ->required();
  fit->add_option(
         "-o,--output",
         options->output,
         "FIT.h5: fitted parameters, standard errors, correlations, every simulation (SI units)")
      ->required();
  fit->add_option("--threads", options->threads, "DEM runs in parallel (one run per thread)")
      ->check(CLI::Range(1, 256));
  fit->add_option(
      "--results", options->results, "RESULTS.h5 to fit instead of the one FIT.toml names");
  fit->add_option("--system",
                  options->system,
                  "SYSTEM.h5 (damprig characterize) instead of the one FIT.toml names");
  fit->add_option("--cache",
                  options->cache,
                  "Folder keeping every DEM run (a repeated or resumed fit reuses them)");
  fit->add_flag("--json", options->json, std::string("Print the result as JSON: ") + kFitJsonKeys);
  fit->callback([options, &exit_code] { exit_code = run_fit(*options); });

  auto predict_options = std::make_shared<FitOptions>();
  CLI::App* predict =
      dem.add_subcommand("predict", "Run a sweep's cases with the parameters of a FIT.h5");
  predict->add_option("FIT", predict_options->input, "FIT.h5 of damprig dem fit")->required();
  predict
      ->add_option(
          "SWEEP", predict_options->sweep, "SWEEP.toml: cases and rotation_speeds_rev_s [rev/s]")
      ->required();
  predict
      ->add_option("-o,--output", predict_options->output, "Folder for the runs and campaign.toml")
      ->required();
  predict->add_option("--threads", predict_options->threads, "Runs in parallel")
      ->check(CLI::Range(1, 256));
  predict->add_option("--system",
                      predict_options->system,
                      "SYSTEM.h5 of damprig characterize: m_e, f_n and zeta of each run at its "
                      "speed (default: the cases' beams)");
  predict->add_option("--results",
                      predict_options->results,
                      "RESULTS.h5 of the held-out measurement: its decays give the bins and are "
                      "counted inside or outside the band");
  predict
      ->add_option("--draws",
                   predict_options->draws,
                   "Posterior draws (one run each) per case and speed for the 95 % band")
      ->check(CLI::Range(3, 1000))
      ->capture_default_str();
  predict->add_flag("--json",
                    predict_options->json,
                    "Print runs, manifest, prediction, parameters, curves (configuration, "
                    "rotation_speed_rev_s, runs, failed_runs, measured_decays, error) and, with "
                    "--results, coverage (bins, inside) as JSON");
  predict->callback([predict_options, &exit_code] { exit_code = run_predict(*predict_options); });
}

}  // namespace damprig::tools
