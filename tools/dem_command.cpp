// damprig dem run CASE.toml -o RUN.h5: the bundled DEM on the rig's procedure; the tip displacement
// is written in the recording format, so that `damprig reduce` reads it unchanged, with the energy
// bookkeeping and the particle snapshots beside it (docs/dem-case.md).
// It can save the bed after settling or at the release and start from a saved bed.
// damprig dem sweep SWEEP.toml -o DIR: a case (or several) over rotation speeds, one run per
// thread, and a campaign manifest DIR/campaign.toml for `damprig reduce`. The work is in dem and
// dem_recording; this file parses, calls and prints.
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "cli_support.hpp"
#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"
#include "damprig/core/version.hpp"
#include "damprig/dem/bed_state.hpp"
#include "damprig/dem/procedure.hpp"
#include "damprig/dem/vtk_output.hpp"
#include "damprig/dem_recording/run_recording.hpp"
#include "damprig/dem_recording/sweep.hpp"
#include "damprig/rig/recording.hpp"

namespace damprig::tools {
namespace {

namespace fs = std::filesystem;
using damprig::detail::message;

struct DemOptions {
  std::string input;
  std::string output;
  std::string vtk;
  std::string save_settled;
  std::string save_release;
  std::string from_bed;
  bool json = false;
  int threads = 1;
};

// The bed file's attributes: what made it, and the case's geometry that a run from it must share.
std::map<std::string, dem::BedAttribute> bed_attributes(const dem::DemCase& c,
                                                        const std::string& case_sha256) {
  return {{"tool", std::string("damprig dem run")},
          {"version", std::string(damprig::version())},
          {"commit", std::string(damprig::git_commit())},
          {"case_file", c.source.string()},
          {"case_sha256", case_sha256},
          {"count", static_cast<double>(c.count)},
          {"ball_diameter_m", c.ball_diameter_m},
          {"cavity_diameter_m", c.cavity_diameter_m},
          {"cavity_depth_m", c.cavity_depth_m},
          {"radius_m", c.radius_m},
          {"rotation_speed_rev_s", c.rotation_speed_rev_s},
          {"restitution_ball_ball", c.ball_ball.restitution},
          {"friction_ball_ball", c.ball_ball.friction}};
}

int run_dem(const DemOptions& options) {
  dem::DemCase c = dem::beam_at_speed(dem::read_dem_case(options.input));
  // Where the results go is checked before the simulation, not after it.
  check_output_file(options.output);
  if (!options.vtk.empty()) check_output_folder(options.vtk);
  for (const std::string& bed : {options.save_settled, options.save_release}) {
    if (!bed.empty()) check_output_file(bed);
  }
  c.threads = options.threads;
  std::vector<std::string> inputs = {options.input};
  std::optional<dem::BedState> start;
  const bool from_bed = !options.from_bed.empty();
  if (from_bed) {
    std::map<std::string, dem::BedAttribute> attributes;
    start = dem::load_bed_state(options.from_bed, &attributes);
    // A bed that does not fit the case is refused now, naming the bed file, not after settling.
    dem::check_bed_for_case(c, *start, attributes, options.from_bed);
    inputs.push_back(options.from_bed);
    if (start->stage != dem::BedStage::kInserted && !options.save_settled.empty()) {
      throw Error(message(options.from_bed,
                          ": --save-settled: this bed is already ",
                          dem::bed_stage_name(start->stage)));
    }
  }
  const bool terminal = ::isatty(STDERR_FILENO) != 0;
  const std::string case_sha256 = damprig::sha256_file(options.input);
  dem::BedState at_release;
  dem::DemRunResult r = dem::run_from_bed(
      c,
      start,
      [terminal](const char* phase, double fraction) {
        if (terminal)
          std::cerr << "\rdamprig dem run: " << phase << " " << static_cast<int>(100.0 * fraction)
                    << " %   " << std::flush;
      },
      [&](const dem::BedState& settled) {
        if (!options.save_settled.empty())
          dem::save_bed_state(options.save_settled, settled, bed_attributes(c, case_sha256));
      },
      &at_release);
  if (terminal) std::cerr << "\n";
  const auto meta = provenance("dem run",
                               inputs,
                               {{"threads", options.threads},
                                {"vtk", options.vtk},
                                {"from_bed", options.from_bed},
                                {"save_settled", options.save_settled},
                                {"save_release", options.save_release}});
  // The ParaView files and bed first: if they cannot be written, no RUN.h5 claims a complete run.
  std::string pvd;
  if (!options.vtk.empty()) pvd = dem::write_vtk_series(options.vtk, r.snapshots).string();
  if (!options.save_release.empty())
    dem::save_bed_state(options.save_release, at_release, bed_attributes(c, case_sha256));
  dem_recording::RunProvenance p;
  p.version = damprig::version();
  p.commit = damprig::git_commit();
  p.case_sha256 = case_sha256;
  if (from_bed) {
    p.bed_file = options.from_bed;
    p.bed_sha256 = meta["inputs"][1]["sha256"].get<std::string>();
  }
  rig::write_recording(options.output, dem_recording::run_recording(c, r, p));
  nlohmann::json report = {{"steps", r.steps},
                           {"time_step_s", r.time_step_s},
                           {"particle_steps_per_second", r.particle_steps_per_second},
                           {"energy_balance_error", r.energy_balance_error},
                           {"wall_time_s", r.wall_time_s},
                           {"balls", c.count},
                           {"threads", c.threads},
                           {"fill_height_m", r.fill_height_m},
                           {"equivalent_layers", r.equivalent_layers},
                           {"packing_fraction", r.packing_fraction},
                           {"bulk_packing_fraction", r.bulk_packing_fraction},
                           {"snapshots", r.snapshots.size()},
                           {"record_start_s", r.record_start_time_s},
                           {"release_time_s", r.release_time_s},
                           {"decay_cycles", r.decay_cycles},
                           {"stop_reason", r.stop_reason},
                           {"output", options.output}};
  if (!pvd.empty()) report["vtk"] = pvd;
  if (!options.save_settled.empty()) report["settled_bed"] = options.save_settled;
  if (!options.save_release.empty()) report["release_bed"] = options.save_release;
  if (options.json) {
    report["provenance"] = meta;
    std::cout << report.dump(2) << '\n';
  } else {
    std::cout << "damprig dem run: " << r.steps << " steps of " << r.time_step_s << " s, "
              << r.particle_steps_per_second << " particle-steps/s, ";
    if (c.energy_books) {
      std::cout << "energy balance error " << r.energy_balance_error;
    } else {
      std::cout << "no energy books (energy_books = false)";
    }
    std::cout << "; " << options.output << "\n";
  }
  return kSuccess;
}

int run_sweep(const DemOptions& options) {
  const dem_recording::Sweep sweep = dem_recording::read_sweep(options.input);
  check_output_folder(options.output);
  const auto runs = dem_recording::sweep_runs(sweep, options.output);
  fs::create_directories(options.output);
  const bool terminal = ::isatty(STDERR_FILENO) != 0;
  try {
    dem_recording::run_sweep(runs,
                             std::max(1, options.threads),
                             damprig::version(),
                             damprig::git_commit(),
                             [terminal](std::size_t done, std::size_t total) {
                               if (terminal)
                                 std::cerr << "\rdamprig dem sweep: " << done << " of " << total
                                           << " runs" << std::flush;
                             });
  } catch (const Error& e) {
    if (terminal) std::cerr << "\n";
    throw Error(message(options.input, ": ", e.what()));
  }
  if (terminal) std::cerr << "\n";
  const fs::path manifest = dem_recording::write_campaign_manifest(sweep, runs, options.output);
  nlohmann::json report = {
      {"runs", runs.size()}, {"manifest", manifest.string()}, {"threads", options.threads}};
  if (options.json) {
    std::cout << report.dump(2) << '\n';
  } else {
    std::cout << "damprig dem sweep: " << runs.size() << " runs; " << manifest.string() << "\n";
  }
  return kSuccess;
}

}  // namespace

void register_dem_command(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<DemOptions>();
  CLI::App* dem =
      app.add_subcommand("dem", "The bundled discrete-element model of the particle damper");
  dem->require_subcommand(1);
  CLI::App* run = dem->add_subcommand(
      "run", "Settle, hold, release and record the free decay (docs/dem-case.md)");
  run->add_option("CASE", options->input, "CASE.toml")->required();
  run->add_option("-o,--output",
                  options->output,
                  "RUN.h5 (recording format: tip_displacement [m], speed [rev/s], energies [J]; "
                  "dem/energy and dem/particles [SI units])")
      ->required();
  run->add_option(
      "--vtk", options->vtk, "Folder for ParaView snapshots (.vtp per snapshot and a .pvd series)");
  run->add_option(
         "--threads", options->threads, "OpenMP threads (the result does not depend on them)")
      ->check(CLI::Range(1, 256));
  run->add_option("--save-settled",
                  options->save_settled,
                  "BED.h5: save the bed once it has settled (balls, contact histories; "
                  "docs/dem-case.md, Bed files)");
  run->add_option("--save-release",
                  options->save_release,
                  "BED.h5: save the bed at the instant before the release");
  run->add_option("--from-bed",
                  options->from_bed,
                  "BED.h5: start from a saved bed (settled: ramp, hold and decay; at release: the "
                  "decay) with the "
                  "case's contact parameters and beam")
      ->check(CLI::ExistingFile);
  run->add_flag(
      "--json", options->json, "Print steps, time step, speed and energy balance as JSON");
  run->callback([options, &exit_code] {
    refuse_output_over_inputs(
        {options->output, options->save_settled, options->save_release, options->vtk},
        {options->input, options->from_bed});
    // Two outputs in one file: the later would overwrite the earlier.
    const std::vector<std::pair<const char*, std::string>> outputs = {
        {"-o", options->output},
        {"--save-settled", options->save_settled},
        {"--save-release", options->save_release}};
    for (std::size_t a = 0; a < outputs.size(); ++a) {
      for (std::size_t b = a + 1; b < outputs.size(); ++b) {
        if (outputs[a].second.empty() || outputs[b].second.empty()) continue;
        std::error_code ignored;
        if (fs::weakly_canonical(outputs[a].second, ignored) ==
            fs::weakly_canonical(outputs[b].second, ignored)) {
          throw CLI::ValidationError(outputs[b].first,
                                     outputs[b].second + " is also the file of " +
                                         outputs[a].first + ": each output needs its own file");
        }
      }
    }
    exit_code = run_dem(*options);
  });

  CLI::App* sweep =
      dem->add_subcommand("sweep", "Run cases over rotation speeds and write a campaign manifest");
  sweep
      ->add_option("SWEEP",
                   options->input,
                   "SWEEP.toml: cases, rotation_speeds_rev_s [rev/s] (docs/dem-case.md)")
      ->required();
  sweep
      ->add_option(
          "-o,--output", options->output, "Folder for the runs (RUN.h5 each) and campaign.toml")
      ->required();
  sweep->add_option("--threads", options->threads, "Runs in parallel (one run per thread)")
      ->check(CLI::Range(1, 256));
  sweep->add_flag("--json", options->json, "Print the number of runs and the manifest as JSON");
  sweep->callback([options, &exit_code] { exit_code = run_sweep(*options); });
  register_dem_fit_commands(*dem, exit_code);
}

}  // namespace damprig::tools
