// damprig calibrate static CAL.csv -o CAL.json: static strain-gauge calibration.
#include <iostream>
#include <memory>

#include "cli_support.hpp"
#include "damprig/rig/strain_calibration.hpp"

namespace damprig::tools {
namespace {

struct CalibrateOptions {
  std::string input;
  std::string output;
  bool json = false;
};

int run_calibrate(const CalibrateOptions& options) {
  const rig::StaticCalibration c = rig::calibrate_from_file(options.input);
  nlohmann::json report = {{"gain_m_per_v", c.gain_m_per_v},
                           {"offset_m", c.offset_m},
                           {"gain_standard_error_m_per_v", c.gain_standard_error_m_per_v},
                           {"offset_standard_error_m", c.offset_standard_error_m},
                           {"r_squared", c.r_squared},
                           {"residual_std_m", c.residual_std_m},
                           {"hysteresis_fraction", c.hysteresis_fraction},
                           {"nonlinearity_fraction", c.nonlinearity_fraction},
                           {"nonlinear", c.nonlinear},
                           {"points", c.points},
                           {"warnings", c.warnings}};
  report["provenance"] = provenance("calibrate static", {options.input}, nlohmann::json::object());
  write_output(options.output, [&](std::ostream& out) { out << report.dump(2) << '\n'; });
  for (const auto& w : c.warnings) std::cerr << "damprig calibrate: warning: " << w << "\n";
  if (options.json) {
    std::cout << report.dump(2) << '\n';
  } else {
    std::cout << "damprig calibrate static: " << options.input << "\n  gain " << c.gain_m_per_v
              << " m/V (+- " << c.gain_standard_error_m_per_v << "), offset " << c.offset_m
              << " m, R^2 " << c.r_squared << ", hysteresis " << 100.0 * c.hysteresis_fraction
              << " % of full scale\n  written to " << options.output << "\n";
  }
  return kSuccess;
}

}  // namespace

void register_calibrate_command(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<CalibrateOptions>();
  CLI::App* calibrate = app.add_subcommand("calibrate", "Strain-gauge calibration");
  calibrate->require_subcommand(1);
  CLI::App* statics =
      calibrate->add_subcommand("static",
                                "Static calibration: CAL.csv with columns tip_displacement_m [m], "
                                "bridge_voltage_v [V], in the order measured");
  statics->add_option("CAL", options->input, "Calibration points (CSV)")->required();
  statics
      ->add_option("-o,--output",
                   options->output,
                   "CAL.json: gain_m_per_v [m/V], offset_m [m], r_squared, ...")
      ->required();
  statics->add_flag("--json", options->json, "Print the result as JSON");
  statics->callback([options, &exit_code] {
    refuse_output_over_inputs({options->output}, {options->input});
    exit_code = run_calibrate(*options);
  });
}

}  // namespace damprig::tools
