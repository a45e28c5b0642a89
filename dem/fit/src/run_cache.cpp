#include "run_cache.hpp"

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"

namespace damprig::dem_fit {
namespace detail {

namespace fs = std::filesystem;

RunCache::RunCache(fs::path folder) : folder_(std::move(folder)) {
  if (folder_.empty()) return;
  std::error_code ec;
  fs::create_directories(folder_, ec);
  if (ec || !fs::is_directory(folder_))
    throw Error(damprig::detail::message(folder_.string(), ": cannot make the cache folder"));
}

std::string exact(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%a", value);
  return buffer;
}

std::string entry_checksum(const std::string& key, const std::string& run_text) {
  return damprig::sha256_text(key + "\n" + run_text);
}

std::optional<SimulatedDecay> RunCache::find(const std::string& key) const {
  if (folder_.empty()) return std::nullopt;
  const fs::path file = folder_ / (key + ".json");
  std::ifstream in(file);
  if (!in) return std::nullopt;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    if (j.at("format") != "damprig-fit-run" || j.at("format_version") != 2 || j.at("key") != key)
      return std::nullopt;
    // An entry whose numbers were changed (by hand, or by a disk) does not match its checksum.
    const std::string run = j.at("run").dump();
    if (j.at("checksum") != entry_checksum(key, run)) return std::nullopt;
    SimulatedDecay s;
    run_from_json(run, s);
    s.key = key;
    s.from_cache = true;
    return s;
  } catch (const std::exception&) {
    return std::nullopt;  // damaged or foreign: run again
  }
}

void RunCache::store(const SimulatedDecay& run) const {
  if (folder_.empty()) return;
  const nlohmann::json body = nlohmann::json::parse(run_to_json(run));
  const nlohmann::json j = {{"format", "damprig-fit-run"},
                            {"format_version", 2},
                            {"key", run.key},
                            {"checksum", entry_checksum(run.key, body.dump())},
                            {"run", body}};
  damprig::write_file_atomically(folder_ / (run.key + ".json"),
                                 [&](std::ostream& out) { out << j.dump() << "\n"; });
}

}  // namespace detail

std::string run_to_json(const SimulatedDecay& run) {
  return nlohmann::json({{"ok", run.ok},
                         {"error", run.error},
                         {"amplitude_m", run.amplitude_m},
                         {"frequency_hz", run.frequency_hz},
                         {"damping_ratio", run.damping_ratio},
                         {"steps", run.steps},
                         {"wall_time_s", run.wall_time_s}})
      .dump();
}

void run_from_json(const std::string& text, SimulatedDecay& s) {
  const nlohmann::json j = nlohmann::json::parse(text);
  s.ok = j.at("ok").get<bool>();
  s.error = j.at("error").get<std::string>();
  s.amplitude_m = j.at("amplitude_m").get<std::vector<double>>();
  s.frequency_hz = j.at("frequency_hz").get<std::vector<double>>();
  s.damping_ratio = j.at("damping_ratio").get<std::vector<double>>();
  s.steps = j.at("steps").get<long>();
  s.wall_time_s = j.at("wall_time_s").get<double>();
  if (s.amplitude_m.size() != s.frequency_hz.size() ||
      s.amplitude_m.size() != s.damping_ratio.size()) {
    throw std::runtime_error("a run's curve columns differ in length");
  }
}

}  // namespace damprig::dem_fit
