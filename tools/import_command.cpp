// damprig import RAW.csv -o REC.h5 --channel strain=COL --channel tacho=COL: DAQ export to
// recording.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include "cli_support.hpp"
#include "damprig/core/error.hpp"
#include "damprig/rig/daq_import.hpp"

namespace damprig::tools {
namespace {

struct ImportOptions {
  std::string input;
  std::string output;
  std::vector<std::string> channels;
  std::optional<double> sample_rate_hz;
  std::vector<std::string> metadata;
  std::string time_variable;
  double time_unit_s = 1.0;
  rig::MatScalarVariables scalars;
  bool list = false;
};

bool is_mat_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char head[6] = {};
  in.read(head, sizeof head);
  return in.gcount() == 6 && std::string(head, 6) == "MATLAB";
}

// --list: what the file holds, so that its channels can be named.
int list_contents(const ImportOptions& options) {
  if (!std::filesystem::exists(options.input)) throw Error(options.input + ": no such file");
  if (is_mat_file(options.input)) {
    std::cout << "damprig import: " << options.input << " (MATLAB) holds\n";
    for (const std::string& line : rig::list_mat_variables(options.input))
      std::cout << "  " << line << "\n";
    return kSuccess;
  }
  const reduce::SignalTable table = reduce::read_signal_table(options.input);
  std::cout << "damprig import: " << options.input << " (text) holds "
            << (table.columns.empty() ? 0 : table.columns.front().size()) << " rows of "
            << table.column_names.size() << " columns\n";
  for (std::size_t k = 0; k < table.column_names.size(); ++k)
    std::cout << "  " << k + 1 << "  " << table.column_names[k] << "\n";
  return kSuccess;
}

int run_import(const ImportOptions& options) {
  if (options.list) return list_contents(options);
  if (options.output.empty()) throw CLI::RequiredError("-o,--output");
  if (options.channels.empty()) throw CLI::RequiredError("--channel");
  std::error_code ec;
  if (std::filesystem::is_regular_file(options.input) &&
      std::filesystem::file_size(options.input, ec) == 0 && !ec) {
    throw Error(options.input + ": the file is empty (0 bytes)");
  }
  std::vector<rig::ChannelSpec> specs;
  for (const std::string& c : options.channels) {
    const auto equals = c.find('=');
    if (equals == std::string::npos || equals == 0 || equals + 1 == c.size()) {
      throw Error(options.input + ": --channel '" + c + "' is not NAME=COLUMN[:UNIT]");
    }
    rig::ChannelSpec spec{c.substr(0, equals), c.substr(equals + 1), ""};
    if (const auto colon = spec.column.find(':'); colon != std::string::npos) {
      spec.unit = spec.column.substr(colon + 1);
      spec.column = spec.column.substr(0, colon);
    }
    specs.push_back(spec);
  }
  // The format by content, not by name (a .MAT, a .dat): a MATLAB file's first bytes say
  // "MATLAB" (v5 and the v7.3 user block alike).
  const bool mat = is_mat_file(options.input);
  if (!mat && !options.time_variable.empty()) {
    throw Error(options.input +
                ": --time names a variable of a MATLAB file; a CSV's time is its first column");
  }
  if (!mat && (!options.scalars.sample_rate.empty() || !options.scalars.speed.empty())) {
    throw Error(options.input +
                ": --sample-rate-var and --speed-var name variables of a MATLAB "
                "file; give a CSV's sample rate with --sample-rate-hz");
  }
  const rig::Recording recording = mat ? rig::import_mat_file(options.input,
                                                              specs,
                                                              options.sample_rate_hz,
                                                              options.time_variable,
                                                              options.metadata,
                                                              options.scalars)
                                       : rig::import_daq_table(options.input,
                                                               specs,
                                                               options.sample_rate_hz,
                                                               options.metadata,
                                                               options.time_unit_s);
  if (!recording.metadata.count("radius_m")) {
    std::cerr << "damprig import: warning: no radius_m given (--set radius_m=...); damprig reduce "
                 "needs it\n";
  }
  rig::write_recording(options.output, recording);
  std::cout << "damprig import: " << recording.channels.size() << " channels, "
            << recording.channels.front().samples.size() << " samples at "
            << recording.sample_rate_hz << " Hz -> " << options.output << "\n";
  return kSuccess;
}

}  // namespace

void register_import_command(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<ImportOptions>();
  CLI::App* command = app.add_subcommand(
      "import", "Convert a DAQ export (text/CSV or MATLAB .mat) into a recording (HDF5)");
  command
      ->add_option(
          "RAW",
          options->input,
          "DAQ export: text/CSV (time [s] in the first column) or MATLAB .mat (v5 or v7.3)")
      ->required();
  command->add_option("-o,--output", options->output, "REC.h5 (required unless --list)");
  command->add_option(
      "--channel",
      options->channels,
      "NAME=COLUMN[:UNIT], e.g. strain=2 (V), tacho=bridge_tacho (V), speed=3 "
      "(rev/s), strain=2:mV "
      "(mV, uV, kV and rpm are converted to V and rev/s); for a .mat file COLUMN is a "
      "variable: name, "
      "struct.field, matrix(K) for its row K, struct(K).field, cell{I,J} (required unless --list)");
  command->add_flag("--list",
                    options->list,
                    "List what RAW holds (a MATLAB file's variables and struct fields with their "
                    "classes and sizes, a CSV's columns) and write nothing");
  command->add_option("--sample-rate-var",
                      options->scalars.sample_rate,
                      "MATLAB file: a scalar variable holding the sample rate [Hz] (fs)");
  command->add_option("--speed-var",
                      options->scalars.speed,
                      "MATLAB file: a scalar variable holding the rotation speed, NAME[:rpm] "
                      "(rev/s unless :rpm), stored as nominal_rotation_speed_rev_s");
  command->add_option(
      "--time",
      options->time_variable,
      "MATLAB file: the variable holding the time [s] (uniform); else give --sample-rate-hz");
  add_time_unit_option(*command, options->time_unit_s);
  command
      ->add_option("--sample-rate-hz",
                   options->sample_rate_hz,
                   "Sample rate [Hz] for files without a time column")
      ->check(finite_number_from(0.0, "Hz", true));
  command->add_option("--set",
                      options->metadata,
                      "Metadata key=value (SI units in the key: radius_m=0.45, "
                      "ball_diameter_m=0.003, container_id=B)");
  command->callback([options, &exit_code] {
    if (!options->list) refuse_output_over_inputs({options->output}, {options->input});
    exit_code = run_import(*options);
  });
}

}  // namespace damprig::tools
