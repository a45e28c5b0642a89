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
};

nlohmann::json finite_or_null(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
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
  if (!options.cache.empty()) check_output_folder(options.cache);

  const bool terminal = ::isatty(STDERR_FILENO) != 0;
  std::mutex print;
  dem_fit::FitOptions fit;
  fit.threads = std::max(1, options.threads);
  fit.cache = options.cache;
  if (mpi) fit.runner = mpi->runner();
  if (terminal) {
    fit.progress = [&](const dem_fit::FitProgress& p) {
      std::lock_guard<std::mutex> lock(print);
      std::ostringstream line;
      line << "\rdamprig dem fit: " << p.phase;
      if (p.phase == "solve" || p.phase == "uncertainty")
        line << " iteration " << p.iteration << ", cost " << std::setprecision(4) << p.cost;
      line << " [";
      for (std::size_t k = 0; k < p.parameters.size(); ++k)
        line << (k ? " " : "") << std::setprecision(4) << p.parameters[k];
      line << "], " << p.simulations_done << " runs done, " << p.simulations_running << " running, "
           << std::fixed << std::setprecision(0) << p.elapsed_s << " s   ";
      std::cerr << line.str() << std::flush;
    };
  }
  const dem_fit::FitResult r = dem_fit::run_fit(config, fit);
  if (terminal) std::cerr << "\n";
  dem_fit::write_fit(options.output, config, r, damprig::version(), damprig::git_commit());

  std::size_t ran = 0;
  for (const auto& s : r.simulations) ran += s.from_cache ? 0 : 1;
  if (options.json) {
    nlohmann::json parameters = nlohmann::json::object();
    for (std::size_t k = 0; k < r.names.size(); ++k) {
      parameters[r.names[k]] = {{"value", r.values[k]},
                                {"std_error", finite_or_null(r.std_errors[k])}};
      if (!r.seed_scatter.empty()) {
        parameters[r.names[k]]["seed_scatter"] = r.seed_scatter[k];
        parameters[r.names[k]]["uncertainty"] =
            finite_or_null(std::hypot(r.std_errors[k], r.seed_scatter[k]));
      }
    }
    const nlohmann::json report = {{"status", r.status},
                                   {"parameters", parameters},
                                   {"cost", r.cost},
                                   {"reduced_chi_square", r.reduced_chi_square},
                                   {"consistent_with_noise", r.consistent_with_noise},
                                   {"iterations", r.iterations},
                                   {"simulations", r.simulations.size()},
                                   {"simulations_run", ran},
                                   {"singular_values", r.singular_values},
                                   {"wall_time_s", r.wall_time_s},
                                   {"ranks", mpi ? mpi->size() : 1},
                                   {"output", options.output}};
    std::cout << report.dump(2) << "\n";
  } else {
    std::cout << "damprig dem fit: " << r.status << " after " << r.iterations
              << " iterations, cost " << r.cost << " (reduced chi-square " << r.reduced_chi_square
              << "), " << r.simulations.size() << " simulations (" << ran << " run), " << std::fixed
              << std::setprecision(1) << r.wall_time_s << " s\n"
              << std::defaultfloat << std::setprecision(4);
    if (!r.consistent_with_noise) {
      std::cout << "  warning: the misfit is larger than the noise explains (a local minimum, or "
                   "the model misses the "
                   "data); the errors below say little\n";
    }
    std::cout << "  singular values of the whitened Jacobian:";
    for (double v : r.singular_values) std::cout << " " << v;
    std::cout << "\n";
    for (std::size_t k = 0; k < r.names.size(); ++k) {
      std::cout << "  " << r.names[k] << " = " << r.values[k];
      if (r.seed_scatter.empty()) {
        std::cout << " +- " << r.std_errors[k] << " (standard error)";
      } else {
        std::cout << " +- " << std::hypot(r.std_errors[k], r.seed_scatter[k]) << " (standard error "
                  << r.std_errors[k] << ", seed scatter " << r.seed_scatter[k] << ")";
      }
      std::cout << "\n";
    }
    std::cout << "  written to " << options.output << "\n";
  }
  return kSuccess;
}

int run_predict(const FitOptions& options) {
  const auto fitted = dem_fit::read_fitted_keys(options.input);
  const dem_recording::Sweep sweep = dem_recording::read_sweep(options.sweep);
  std::optional<rig::SystemCharacterization> system;
  if (!options.system.empty()) system = rig::read_system(options.system);
  std::vector<fs::path> inputs{options.input, options.sweep};
  if (system) inputs.push_back(options.system);
  for (const auto& c : sweep.cases) inputs.push_back(c);
  refuse_output_over_inputs({options.output}, inputs);
  check_output_folder(options.output);
  auto runs = dem_recording::sweep_runs(sweep, options.output);
  for (auto& run : runs) {
    // The beam at each speed from the system characterisation when given: no number typed twice.
    if (system)
      dem_fit::apply_system_beam(run.c, *system, options.system + " for " + run.c.source.string());
    const dem::DemCase base = run.c;
    for (const auto& [key, value] : fitted) dem_fit::apply_parameter(run.c, key, value, base);
    try {
      dem::validate_dem_case(run.c);
    } catch (const Error& e) {
      throw Error(message(options.input,
                          ": the fitted parameters do not fit ",
                          run.c.source.string(),
                          ": ",
                          e.what()));
    }
  }
  fs::create_directories(options.output);
  const bool terminal = ::isatty(STDERR_FILENO) != 0;
  dem_recording::run_sweep(runs,
                           std::max(1, options.threads),
                           damprig::version(),
                           damprig::git_commit(),
                           [terminal](std::size_t done, std::size_t total) {
                             if (terminal)
                               std::cerr << "\rdamprig dem predict: " << done << " of " << total
                                         << " runs" << std::flush;
                           });
  if (terminal) std::cerr << "\n";
  const fs::path manifest = dem_recording::write_campaign_manifest(sweep, runs, options.output);
  if (options.json) {
    nlohmann::json keys = nlohmann::json::object();
    for (const auto& [key, value] : fitted) keys[key] = value;
    std::cout << nlohmann::json(
                     {{"runs", runs.size()}, {"manifest", manifest.string()}, {"parameters", keys}})
                     .dump(2)
              << "\n";
  } else {
    std::cout << "damprig dem predict: " << runs.size() << " runs with the fitted parameters; "
              << manifest.string() << "\n";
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
  fit->add_flag("--json",
                options->json,
                "Print status, parameters (value, std_error), cost, iterations as JSON");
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
  predict->add_flag(
      "--json", predict_options->json, "Print the runs, the manifest and the parameters as JSON");
  predict->callback([predict_options, &exit_code] { exit_code = run_predict(*predict_options); });
}

}  // namespace damprig::tools
