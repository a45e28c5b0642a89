// damprig plot zones RESULTS.h5 -o zones.svg: damping-zone plots rendered by gnuplot from a script
// and a data file written beside the image (so that a user can restyle them); also one decay, the
// system characterisation and a DEM calibration (plot fit). The scripts are written by rig
// (gnuplot_plots.hpp) and dem_fit (fit_plot.hpp); this file reads the inputs and runs gnuplot.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>

#include "cli_support.hpp"
#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"
#include "damprig/dem_fit/calibration.hpp"
#include "damprig/dem_fit/fit_plot.hpp"
#include "damprig/dem_fit/prediction.hpp"
#include "damprig/rig/gnuplot_plots.hpp"
#include "damprig/rig/results.hpp"
#include "damprig/rig/system_characterization.hpp"

namespace damprig::tools {
namespace {

struct PlotOptions {
  std::string input;
  std::string output;
};

int run_plot_decay(const PlotOptions& options, const std::string& id) {
  const rig::GnuplotFiles files =
      rig::write_decay_plot(rig::read_results(options.input), options.input, id, options.output);
  rig::render_gnuplot(files.script);
  std::cout << "damprig plot decay: " << options.output << "\n";
  return kSuccess;
}

int run_plot_system(const PlotOptions& options) {
  const rig::GnuplotFiles files =
      rig::write_system_plot(rig::read_system(options.input), options.output);
  rig::render_gnuplot(files.script);
  std::cout << "damprig plot system: " << options.output << "\n";
  return kSuccess;
}

int run_plot_zones(const PlotOptions& options,
                   const std::string& beside,
                   const std::string& beside_title,
                   const std::string& band) {
  rig::gnuplot_terminal(options.output);  // an unknown image type before any file is read
  const rig::ResultsFile results = rig::read_results(options.input);
  const rig::ZoneResults measured{&results, rig::results_name(results, options.input)};
  std::optional<rig::ResultsFile> other;
  std::optional<rig::ZoneResults> other_set;
  if (!beside.empty()) {
    other = rig::read_results(beside);
    other_set = rig::ZoneResults{
        &*other, beside_title.empty() ? rig::results_name(*other, beside) : beside_title};
  }
  // The prediction's 95 % bands (damprig dem predict), at the speeds where Gamma_R > 0.
  std::vector<rig::ZoneBand> bands;
  if (!band.empty()) bands = dem_fit::zone_bands(dem_fit::read_prediction(band));
  const rig::GnuplotFiles files =
      rig::write_zones_plot(measured, other_set ? &*other_set : nullptr, bands, options.output);
  rig::render_gnuplot(files.script);
  std::cout << "damprig plot zones: " << options.output << " (script " << files.script.string()
            << ", data " << files.data.string() << ")\n";
  return kSuccess;
}

int run_plot_fit(const PlotOptions& options) {
  const rig::GnuplotFiles files =
      dem_fit::write_fit_plot(dem_fit::read_fit(options.input), options.output);
  rig::render_gnuplot(files.script);
  std::cout << "damprig plot fit: " << options.output << " (script " << files.script.string()
            << ", data " << files.data.string() << ")\n";
  return kSuccess;
}

}  // namespace

void register_plot_command(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<PlotOptions>();
  CLI::App* plot =
      app.add_subcommand("plot", "Plots rendered with gnuplot (svg, png or pdf by extension)");
  plot->require_subcommand(1);
  CLI::App* zones = plot->add_subcommand(
      "zones", "Damping ratio against Gamma/Gamma_R and against Gamma_R, with zone limits");
  zones->add_option("RESULTS", options->input, "RESULTS.h5 from damprig reduce")->required();
  zones->add_option("-o,--output", options->output, "Image: .svg, .png or .pdf")->required();
  auto beside = std::make_shared<std::string>();
  zones->add_option(
      "--beside",
      *beside,
      "A second RESULTS.h5 drawn beside the first (open markers, dashed): e.g. the reduced runs of "
      "damprig dem predict beside the measured campaign");
  auto beside_title = std::make_shared<std::string>();
  zones->add_option("--beside-title",
                    *beside_title,
                    "Legend name of the --beside results (default: its campaign's name)");
  auto band = std::make_shared<std::string>();
  zones->add_option("--band",
                    *band,
                    "prediction.h5 of damprig dem predict: its 95 % predictive bands of zeta "
                    "drawn in the Gamma/Gamma_R panels");
  zones->callback([options, beside, beside_title, band, &exit_code] {
    exit_code = run_plot_zones(*options, *beside, *beside_title, *band);
  });

  auto decay_options = std::make_shared<PlotOptions>();
  auto decay_id = std::make_shared<std::string>();
  CLI::App* decay = plot->add_subcommand(
      "decay", "One decay: signal with envelope, backbone f_n(A), damping curve zeta(A)");
  decay->add_option("RESULTS", decay_options->input, "RESULTS.h5 from damprig reduce")->required();
  decay
      ->add_option(
          "--decay", *decay_id, "Decay ID: <recording stem>_decay<k>, e.g. B-4mm_01.40rps_decay1")
      ->required();
  decay->add_option("-o,--output", decay_options->output, "Image: .svg, .png or .pdf")->required();
  decay->callback([decay_options, decay_id, &exit_code] {
    exit_code = run_plot_decay(*decay_options, *decay_id);
  });

  auto system_options = std::make_shared<PlotOptions>();
  CLI::App* system = plot->add_subcommand(
      "system", "f_n, zeta, m_e, k_e, c_e against Omega from damprig characterize");
  system->add_option("SYSTEM", system_options->input, "SYSTEM.h5")->required();
  system->add_option("-o,--output", system_options->output, "Image: .svg, .png or .pdf")
      ->required();
  system->callback([system_options, &exit_code] { exit_code = run_plot_system(*system_options); });

  auto fit_options = std::make_shared<PlotOptions>();
  CLI::App* fit = plot->add_subcommand(
      "fit",
      "Measured against calibrated zeta(A) and f_n(A) per target, the posterior per parameter and "
      "its region for two");
  fit->add_option("FIT", fit_options->input, "FIT.h5 from damprig dem fit")->required();
  fit->add_option("-o,--output", fit_options->output, "Image: .svg, .png or .pdf")->required();
  fit->callback([fit_options, &exit_code] { exit_code = run_plot_fit(*fit_options); });
}

}  // namespace damprig::tools
