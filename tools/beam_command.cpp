// damprig beam BEAM.toml --rotation-speed-rev-s F: the beam model at one rotation speed.
#include <iostream>
#include <memory>

#include "cli_support.hpp"
#include "damprig/rig/beam_model.hpp"

namespace damprig::tools {
namespace {

struct BeamOptions {
  std::string input;
  double rotation_speed_rev_s = 0.0;
  bool json = false;
};

int run_beam(const BeamOptions& options) {
  const rig::BeamModel model(rig::read_beam_description(options.input));
  const rig::BeamState s = model.at(options.rotation_speed_rev_s);
  const double southwell = model.southwell_coefficient(std::max(5.0, options.rotation_speed_rev_s));
  nlohmann::json report = {{"rotation_speed_rev_s", s.rotation_speed_rev_s},
                           {"natural_frequency_hz", s.natural_frequency_hz},
                           {"strain_to_tip_ratio", s.strain_to_tip_ratio},
                           {"static_tip_offset_m", s.static_tip_offset_m},
                           {"modal_mass_kg", s.modal_mass_kg},
                           {"modal_stiffness_n_m", s.modal_stiffness_n_m},
                           {"southwell_coefficient", southwell}};
  if (options.json) {
    report["provenance"] = provenance(
        "beam", {options.input}, {{"rotation_speed_rev_s", options.rotation_speed_rev_s}});
    std::cout << report.dump(2) << '\n';
  } else {
    std::cout << "damprig beam: " << options.input << " at " << s.rotation_speed_rev_s << " rev/s\n"
              << "  first flapwise frequency  " << s.natural_frequency_hz << " Hz\n"
              << "  strain-to-tip ratio       " << s.strain_to_tip_ratio << "\n"
              << "  static tip offset         " << s.static_tip_offset_m << " m\n"
              << "  Southwell coefficient     " << southwell
              << " (f^2 = f0^2 + S Omega^2, Hz and rev/s)\n";
  }
  return kSuccess;
}

}  // namespace

void register_beam_command(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<BeamOptions>();
  CLI::App* beam = app.add_subcommand(
      "beam", "Rotating-beam model: frequency [Hz], rotation correction, gravity sag [m]");
  beam->add_option("BEAM", options->input, "BEAM.toml (SI units)")->required();
  beam->add_option(
          "--rotation-speed-rev-s", options->rotation_speed_rev_s, "Rotation speed [rev/s]")
      ->check(finite_number_from(0.0, "rev/s"))
      ->capture_default_str();
  beam->add_flag("--json", options->json, "Print the result as JSON");
  beam->callback([options, &exit_code] { exit_code = run_beam(*options); });
}

}  // namespace damprig::tools
