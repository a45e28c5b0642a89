// damprig synth campaign -o DIR: writes the virtual rig's sample campaign (recordings, calibration,
// beam description, manifest).
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <unistd.h>

#include "cli_support.hpp"
#include "damprig/core/output_file.hpp"
#include "damprig/rig/virtual_rig.hpp"

namespace damprig::tools {
namespace {

struct SynthOptions {
  std::string output;
  std::uint64_t seed = 1;
};

void write_beam_toml(const std::filesystem::path& path, const rig::BeamDescription& b) {
  damprig::write_file_atomically(path, [&](std::ostream& out) {
    out << "# Beam description (all SI units), written by damprig synth\n";
    out << "length_m = " << format_number(b.length_m) << "\n";
    out << "hub_radius_m = " << format_number(b.hub_radius_m) << "\n";
    out << "bending_stiffness_n_m2 = " << format_number(b.bending_stiffness_n_m2) << "\n";
    out << "mass_per_length_kg_m = " << format_number(b.mass_per_length_kg_m) << "\n";
    out << "tip_mass_kg = " << format_number(b.tip_mass_kg) << "\n";
    out << "tip_mass_offset_m = " << format_number(b.tip_mass_offset_m) << "\n";
    out << "gauge_position_m = " << format_number(b.gauge_position_m) << "\n";
  });
}

int run_synth(const SynthOptions& options) {
  namespace fs = std::filesystem;
  const fs::path dir(options.output);
  fs::create_directories(dir / "recordings");
  const rig::VirtualCampaign campaign = rig::sample_campaign(options.seed);
  write_beam_toml(dir / "beam.toml", campaign.beam);
  const auto calibration = rig::synthesize_static_calibration(campaign.calibration_gain_m_per_v,
                                                              campaign.bridge_offset_v, 5e-3, 10, 4e-3, 3e-4,
                                                              options.seed);
  damprig::write_file_atomically(dir / "calibration.csv", [&](std::ostream& out) {
    out << "# static calibration at rest, loading then unloading; true gain "
        << format_number(campaign.calibration_gain_m_per_v) << " m/V\n";
    out << "tip_displacement_m,bridge_voltage_v\n";
    for (const auto& [y, v] : calibration) out << format_number(y) << ',' << format_number(v) << '\n';
  });
  const bool terminal = ::isatty(STDERR_FILENO) != 0;
  std::size_t done = 0;
  std::string manifest = "# Sample campaign of the damprig virtual rig\nname = \"virtual rig sample campaign\"\n"
                         "calibration = \"calibration.csv\"\nbeam = \"beam.toml\"\n";
  for (const auto& run : campaign.runs) {
    rig::Recording recording = rig::synthesize_recording(campaign.beam, run.pd, run.test);
    rig::write_recording(dir / run.file, recording);
    manifest += "\n[[recording]]\nfile = \"" + run.file + "\"\n";
    if (terminal) std::cerr << "\rdamprig synth: " << ++done << "/" << campaign.runs.size() << " recordings" << std::flush;
  }
  if (terminal) std::cerr << "\n";
  damprig::write_file_atomically(dir / "campaign.toml", [&](std::ostream& out) { out << manifest; });
  std::cout << "damprig synth: " << campaign.runs.size() << " recordings, calibration.csv, beam.toml and campaign.toml in "
            << dir.string() << "\n";
  return kSuccess;
}

}  // namespace

void register_synth_command(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<SynthOptions>();
  CLI::App* synth = app.add_subcommand("synth", "Synthetic recordings from the virtual rig (known truth)");
  CLI::App* campaign = synth->add_subcommand("campaign", "Write the sample campaign into a folder");
  synth->require_subcommand(1);
  campaign->add_option("-o,--output", options->output, "Output folder")->required();
  campaign->add_option("--seed", options->seed, "Noise seed (same seed, same files)")->capture_default_str();
  campaign->callback([options, &exit_code] { exit_code = run_synth(*options); });
}

}  // namespace damprig::tools
