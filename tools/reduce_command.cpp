// damprig reduce (REC.h5 | CAMPAIGN.toml) -o RESULTS.h5: decays, damping curves and damping zones.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <thread>

#include "cli_support.hpp"
#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"
#include "damprig/rig/campaign.hpp"
#include "damprig/rig/damping_zones.hpp"
#include "damprig/rig/results.hpp"
#include "damprig/rig/strain_calibration.hpp"

namespace damprig::tools {
namespace {

struct ReduceOptions {
  std::string input;
  std::string output;
  std::string calibration;
  std::string beam;
  int threads = 0;
  int rotation_orders = 2;
  bool json = false;
};

int run_reduce(const ReduceOptions& options) {
  namespace fs = std::filesystem;
  const fs::path input(options.input);
  rig::Campaign campaign;
  if (input.extension() == ".toml") {
    campaign = rig::read_campaign(input);
  } else {
    if (!fs::exists(input)) throw Error(input.string() + ": no such file");
    campaign.manifest = input;
    campaign.name = input.stem().string();
    campaign.recordings.push_back({input, ""});
  }
  if (!options.calibration.empty()) campaign.calibration = options.calibration;
  if (!options.beam.empty()) campaign.beam = options.beam;
  {
    std::vector<fs::path> inputs = {input, campaign.calibration, campaign.beam};
    for (const auto& entry : campaign.recordings) inputs.push_back(entry.file);
    refuse_output_over_inputs({options.output}, inputs);
    check_output_file(options.output);
  }
  rig::ReductionSettings settings;
  // Without a calibration only recordings of tip displacement (DEM runs) can be reduced; the others
  // report the missing calibration.
  if (!campaign.calibration.empty())
    settings.gain_m_per_v = rig::load_calibration(campaign.calibration).gain_m_per_v;
  settings.rotation_orders = options.rotation_orders;
  if (!campaign.beam.empty()) {
    settings.beam = rig::BeamModel(rig::read_beam_description(campaign.beam));
  } else {
    std::cerr << "damprig reduce: warning: no beam description, so strain recordings are not "
                 "rotation-corrected "
                 "(tip displacement recordings, such as DEM runs, need no correction)\n";
  }
  const int threads = options.threads > 0
                          ? options.threads
                          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const bool terminal = ::isatty(STDERR_FILENO) != 0;
  const auto results = rig::reduce_campaign(
      campaign, settings, threads, [terminal](std::size_t done, std::size_t total) {
        if (terminal)
          std::cerr << "\rdamprig reduce: " << done << "/" << total << " recordings" << std::flush;
      });
  if (terminal) std::cerr << "\n";
  const auto zones = rig::classify_campaign(results);

  std::vector<std::string> inputs{campaign.manifest.string()};
  if (!campaign.calibration.empty()) inputs.push_back(campaign.calibration.string());
  if (!campaign.beam.empty()) inputs.push_back(campaign.beam.string());
  rig::Metadata meta{{"command", std::string("reduce")},
                     {"campaign", campaign.name},
                     {"parameters",
                      nlohmann::json({{"gain_m_per_v", settings.gain_m_per_v},
                                      {"rotation_orders", settings.rotation_orders},
                                      {"noise_floor_factor", settings.noise_floor_factor},
                                      {"threads", threads}})
                          .dump()}};
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    meta["input_" + std::to_string(i) + "_path"] = inputs[i];
    meta["input_" + std::to_string(i) + "_sha256"] = damprig::sha256_file(inputs[i]);
  }
  // When no recording could be read there is nothing to write: an existing RESULTS.h5 stays as it
  // was.
  const bool all_failed =
      std::all_of(results.begin(), results.end(), [](const auto& r) { return !r.error.empty(); });
  if (all_failed) {
    for (const auto& r : results) std::cerr << "damprig reduce: error: " << r.error << "\n";
    std::cerr << "damprig reduce: no recording could be reduced; " << options.output
              << " not written\n";
    return kBadInput;
  }
  rig::write_results(options.output, results, zones, meta);

  int failed = 0;
  nlohmann::json decays = nlohmann::json::array();
  for (const auto& r : results) {
    if (!r.error.empty()) {
      ++failed;
      std::cerr << "damprig reduce: error: " << r.error << "\n";
    }
    for (const auto& d : r.decays) {
      decays.push_back({{"recording", d.recording},
                        {"index", d.index},
                        {"configuration", d.configuration},
                        {"accepted", d.accepted},
                        {"reason", d.reason},
                        {"status", reduce::to_string(d.analysis.status)},
                        {"start_time_s", d.analysis.start_time_s},
                        {"rotation_speed_rev_s", d.rotation_speed_rev_s},
                        {"gamma_r", d.gamma_r},
                        {"release_gamma", d.release_gamma},
                        {"natural_frequency_hz", d.analysis.natural_frequency_hz},
                        {"damping_ratio", d.analysis.damping_ratio},
                        {"damping_ratio_logdec", d.analysis.damping_ratio_logdec},
                        {"damping_ratio_freevib", d.analysis.damping_ratio_freevib},
                        {"cycles", d.curve.size()}});
    }
  }
  nlohmann::json zone_list = nlohmann::json::array();
  for (const auto& z : zones) {
    zone_list.push_back({{"configuration", z.configuration},
                         {"status", z.status},
                         {"transition_gamma_ratio", z.transition_gamma_ratio},
                         {"low_zone_damping_ratio", z.low_zone_damping_ratio},
                         {"high_zone_damping_ratio", z.high_zone_damping_ratio},
                         {"high_zone_limit_gamma_r", z.high_zone_limit_gamma_r},
                         {"low_zone_limit_gamma_r", z.low_zone_limit_gamma_r}});
  }
  if (options.json) {
    std::cout << nlohmann::json(
                     {{"decays", decays}, {"zones", zone_list}, {"failed_recordings", failed}})
                     .dump(2)
              << '\n';
  } else {
    std::size_t accepted = 0;
    for (const auto& d : decays) accepted += d["accepted"].get<bool>() ? 1 : 0;
    std::cout << "damprig reduce: " << results.size() << " recordings, " << decays.size()
              << " decays (" << accepted << " analysed), " << failed
              << " recordings failed; results in " << options.output << "\n";
    for (const auto& z : zones) {
      // A configuration without zones says why, instead of zeros.
      if (z.status != "ok") {
        std::cout << "  " << z.configuration << ": no damping zones (" << z.status << ")\n";
        continue;
      }
      std::cout << "  " << z.configuration
                << ": transition Gamma/Gamma_R = " << z.transition_gamma_ratio
                << ", zeta low/high = " << z.low_zone_damping_ratio << "/"
                << z.high_zone_damping_ratio
                << ", high zone up to Gamma_R = " << z.high_zone_limit_gamma_r
                << ", low zone up to Gamma_R = ";
      if (std::isfinite(z.low_zone_limit_gamma_r)) {
        std::cout << z.low_zone_limit_gamma_r << "\n";
      } else {
        std::cout
            << "not found (no reference run, or the low zone works at every speed measured)\n";
      }
    }
  }
  return failed > 0 ? kBadInput : kSuccess;
}

}  // namespace

void register_reduce_command(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<ReduceOptions>();
  CLI::App* command = app.add_subcommand("reduce",
                                         "Reduce a recording or a campaign: decays, zeta and f_n "
                                         "[Hz] against Gamma and Gamma/Gamma_R, damping zones");
  command->add_option("INPUT", options->input, "REC.h5 or CAMPAIGN.toml")->required();
  command->add_option("-o,--output", options->output, "RESULTS.h5")->required();
  command->add_option(
      "--calibration", options->calibration, "CAL.json (or the calibration CSV) [m/V]");
  command->add_option("--beam", options->beam, "BEAM.toml for the rotation correction (SI units)");
  command->add_option("--threads", options->threads, "Worker threads (default: all cores)")
      ->check(CLI::Range(1, 256));
  command->add_option("--rotation-orders", options->rotation_orders, "Rotation orders removed")
      ->check(CLI::Range(0, 20))
      ->capture_default_str();
  command->add_flag("--json", options->json, "Print decays and zones as JSON");
  command->callback([options, &exit_code] { exit_code = run_reduce(*options); });
}

}  // namespace damprig::tools
