// Shared plumbing of the damprig subcommands: exit codes, signal input options, provenance and
// output files. No physics here.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "damprig/core/output_file.hpp"
#include "damprig/reduce/free_decay.hpp"
#include "damprig/reduce/signal_table.hpp"

namespace damprig::tools {

// Exit codes of every subcommand (documented in the README).
enum ExitCode : int {
  kSuccess = 0,
  kBadUsage = 1,          // the command line is wrong
  kBadInput = 2,          // an input file is missing, malformed or inconsistent
  kNumericalFailure = 3,  // the analysis ran but found no usable result (e.g. no decay found)
};

// The FILE argument and the options that say how to read a signal from it.
// The signal a command analyses: a column of a text/CSV file, or a channel of a recording (an
// HDF5 file in the recording format, told apart by its content).
struct SignalInput {
  std::string path;
  std::string column;
  std::string channel;
  std::optional<double> sample_rate_hz;
  double time_unit_s = 1.0;

  void add_options(CLI::App& command);
  // Reads and checks the file; throws damprig::Error with the file name and line, or, for a
  // recording, naming the channels it holds when the one asked for is not among them.
  reduce::SampledSignal load() const;
  // After load(): the channel's quantity as the recording names it ("acceleration",
  // "tip_displacement", ...; "" for a text file) and its unit.
  mutable std::string quantity;
  mutable std::string unit;
};

// --time-unit s|ms|us: the unit of a text file's time column, as seconds per unit.
void add_time_unit_option(CLI::App& command, double& time_unit_s);

// The analysis quantity a recording's channel quantity means (velocity and acceleration as
// themselves, every other motion as a displacement), or nothing for "".
std::optional<reduce::SignalQuantity> analysis_quantity(const std::string& channel_quantity);

// Provenance block: tool version, commit, command, input files with SHA-256, parameters.
nlohmann::json provenance(const std::string& command,
                          const std::vector<std::string>& inputs,
                          const nlohmann::json& parameters);

// The same as '#' comment lines for the head of a CSV file.
std::string provenance_comment(const nlohmann::json& provenance);

// Refuses (CLI::ValidationError: exit 1, before any work) an output path that names one of the
// input files, the same file by another name included.
void refuse_output_over_inputs(const std::vector<std::string>& outputs,
                               const std::vector<std::filesystem::path>& inputs);

// A number option's check: finite and within [low, high] (above `low` when `above_low`), the
// message naming the range and the unit. CLI11's own number checks let NaN through (a NaN speed
// reached the beam model's eigenproblem, a NaN window an internal check) and printed an open bound
// as 1.8e308 written out in full.
CLI::Validator finite_number(double low,
                             double high,
                             const std::string& unit,
                             bool above_low = false);
// The same from `low` up: a finite number >= low (> low when `above_low`).
CLI::Validator finite_number_from(double low, const std::string& unit, bool above_low = false);

// Checks, before any work, that `file` can be written: not a folder, in a folder that exists and is
// writable. Throws damprig::Error naming the path.
void check_output_file(const std::filesystem::path& file);

// The same for an output folder: not a file, writable where it exists, creatable where it does not.
void check_output_folder(const std::filesystem::path& folder);

// Writes text output to `path` atomically, or to standard output when `path` is empty.
void write_output(const std::string& path, const std::function<void(std::ostream&)>& write);

// Shortest decimal form that reads back to the same double (damprig/core/output_file.hpp).
using damprig::format_number;

// Registration of each subcommand; exit_code receives the command's outcome.
void register_hilbert_command(CLI::App& app, int& exit_code);
void register_hvd_command(CLI::App& app, int& exit_code);
void register_decay_command(CLI::App& app, int& exit_code);
void register_synth_command(CLI::App& app, int& exit_code);
void register_calibrate_command(CLI::App& app, int& exit_code);
void register_beam_command(CLI::App& app, int& exit_code);
void register_reduce_command(CLI::App& app, int& exit_code);
void register_plot_command(CLI::App& app, int& exit_code);
void register_report_command(CLI::App& app, int& exit_code);
void register_import_command(CLI::App& app, int& exit_code);
void register_characterize_command(CLI::App& app, int& exit_code);
void register_dem_command(CLI::App& app, int& exit_code);
void register_dem_fit_commands(CLI::App& dem, int& exit_code);  // under `damprig dem`

}  // namespace damprig::tools
