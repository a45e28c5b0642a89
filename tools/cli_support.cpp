#include "cli_support.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"
#include "damprig/core/version.hpp"

namespace damprig::tools {

void SignalInput::add_options(CLI::App& command) {
  command.add_option("FILE", path, "Signal file: text/CSV, optional header, time [s] in the first column")
      ->required();
  command.add_option("--column", column,
                     "Signal column by header name or 1-based index (default: the second column)");
  command.add_option("--sample-rate-hz", sample_rate_hz,
                     "Sample rate [Hz]; lets a file hold samples only (one column)")
      ->check(CLI::PositiveNumber);
}

reduce::SampledSignal SignalInput::load() const {
  return reduce::select_signal(reduce::read_signal_table(path), column, sample_rate_hz);
}

nlohmann::json provenance(const std::string& command,
                          const std::vector<std::string>& inputs,
                          const nlohmann::json& parameters) {
  nlohmann::json files = nlohmann::json::array();
  for (const auto& input : inputs) {
    files.push_back({{"path", input}, {"sha256", damprig::sha256_file(input)}});
  }
  return {{"tool", "damprig"},
          {"version", damprig::version()},
          {"commit", damprig::git_commit()},
          {"command", command},
          {"inputs", files},
          {"parameters", parameters}};
}

std::string provenance_comment(const nlohmann::json& p) {
  std::string out = "# damprig " + p["version"].get<std::string>() + " (commit " +
                    p["commit"].get<std::string>() + ") " + p["command"].get<std::string>() + "\n";
  for (const auto& input : p["inputs"]) {
    out += "# input " + input["path"].get<std::string>() + " sha256 " + input["sha256"].get<std::string>() +
           "\n";
  }
  out += "# parameters " + p["parameters"].dump() + "\n";
  return out;
}

void refuse_output_over_inputs(const std::vector<std::string>& outputs,
                               const std::vector<std::filesystem::path>& inputs) {
  namespace fs = std::filesystem;
  for (const std::string& output : outputs) {
    if (output.empty()) continue;
    for (const fs::path& input : inputs) {
      std::error_code error;
      const bool same = fs::exists(output, error) && fs::exists(input, error) && fs::equivalent(output, input, error);
      if (same || fs::weakly_canonical(output, error) == fs::weakly_canonical(input, error)) {
        throw CLI::ValidationError("output", output + " is the input file " + input.string() +
                                                 ": choose another output (raw recordings are never overwritten)");
      }
    }
  }
}

void write_output(const std::string& path, const std::function<void(std::ostream&)>& write) {
  if (path.empty()) {
    write(std::cout);
    std::cout.flush();
    return;
  }
  damprig::write_file_atomically(path, write);
}

std::string format_number(double value) {
  if (!std::isfinite(value)) return "nan";
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

}  // namespace damprig::tools
