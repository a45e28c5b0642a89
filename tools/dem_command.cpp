// damprig dem run CASE.toml -o RUN.h5: the bundled DEM on the rig's procedure; the tip displacement
// is written in the recording format, so that `damprig reduce` reads it unchanged, with the energy
// bookkeeping and the particle snapshots beside it (docs/dem-case.md).
// damprig dem sweep SWEEP.toml -o DIR: a case (or several) over rotation speeds, one run per thread,
// and a campaign manifest DIR/campaign.toml for `damprig reduce`.
#include <algorithm>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <mutex>
#include <numbers>
#include <sstream>
#include <thread>
#include <toml++/toml.h>

#include "cli_support.hpp"
#include "damprig/core/config_keys.hpp"
#include "damprig/dem/dem_case.hpp"
#include "damprig/dem/vtk_output.hpp"
#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"
#include "damprig/rig/recording.hpp"

namespace damprig::tools {
namespace {

namespace fs = std::filesystem;
using damprig::detail::message;

struct DemOptions {
  std::string input;
  std::string output;
  std::string vtk;
  bool json = false;
  int threads = 1;
};

const char* model_name(dem::NormalModel m) {
  return m == dem::NormalModel::kHertzMindlin ? "hertz_mindlin" : "linear_spring_dashpot";
}

const char* rolling_name(dem::RollingModel m) {
  switch (m) {
    case dem::RollingModel::kConstantTorque: return "cdt";
    case dem::RollingModel::kElasticPlastic: return "epsd2";
    default: return "none";
  }
}

// The run as a recording: channels for `damprig reduce`, metadata, energy series and snapshots.
rig::Recording recording_of(const dem::DemCase& c, const dem::DemRunResult& r, const nlohmann::json& meta) {
  rig::Recording rec;
  rec.sample_rate_hz = r.sample_rate_hz;
  rec.start_time = "1970-01-01T00:00:00Z";
  const std::size_t n = r.tip_displacement_m.size();
  rec.channels.push_back({"tip_displacement", "tip_displacement", "m", r.tip_displacement_m});
  rec.channels.push_back({"speed", "rotation_speed", "rev/s", std::vector<double>(n, c.rotation_speed_rev_s)});
  rec.channels.push_back({"kinetic_energy", "ball_kinetic_energy", "J", r.kinetic_energy_j});
  rec.channels.push_back({"dissipated_energy", "dissipated_energy_since_release", "J", r.dissipated_energy_j});
  const double ball_mass = c.ball_material.density_kg_m3 * 4.0 / 3.0 * std::numbers::pi * std::pow(0.5 * c.ball_diameter_m, 3);
  rec.metadata = {{"rig_id", std::string("damprig-dem")},
                  {"container_id", c.container_id},
                  {"cavity_diameter_m", c.cavity_diameter_m},
                  {"cavity_depth_m", c.cavity_depth_m},
                  {"ball_diameter_m", c.count > 0 ? c.ball_diameter_m : 0.0},
                  {"ball_material", std::string("steel")},
                  {"fill_mass_kg", c.count * ball_mass},
                  {"radius_m", c.radius_m},
                  {"nominal_rotation_speed_rev_s", c.rotation_speed_rev_s},
                  {"dem_model", std::string(model_name(c.model))},
                  {"dem_rolling_model", std::string(rolling_name(c.rolling))},
                  {"dem_restitution_ball_ball", c.ball_ball.restitution},
                  {"dem_restitution_ball_wall", c.ball_wall.restitution},
                  {"dem_friction_ball_ball", c.ball_ball.friction},
                  {"dem_friction_ball_wall", c.ball_wall.friction},
                  {"dem_rolling_friction_ball_ball", c.ball_ball.rolling_friction},
                  {"dem_rolling_friction_ball_wall", c.ball_wall.rolling_friction},
                  {"dem_equivalent_mass_kg", c.equivalent_mass_kg},
                  {"dem_natural_frequency_hz", c.natural_frequency_hz},
                  {"dem_damping_ratio", c.damping_ratio},
                  {"dem_time_step_s", r.time_step_s},
                  {"dem_seed", static_cast<double>(c.seed)},
                  {"dem_threads", static_cast<double>(c.threads)},
                  {"dem_fill_height_m", r.fill_height_m},
                  {"dem_equivalent_layers", r.equivalent_layers},
                  {"dem_packing_fraction", r.packing_fraction},
                  {"dem_bulk_packing_fraction", r.bulk_packing_fraction},
                  {"dem_energy_balance_error", r.energy_balance_error},
                  {"dem_release_time_s", static_cast<double>(r.release_index) / r.sample_rate_hz}};
  rec.provenance = {{"tool", std::string("damprig dem run")},
                    {"version", meta["version"].get<std::string>()},
                    {"commit", meta["commit"].get<std::string>()},
                    {"case_sha256", meta["inputs"][0]["sha256"].get<std::string>()}};
  // Energy bookkeeping at every sample, cumulative since the start of the run [J].
  const auto series = [&](const char* name, const char* unit, auto value) {
    std::vector<double> v;
    v.reserve(r.energy.size());
    for (std::size_t k = 0; k < r.energy.size(); ++k) v.push_back(value(k));
    rec.arrays.push_back({"dem/energy", name, unit, {v.size()}, std::move(v)});
  };
  const auto& e = r.energy;
  series("time_s", "s", [&](std::size_t k) { return static_cast<double>(k) / r.sample_rate_hz; });
  series("translational_kinetic_j", "J", [&](std::size_t k) { return e[k].translational_j; });
  series("rotational_kinetic_j", "J", [&](std::size_t k) { return e[k].rotational_j; });
  series("normal_elastic_j", "J", [&](std::size_t k) { return e[k].normal_elastic_j; });
  series("tangential_elastic_j", "J", [&](std::size_t k) { return e[k].tangential_elastic_j; });
  series("rolling_elastic_j", "J", [&](std::size_t k) { return e[k].rolling_elastic_j; });
  series("potential_j", "J", [&](std::size_t k) { return e[k].potential_j; });
  series("beam_kinetic_j", "J", [&](std::size_t k) { return e[k].container_kinetic_j; });
  series("beam_potential_j", "J", [&](std::size_t k) { return e[k].container_potential_j; });
  series("beam_damper_dissipated_j", "J", [&](std::size_t k) { return e[k].container_damper_dissipated_j; });
  for (int part = 0; part < 2; ++part) {
    const std::string who = part == 0 ? "ball_ball_" : "ball_wall_";
    const auto pick = [&, part](std::size_t k) -> const dem::Dissipation& { return part == 0 ? e[k].ball_ball : e[k].ball_wall; };
    series((who + "normal_damping_dissipated_j").c_str(), "J", [&](std::size_t k) { return pick(k).normal_damping_j; });
    series((who + "tangential_damping_dissipated_j").c_str(), "J", [&](std::size_t k) { return pick(k).tangential_damping_j; });
    series((who + "friction_dissipated_j").c_str(), "J", [&](std::size_t k) { return pick(k).friction_j; });
    series((who + "rolling_dissipated_j").c_str(), "J", [&](std::size_t k) { return pick(k).rolling_j; });
  }
  series("granular_temperature_j", "J", [&](std::size_t k) { return r.granular_temperature_j[k]; });
  // Particle snapshots: [snapshot][ball][xyz].
  const std::size_t s = r.snapshots.size(), balls = s > 0 ? r.snapshots.front().balls.size() : 0;
  std::vector<double> time, offset, radius, x, v, w;
  for (const dem::Snapshot& snap : r.snapshots) {
    time.push_back(snap.time_s);
    offset.push_back(snap.container_displacement_m);
    for (const dem::Sphere& b : snap.balls) {
      x.insert(x.end(), b.position_m.data(), b.position_m.data() + 3);
      v.insert(v.end(), b.velocity_m_s.data(), b.velocity_m_s.data() + 3);
      w.insert(w.end(), b.angular_velocity_rad_s.data(), b.angular_velocity_rad_s.data() + 3);
    }
  }
  if (s > 0) {
    for (const dem::Sphere& b : r.snapshots.front().balls) radius.push_back(b.radius_m);
  }
  rec.arrays.push_back({"dem/particles", "time_s", "s", {s}, std::move(time)});
  rec.arrays.push_back({"dem/particles", "container_displacement_m", "m", {s}, std::move(offset)});
  rec.arrays.push_back({"dem/particles", "radius_m", "m", {balls}, std::move(radius)});
  rec.arrays.push_back({"dem/particles", "position_m", "m", {s, balls, 3}, std::move(x)});
  rec.arrays.push_back({"dem/particles", "velocity_m_s", "m/s", {s, balls, 3}, std::move(v)});
  rec.arrays.push_back({"dem/particles", "angular_velocity_rad_s", "rad/s", {s, balls, 3}, std::move(w)});
  return rec;
}

int run_dem(const DemOptions& options) {
  dem::DemCase c = dem::beam_at_speed(dem::read_dem_case(options.input));
  // Where the results go is checked before the simulation, not after it.
  check_output_file(options.output);
  if (!options.vtk.empty()) check_output_folder(options.vtk);
  c.threads = options.threads;
  const bool terminal = ::isatty(STDERR_FILENO) != 0;
  const dem::DemRunResult r = dem::run_dem_case(c, [terminal](double fraction) {
    if (terminal) std::cerr << "\rdamprig dem run: " << static_cast<int>(100.0 * fraction) << " %" << std::flush;
  });
  if (terminal) std::cerr << "\n";
  const auto meta = provenance("dem run", {options.input}, {{"threads", options.threads}, {"vtk", options.vtk}});
  // The ParaView files first: if they cannot be written, no RUN.h5 claims a complete run.
  std::string pvd;
  if (!options.vtk.empty()) pvd = dem::write_vtk_series(options.vtk, r.snapshots).string();
  rig::write_recording(options.output, recording_of(c, r, meta));
  nlohmann::json report = {{"steps", r.steps},
                           {"time_step_s", r.time_step_s},
                           {"particle_steps_per_second", r.particle_steps_per_second},
                           {"energy_balance_error", r.energy_balance_error},
                           {"wall_time_s", r.wall_time_s},
                           {"balls", c.count},
                           {"threads", c.threads},
                           {"fill_height_m", r.fill_height_m},
                           {"equivalent_layers", r.equivalent_layers},
                           {"packing_fraction", r.packing_fraction},
                           {"bulk_packing_fraction", r.bulk_packing_fraction},
                           {"snapshots", r.snapshots.size()},
                           {"output", options.output}};
  if (!pvd.empty()) report["vtk"] = pvd;
  if (options.json) {
    report["provenance"] = meta;
    std::cout << report.dump(2) << '\n';
  } else {
    std::cout << "damprig dem run: " << r.steps << " steps of " << r.time_step_s << " s, " << r.particle_steps_per_second
              << " particle-steps/s, energy balance error " << r.energy_balance_error << "; " << options.output << "\n";
  }
  return kSuccess;
}

// A TOML basic string.
std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (char ch : text) {
    if (ch == '"' || ch == '\\') out += '\\';
    out += ch;
  }
  return out + "\"";
}

// A sweep file: the cases (paths relative to it) and the rotation speeds each is run at.
struct Sweep {
  std::vector<fs::path> cases;
  std::vector<double> speeds_rev_s;
  double southwell = 0.0;       // f_n^2 = f_n0^2 + S Omega^2 (0: the case's frequency at every speed)
  double decay_s = 0.0;         // > 0: overrides the cases' decay_s
  std::string name;
};

Sweep read_sweep(const fs::path& path) {
  if (!fs::exists(path)) throw Error(message(path.string(), ": no such file"));
  toml::table t;
  try {
    t = toml::parse_file(path.string());
  } catch (const toml::parse_error& e) {
    throw Error(message(path.string(), ":", e.source().begin.line, ": ", e.description()));
  }
  static constexpr std::string_view kKeys[] = {"name", "cases", "rotation_speeds_rev_s", "southwell_coefficient", "decay_s"};
  refuse_unknown_keys(t, path.string(), "", kKeys);
  Sweep s;
  s.name = t["name"].value_or(path.stem().string());
  const auto* cases = t["cases"].as_array();
  const auto* speeds = t["rotation_speeds_rev_s"].as_array();
  if (cases == nullptr || cases->empty()) throw Error(message(path.string(), ": 'cases' must list at least one case file"));
  if (speeds == nullptr || speeds->empty()) {
    throw Error(message(path.string(), ": 'rotation_speeds_rev_s' must list at least one speed [rev/s]"));
  }
  for (const auto& node : *cases) {
    const auto file = node.value<std::string>();
    if (!file) throw Error(message(path.string(), ": 'cases' must be file names"));
    const fs::path resolved = fs::path(*file).is_absolute() ? fs::path(*file) : path.parent_path() / *file;
    for (const fs::path& other : s.cases) {
      if (other.stem() == resolved.stem()) {
        throw Error(message(path.string(), ":", node.source().begin.line, ": case ", *file,
                            " is listed twice (or two cases share the name ", resolved.stem().string(), ")"));
      }
    }
    s.cases.push_back(resolved);
  }
  for (const auto& node : *speeds) {
    const auto v = node.value<double>();
    if (!v || !std::isfinite(*v) || *v < 0.0) {
      throw Error(message(path.string(), ": 'rotation_speeds_rev_s' must be non-negative numbers [rev/s]"));
    }
    if (std::find(s.speeds_rev_s.begin(), s.speeds_rev_s.end(), *v) != s.speeds_rev_s.end()) {
      throw Error(message(path.string(), ":", node.source().begin.line, ": rotation speed ", *v,
                          " rev/s is listed twice (its two runs would write one file)"));
    }
    s.speeds_rev_s.push_back(*v);
  }
  s.southwell = t["southwell_coefficient"].value_or(0.0);
  s.decay_s = t["decay_s"].value_or(0.0);
  return s;
}

int run_sweep(const DemOptions& options) {
  const Sweep sweep = read_sweep(options.input);
  check_output_folder(options.output);
  struct Job {
    dem::DemCase c;
    fs::path output;
  };
  std::vector<Job> jobs;
  for (const fs::path& file : sweep.cases) {
    const dem::DemCase base = dem::read_dem_case(file);  // every case is checked before anything runs
    for (double speed : sweep.speeds_rev_s) {
      Job j{base, {}};
      j.c.rotation_speed_rev_s = speed;
      j.c.threads = 1;
      if (sweep.decay_s > 0.0) j.c.decay_s = sweep.decay_s;
      if (base.beam_table.empty()) {
        j.c.natural_frequency_hz = std::sqrt(base.natural_frequency_hz * base.natural_frequency_hz + sweep.southwell * speed * speed);
      } else {
        j.c = dem::beam_at_speed(j.c);  // the case's own table wins over the sweep's Southwell term
      }
      std::ostringstream name;
      name << file.stem().string() << '_' << std::fixed << std::setprecision(2) << std::setw(5) << std::setfill('0') << speed
           << "rps.h5";
      j.output = fs::path(options.output) / name.str();
      jobs.push_back(std::move(j));
    }
  }
  fs::create_directories(options.output);
  const bool terminal = ::isatty(STDERR_FILENO) != 0;
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex lock;
  std::string failure;
  const auto worker = [&] {
    for (std::size_t k = next++; k < jobs.size(); k = next++) {
      try {
        const dem::DemRunResult r = dem::run_dem_case(jobs[k].c);
        const auto meta = provenance("dem sweep", {jobs[k].c.source.string()}, {{"rotation_speed_rev_s", jobs[k].c.rotation_speed_rev_s}});
        rig::write_recording(jobs[k].output, recording_of(jobs[k].c, r, meta));
      } catch (const std::exception& e) {
        const std::lock_guard<std::mutex> guard(lock);
        if (failure.empty()) failure = e.what();
        next = jobs.size();
      }
      const std::size_t finished = ++done;
      if (terminal) {
        const std::lock_guard<std::mutex> guard(lock);
        std::cerr << "\rdamprig dem sweep: " << finished << " of " << jobs.size() << " runs" << std::flush;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < std::max(1, options.threads); ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (terminal) std::cerr << "\n";
  if (!failure.empty()) {
    for (const Job& j : jobs) fs::remove(j.output);  // no partial sweep
    throw Error(message(options.input, ": ", failure));
  }
  // The manifest, named after the sweep; `damprig reduce DIR/campaign.toml` analyses every run.
  const fs::path manifest = fs::path(options.output) / "campaign.toml";
  damprig::write_file_atomically(manifest, [&](std::ostream& out) {
    out << "# DEM sweep written by damprig dem sweep from " << options.input << "\n";
    out << "name = " << quoted(sweep.name) << "\n";
    for (const Job& j : jobs) {
      out << "\n[[recording]]\nfile = " << quoted(j.output.filename().string()) << "\n";
      out << "configuration = " << quoted(j.c.source.stem().string()) << "\n";
    }
  });
  nlohmann::json report = {{"runs", jobs.size()}, {"manifest", manifest.string()}, {"threads", options.threads}};
  if (options.json) {
    std::cout << report.dump(2) << '\n';
  } else {
    std::cout << "damprig dem sweep: " << jobs.size() << " runs; " << manifest.string() << "\n";
  }
  return kSuccess;
}

}  // namespace

void register_dem_command(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<DemOptions>();
  CLI::App* dem = app.add_subcommand("dem", "The bundled discrete-element model of the particle damper");
  dem->require_subcommand(1);
  CLI::App* run = dem->add_subcommand("run", "Settle, hold, release and record the free decay (docs/dem-case.md)");
  run->add_option("CASE", options->input, "CASE.toml")->required();
  run->add_option("-o,--output", options->output,
                  "RUN.h5 (recording format: tip_displacement [m], speed [rev/s], energies [J]; "
                  "dem/energy and dem/particles [SI units])")
      ->required();
  run->add_option("--vtk", options->vtk, "Folder for ParaView snapshots (.vtp per snapshot and a .pvd series)");
  run->add_option("--threads", options->threads, "OpenMP threads (the result does not depend on them)")
      ->check(CLI::Range(1, 256));
  run->add_flag("--json", options->json, "Print steps, time step, speed and energy balance as JSON");
  run->callback([options, &exit_code] {
    refuse_output_over_inputs({options->output}, {options->input});
    exit_code = run_dem(*options);
  });

  CLI::App* sweep = dem->add_subcommand("sweep", "Run cases over rotation speeds and write a campaign manifest");
  sweep->add_option("SWEEP", options->input, "SWEEP.toml: cases, rotation_speeds_rev_s [rev/s] (docs/dem-case.md)")->required();
  sweep->add_option("-o,--output", options->output, "Folder for the runs (RUN.h5 each) and campaign.toml")->required();
  sweep->add_option("--threads", options->threads, "Runs in parallel (one run per thread)")->check(CLI::Range(1, 256));
  sweep->add_flag("--json", options->json, "Print the number of runs and the manifest as JSON");
  sweep->callback([options, &exit_code] { exit_code = run_sweep(*options); });
}

}  // namespace damprig::tools
