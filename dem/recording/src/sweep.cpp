#include "damprig/dem_recording/sweep.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "damprig/core/config_keys.hpp"
#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"
#include "damprig/core/parallel_jobs.hpp"
#include "damprig/dem_recording/run_recording.hpp"

namespace damprig::dem_recording {
namespace {

namespace fs = std::filesystem;
using damprig::detail::message;

// A TOML basic string.
std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (char ch : text) {
    if (ch == '"' || ch == '\\') out += '\\';
    out += ch;
  }
  return out + "\"";
}

}  // namespace

Sweep read_sweep(const fs::path& path) {
  require_config_file(path);
  toml::table t;
  try {
    t = toml::parse_file(path.string());
  } catch (const toml::parse_error& e) {
    throw Error(message(path.string(), ":", e.source().begin.line, ": ", e.description()));
  }
  static constexpr std::string_view kKeys[] = {
      "name", "cases", "rotation_speeds_rev_s", "southwell_coefficient", "decay_s"};
  refuse_unknown_keys(t, path.string(), "", kKeys);
  Sweep s;
  s.source = path;
  s.name = t["name"].value_or(path.stem().string());
  const auto* cases = t["cases"].as_array();
  const auto* speeds = t["rotation_speeds_rev_s"].as_array();
  if (cases == nullptr || cases->empty())
    throw Error(message(path.string(), ": 'cases' must list at least one case file"));
  if (speeds == nullptr || speeds->empty()) {
    throw Error(
        message(path.string(), ": 'rotation_speeds_rev_s' must list at least one speed [rev/s]"));
  }
  for (const auto& node : *cases) {
    const auto file = node.value<std::string>();
    if (!file) throw Error(message(path.string(), ": 'cases' must be file names"));
    const fs::path resolved =
        fs::path(*file).is_absolute() ? fs::path(*file) : path.parent_path() / *file;
    for (const fs::path& other : s.cases) {
      if (other.stem() == resolved.stem()) {
        throw Error(message(path.string(),
                            ":",
                            node.source().begin.line,
                            ": case ",
                            *file,
                            " is listed twice (or two cases share the name ",
                            resolved.stem().string(),
                            ")"));
      }
    }
    s.cases.push_back(resolved);
  }
  for (const auto& node : *speeds) {
    const auto v = node.value<double>();
    if (!v || !std::isfinite(*v) || *v < 0.0) {
      throw Error(
          message(path.string(), ": 'rotation_speeds_rev_s' must be non-negative numbers [rev/s]"));
    }
    if (std::find(s.speeds_rev_s.begin(), s.speeds_rev_s.end(), *v) != s.speeds_rev_s.end()) {
      throw Error(message(path.string(),
                          ":",
                          node.source().begin.line,
                          ": rotation speed ",
                          *v,
                          " rev/s is listed twice (its two runs would write one file)"));
    }
    s.speeds_rev_s.push_back(*v);
  }
  s.southwell = t["southwell_coefficient"].value_or(0.0);
  if (t.contains("decay_s")) {
    const auto d = t["decay_s"].value<double>();
    if (!d || !std::isfinite(*d) || !(*d > 0.0)) {
      throw Error(message(path.string(),
                          ":",
                          t["decay_s"].node()->source().begin.line,
                          ": 'decay_s' must be a positive number of seconds"));
    }
    s.decay_s = *d;
  }
  return s;
}

std::vector<SweepRun> sweep_runs(const Sweep& sweep, const fs::path& folder) {
  std::vector<SweepRun> runs;
  for (const fs::path& file : sweep.cases) {
    const dem::DemCase base =
        dem::read_dem_case(file);  // every case is checked before anything runs
    for (double speed : sweep.speeds_rev_s) {
      SweepRun j{base, {}};
      j.c.rotation_speed_rev_s = speed;
      j.c.threads = 1;
      if (sweep.decay_s > 0.0) j.c.decay_s = sweep.decay_s;
      if (base.beam_table.empty()) {
        j.c.natural_frequency_hz = std::sqrt(base.natural_frequency_hz * base.natural_frequency_hz +
                                             sweep.southwell * speed * speed);
      } else {
        j.c = dem::beam_at_speed(j.c);  // the case's own table wins over the sweep's Southwell term
      }
      dem::validate_dem_case(j.c);
      std::ostringstream name;
      name << file.stem().string() << '_' << std::fixed << std::setprecision(2) << std::setw(5)
           << std::setfill('0') << speed << "rps.h5";
      j.output = folder / name.str();
      runs.push_back(std::move(j));
    }
  }
  return runs;
}

void run_sweep(const std::vector<SweepRun>& runs,
               int threads,
               const std::string& version,
               const std::string& commit,
               const std::function<void(std::size_t, std::size_t)>& progress) {
  try {
    damprig::run_jobs(
        runs.size(),
        threads,
        [&](std::size_t k) {
          const SweepRun& run = runs[k];
          try {
            const dem::DemRunResult r = dem::run_dem_case(run.c);
            RunProvenance p;
            p.tool = "damprig dem sweep";
            p.version = version;
            p.commit = commit;
            p.case_sha256 = damprig::sha256_file(run.c.source);
            rig::write_recording(run.output, run_recording(run.c, r, p));
          } catch (const std::exception& e) {
            throw Error(message(
                run.c.source.string(), " at ", run.c.rotation_speed_rev_s, " rev/s: ", e.what()));
          }
        },
        progress);
  } catch (...) {
    std::error_code ignored;
    for (const SweepRun& run : runs) fs::remove(run.output, ignored);  // no partial sweep
    throw;
  }
}

fs::path write_campaign_manifest(const Sweep& sweep,
                                 const std::vector<SweepRun>& runs,
                                 const fs::path& folder) {
  // Named after the sweep; `damprig reduce DIR/campaign.toml` analyses every run.
  const fs::path manifest = folder / "campaign.toml";
  damprig::write_file_atomically(manifest, [&](std::ostream& out) {
    out << "# DEM sweep written by damprig dem sweep from " << sweep.source.string() << "\n";
    out << "name = " << quoted(sweep.name) << "\n";
    for (const SweepRun& j : runs) {
      out << "\n[[recording]]\nfile = " << quoted(j.output.filename().string()) << "\n";
      out << "configuration = " << quoted(j.c.source.stem().string()) << "\n";
    }
  });
  return manifest;
}

}  // namespace damprig::dem_recording
