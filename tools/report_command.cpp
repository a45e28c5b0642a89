// damprig report RESULTS.h5 [--system SYSTEM.h5] [--fit FIT.h5] [--predict RESULTS.h5] -o DIR:
// the campaign report (rig/campaign_report.hpp), with the calibration's sections (dem_fit).
#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <memory>

#include "cli_support.hpp"
#include "damprig/core/output_file.hpp"
#include "damprig/dem_fit/fit_report.hpp"
#include "damprig/rig/campaign_report.hpp"

namespace damprig::tools {
namespace {

namespace fs = std::filesystem;

struct ReportOptions {
  std::string results;
  std::string system;
  std::string fit;
  std::string predict;
  std::string predict_title = "DEM, calibrated";
  std::string output;
};

int run_report(const ReportOptions& options) {
  // Every input is read and checked before anything is written.
  for (const std::string* p : {&options.results, &options.system, &options.fit, &options.predict})
    if (!p->empty()) require_file(*p);
  rig::CampaignReportInputs in;
  in.results_path = options.results;
  in.results = rig::read_results(options.results);
  if (!options.system.empty()) {
    in.system_path = options.system;
    in.system = rig::read_system(options.system);
  }
  if (!options.fit.empty())
    in.sections.push_back(dem_fit::fit_report_section(dem_fit::read_fit(options.fit), options.fit));
  if (!options.predict.empty()) {
    in.beside_path = options.predict;
    in.beside = rig::read_results(options.predict);
    in.beside_title = options.predict_title;
    // dem predict writes prediction.h5 where the reduced prediction's campaign lies.
    const fs::path bands = fs::path(options.predict).parent_path() / "prediction.h5";
    if (fs::is_regular_file(bands)) {
      const auto curves = dem_fit::read_prediction(bands);
      in.bands = dem_fit::zone_bands(curves);
      in.sections.push_back(dem_fit::prediction_report_section(curves, bands));
    }
  }
  const bool terminal = ::isatty(STDERR_FILENO) != 0;
  rig::CampaignReportOptions settings;
  settings.progress = [terminal](std::size_t done, std::size_t total) {
    if (terminal)
      std::cerr << "\rdamprig report: " << done << "/" << total << " figures" << std::flush;
  };
  const rig::CampaignReportOutcome outcome =
      rig::write_campaign_report(in, options.output, settings);
  if (terminal) std::cerr << "\n";
  std::cout << "damprig report: " << (fs::path(options.output) / "index.html").string() << " ("
            << outcome.figures << " figures, " << outcome.page_bytes / 1024 << " KiB) and "
            << (fs::path(options.output) / "summary.json").string() << "\n";
  return kSuccess;
}

}  // namespace

void register_report_command(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<ReportOptions>();
  CLI::App* report = app.add_subcommand(
      "report",
      "Campaign report: one self-contained HTML page (DIR/index.html) with the decays, their "
      "curves "
      "with 2-sigma bars, the damping zones, the beam and the calibration, and DIR/summary.json");
  report->add_option("RESULTS", options->results, "RESULTS.h5 from damprig reduce")->required();
  report->add_option("--system", options->system, "SYSTEM.h5 from damprig characterize");
  report->add_option("--fit", options->fit, "FIT.h5 from damprig dem fit");
  report->add_option("--predict",
                     options->predict,
                     "RESULTS.h5 of the reduced campaign of damprig dem predict, drawn beside the "
                     "measurement; the prediction.h5 beside it gives the 95 % bands and the "
                     "held-out comparison");
  report->add_option(
      "--predict-title", options->predict_title, "Legend name of the --predict results");
  report
      ->add_option("-o,--output",
                   options->output,
                   "The report's folder (replaced only when it holds a previous report)")
      ->required();
  report->callback([options, &exit_code] { exit_code = run_report(*options); });
}

}  // namespace damprig::tools
