#include "cli_support.hpp"

#include <unistd.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>

#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"
#include "damprig/core/version.hpp"
#include "damprig/rig/recording.hpp"

namespace damprig::tools {

void SignalInput::add_options(CLI::App& command) {
  command
      .add_option("FILE",
                  path,
                  "Signal file: text/CSV (optional header, time [s] in the first column) or a "
                  "recording (REC.h5, docs/recording-format.md)")
      ->required();
  command.add_option("--column",
                     column,
                     "Signal column by header name or 1-based index (default: the second column)");
  command.add_option("--channel",
                     channel,
                     "A recording's channel by name (default: its only motion channel); its "
                     "quantity and unit come with it");
  command
      .add_option("--sample-rate-hz",
                  sample_rate_hz,
                  "Sample rate [Hz]; lets a file hold samples only (one column)")
      ->check(finite_number_from(0.0, "Hz", true));
  add_time_unit_option(command, time_unit_s);
}

void add_time_unit_option(CLI::App& command, double& time_unit_s) {
  const std::map<std::string, double> units = {{"s", 1.0}, {"ms", 1e-3}, {"us", 1e-6}};
  command
      .add_option("--time-unit",
                  time_unit_s,
                  "Unit of the time column: s, ms or us (a logger's microseconds); time steps "
                  "jittered by up to 5 % of their mean are resampled to the mean rate")
      ->transform(CLI::CheckedTransformer(units, CLI::ignore_case))
      ->default_str("s");
}

namespace {

bool is_hdf5(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char head[8] = {};
  in.read(head, sizeof head);
  return in.gcount() == 8 && std::string(head, 8) == "\x89HDF\r\n\x1a\n";
}

// Quantities of channels that are not a motion (the rig's tacho, a speed).
bool is_motion(const std::string& quantity) {
  return quantity != "tacho_voltage" && quantity != "rotation_speed" &&
         quantity != "ball_kinetic_energy" && quantity != "dissipated_energy_since_release";
}

}  // namespace

reduce::SampledSignal SignalInput::load() const {
  quantity.clear();
  unit.clear();
  if (!is_hdf5(path)) {
    if (!channel.empty()) {
      throw CLI::ValidationError("--channel",
                                 path + " is a text signal: choose its column with --column");
    }
    const reduce::SampledSignal s =
        reduce::select_signal(reduce::read_signal_table(path), column, sample_rate_hz, time_unit_s);
    if (s.resampled) {
      std::cerr << "damprig: note: " << path << ": time steps jittered by up to "
                << format_number(100.0 * s.timing_jitter) << " % of their mean; resampled to "
                << format_number(s.sample_rate_hz) << " Hz\n";
    }
    return s;
  }
  if (!column.empty()) {
    throw CLI::ValidationError("--column",
                               path + " is a recording: choose its channel with --channel");
  }
  const rig::Recording rec = rig::read_recording(path);
  const rig::Channel* chosen = nullptr;
  if (!channel.empty()) {
    chosen = &rec.channel(channel);  // names the channels present when it is not one of them
  } else {
    std::string names;
    std::vector<const rig::Channel*> motion;
    for (const auto& c : rec.channels) {
      names += (names.empty() ? "" : ", ") + c.name + " (" + c.quantity + ", " + c.unit + ")";
      if (is_motion(c.quantity)) motion.push_back(&c);
    }
    if (motion.size() != 1) {
      throw Error(damprig::detail::message(path,
                                           ": holds ",
                                           motion.size(),
                                           " motion channels; name one with --channel (channels: ",
                                           names,
                                           ")"));
    }
    chosen = motion.front();
  }
  if (sample_rate_hz && *sample_rate_hz != rec.sample_rate_hz) {
    throw CLI::ValidationError("--sample-rate-hz",
                               path + " is a recording at " + format_number(rec.sample_rate_hz) +
                                   " Hz; its rate is not overridden");
  }
  quantity = chosen->quantity;
  unit = chosen->unit;
  reduce::SampledSignal s;
  s.samples = chosen->samples;
  s.sample_rate_hz = rec.sample_rate_hz;
  s.name = chosen->name;
  return s;
}

std::optional<reduce::SignalQuantity> analysis_quantity(const std::string& q) {
  if (q.empty()) return std::nullopt;
  if (q == "acceleration") return reduce::SignalQuantity::kAcceleration;
  if (q == "velocity") return reduce::SignalQuantity::kVelocity;
  return reduce::SignalQuantity::kDisplacement;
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
    out += "# input " + input["path"].get<std::string>() + " sha256 " +
           input["sha256"].get<std::string>() + "\n";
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
      const bool same = fs::exists(output, error) && fs::exists(input, error) &&
                        fs::equivalent(output, input, error);
      if (same || fs::weakly_canonical(output, error) == fs::weakly_canonical(input, error)) {
        throw CLI::ValidationError(
            "output",
            output + " is the input file " + input.string() +
                ": choose another output (raw recordings are never overwritten)");
      }
    }
  }
}

namespace {

// The nearest folder on the way up from `path` that exists, and whether we may write into it.
bool writable_from(const std::filesystem::path& path) {
  std::filesystem::path existing = path.empty() ? std::filesystem::path(".") : path;
  std::error_code error;
  // A relative name without a folder ("cache") lives in the working folder.
  while (!std::filesystem::exists(existing, error)) {
    if (!existing.has_parent_path() || existing == existing.parent_path()) {
      existing = ".";
      break;
    }
    existing = existing.parent_path();
  }
  return std::filesystem::is_directory(existing, error) && ::access(existing.c_str(), W_OK) == 0;
}

}  // namespace

void check_output_file(const std::filesystem::path& file) {
  namespace fs = std::filesystem;
  std::error_code error;
  if (fs::is_directory(file, error))
    throw Error(file.string() + ": is a folder; an output file is expected");
  const fs::path folder = file.has_parent_path() ? file.parent_path() : fs::path(".");
  if (fs::exists(folder, error) && !fs::is_directory(folder, error)) {
    throw Error(file.string() + ": " + folder.string() + " is not a folder");
  }
  // Files are written into an existing folder (the writers do not create one): refused now, not
  // after the work that the file was to hold.
  if (!fs::exists(folder, error))
    throw Error(file.string() + ": the folder " + folder.string() + " does not exist");
  if (!writable_from(folder))
    throw Error(file.string() + ": cannot write there (the folder is not writable)");
}

void check_output_folder(const std::filesystem::path& folder) {
  namespace fs = std::filesystem;
  std::error_code error;
  if (fs::exists(folder, error) && !fs::is_directory(folder, error)) {
    throw Error(folder.string() + ": is a file; an output folder is expected");
  }
  if (!writable_from(folder)) throw Error(folder.string() + ": cannot write there (not writable)");
}

CLI::Validator finite_number(double low, double high, const std::string& unit, bool above_low) {
  const bool bounded = std::isfinite(high);
  std::string range =
      bounded ? damprig::detail::message(above_low ? "above " : "from ", low, " to ", high)
              : damprig::detail::message(above_low ? "above " : "at least ", low);
  if (!unit.empty()) range += " " + unit;
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        const char* begin = text.data() + (text.rfind('+', 0) == 0 ? 1 : 0);
        const char* end = text.data() + text.size();
        double value = 0.0;
        const auto [ptr, ec] = std::from_chars(begin, end, value);
        if (ec != std::errc() || ptr != end) return "'" + text + "' is not a number";
        if (!std::isfinite(value) || value < low || value > high || (above_low && value == low)) {
          return "'" + text + "' must be a finite number " + range;
        }
        return std::string();
      },
      "FINITE " + range,
      "finite number");
}

CLI::Validator finite_number_from(double low, const std::string& unit, bool above_low) {
  return finite_number(low, std::numeric_limits<double>::infinity(), unit, above_low);
}

void write_output(const std::string& path, const std::function<void(std::ostream&)>& write) {
  if (path.empty()) {
    write(std::cout);
    std::cout.flush();
    return;
  }
  damprig::write_file_atomically(path, write);
}

}  // namespace damprig::tools
