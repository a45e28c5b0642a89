// damprig characterize CAMPAIGN.toml -o SYSTEM.h5: beam plus empty container against rotation
// speed.
#include <iostream>
#include <memory>
#include <thread>

#include "cli_support.hpp"
#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"
#include "damprig/rig/campaign.hpp"
#include "damprig/rig/recording.hpp"
#include "damprig/rig/reduction.hpp"
#include "damprig/rig/strain_calibration.hpp"
#include "damprig/rig/system_characterization.hpp"

namespace damprig::tools {
namespace {

struct CharacterizeOptions {
  std::string input;
  std::string output;
  bool json = false;
};

int run_characterize(const CharacterizeOptions& options) {
  const rig::Campaign campaign = rig::read_campaign(options.input);
  {
    std::vector<std::filesystem::path> inputs = {options.input};
    for (const auto& entry : campaign.recordings) inputs.push_back(entry.file);
    refuse_output_over_inputs({options.output}, inputs);
    check_output_file(options.output);
  }
  // Every listed recording must exist, also those this command does not analyse: a campaign with a
  // missing file is a broken campaign.
  {
    std::string missing;
    for (const auto& entry : campaign.recordings) {
      if (!std::filesystem::exists(entry.file))
        missing += (missing.empty() ? "" : ", ") + entry.file.string();
    }
    if (!missing.empty()) throw Error(options.input + ": recording(s) not found: " + missing);
  }
  if (campaign.calibration.empty() || campaign.beam.empty()) {
    throw Error(options.input + ": the manifest must name the calibration and the beam");
  }
  rig::ReductionSettings settings;
  settings.gain_m_per_v = rig::load_calibration(campaign.calibration).gain_m_per_v;
  settings.beam = rig::BeamModel(rig::read_beam_description(campaign.beam));
  // Only the reference runs are needed: the others are skipped by configuration.
  rig::Campaign references = campaign;
  references.recordings.clear();
  for (const auto& entry : campaign.recordings) {
    const std::string name = entry.configuration.empty()
                                 ? rig::configuration_name(rig::read_recording(entry.file))
                                 : entry.configuration;
    if (rig::is_empty_container(name)) references.recordings.push_back(entry);
  }
  if (references.recordings.empty())
    throw Error(options.input + ": no empty-container recordings in the campaign");
  if (references.recordings.size() < campaign.recordings.size()) {
    std::cerr << "damprig characterize: "
              << campaign.recordings.size() - references.recordings.size()
              << " recording(s) with balls not used (the system is characterised from the "
                 "empty-container runs)\n";
  }
  const auto reductions = rig::reduce_campaign(
      references, settings, static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  int failed = 0;
  for (const auto& r : reductions) {
    if (!r.error.empty()) {
      ++failed;
      std::cerr << "damprig characterize: error: " << r.error << "\n";
    }
  }
  const rig::SystemCharacterization system = rig::characterize_system(reductions, *settings.beam);
  // Without a Southwell fit there is no system to write: an existing SYSTEM.h5 stays as it was.
  if (system.status != "ok") {
    std::cerr << "damprig characterize: error: " << options.input << ": " << system.status
              << " (found " << system.points.size() << "); " << options.output << " not written\n";
    return failed > 0 ? kBadInput : kNumericalFailure;
  }
  rig::Metadata meta{
      {"command", std::string("characterize")},
      {"input_0_path", options.input},
      {"input_0_sha256", damprig::sha256_file(options.input)},
      {"method", std::string("equivalent mass from the beam model's modal mass (unit tip)")}};
  rig::write_system(options.output, system, meta);
  nlohmann::json points = nlohmann::json::array();
  for (const auto& p : system.points) {
    points.push_back({{"rotation_speed_rev_s", p.rotation_speed_rev_s},
                      {"natural_frequency_hz", p.natural_frequency_hz},
                      {"damping_ratio", p.damping_ratio},
                      {"equivalent_mass_kg", p.equivalent_mass_kg},
                      {"equivalent_stiffness_n_m", p.equivalent_stiffness_n_m},
                      {"equivalent_damping_n_s_m", p.equivalent_damping_n_s_m},
                      {"decays", p.decays}});
  }
  nlohmann::json report = {{"status", system.status},
                           {"points", points},
                           {"natural_frequency_at_rest_hz", system.natural_frequency_at_rest_hz},
                           {"southwell_coefficient", system.southwell_coefficient},
                           {"southwell_standard_error", system.southwell_standard_error},
                           {"model_southwell_coefficient", system.model_southwell_coefficient}};
  if (options.json) {
    std::cout << report.dump(2) << '\n';
  } else {
    std::cout << "damprig characterize: " << system.points.size()
              << " rotation speeds; f0 = " << system.natural_frequency_at_rest_hz
              << " Hz, Southwell S = " << system.southwell_coefficient << " +- "
              << system.southwell_standard_error << " (beam model "
              << system.model_southwell_coefficient << "); " << options.output << "\n";
  }
  if (failed > 0) return kBadInput;
  return system.status == "ok" ? kSuccess : kNumericalFailure;
}

}  // namespace

void register_characterize_command(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<CharacterizeOptions>();
  CLI::App* command = app.add_subcommand("characterize",
                                         "Beam plus empty container: f_n [Hz], zeta, m_e [kg], k_e "
                                         "[N/m], c_e [N s/m] against Omega, Southwell fit");
  command->add_option("CAMPAIGN", options->input, "CAMPAIGN.toml with empty-container runs")
      ->required();
  command->add_option("-o,--output", options->output, "SYSTEM.h5")->required();
  command->add_flag("--json", options->json, "Print the result as JSON");
  command->callback([options, &exit_code] { exit_code = run_characterize(*options); });
}

}  // namespace damprig::tools
