// damprig dem run CASE.toml -o RUN.h5: the bundled DEM on the rig's procedure; the tip displacement
// is written in the recording format, so that `damprig reduce` reads it unchanged.
#include <unistd.h>

#include <iostream>
#include <memory>

#include "cli_support.hpp"
#include "damprig/dem/dem_case.hpp"
#include "damprig/rig/recording.hpp"

namespace damprig::tools {
namespace {

struct DemOptions {
  std::string input;
  std::string output;
  bool json = false;
};

int run_dem(const DemOptions& options) {
  const dem::DemCase c = dem::read_dem_case(options.input);
  const bool terminal = ::isatty(STDERR_FILENO) != 0;
  const dem::DemRunResult r = dem::run_dem_case(c, [terminal](double fraction) {
    if (terminal) std::cerr << "\rdamprig dem run: " << static_cast<int>(100.0 * fraction) << " %" << std::flush;
  });
  if (terminal) std::cerr << "\n";

  rig::Recording rec;
  rec.sample_rate_hz = r.sample_rate_hz;
  rec.start_time = "1970-01-01T00:00:00Z";
  const std::size_t n = r.tip_displacement_m.size();
  rec.channels.push_back({"tip_displacement", "tip_displacement", "m", r.tip_displacement_m});
  rec.channels.push_back({"speed", "rotation_speed", "rev/s", std::vector<double>(n, c.rotation_speed_rev_s)});
  rec.channels.push_back({"kinetic_energy", "ball_kinetic_energy", "J", r.kinetic_energy_j});
  rec.channels.push_back({"dissipated_energy", "dissipated_energy_since_release", "J", r.dissipated_energy_j});
  const double ball_mass = c.ball_material.density_kg_m3 * 4.0 / 3.0 * 3.14159265358979 * std::pow(0.5 * c.ball_diameter_m, 3);
  rec.metadata = {{"rig_id", std::string("damprig-dem")},
                  {"container_id", c.container_id},
                  {"cavity_diameter_m", c.cavity_diameter_m},
                  {"cavity_depth_m", c.cavity_depth_m},
                  {"ball_diameter_m", c.count > 0 ? c.ball_diameter_m : 0.0},
                  {"ball_material", std::string("steel")},
                  {"fill_mass_kg", c.count * ball_mass},
                  {"radius_m", c.radius_m},
                  {"nominal_rotation_speed_rev_s", c.rotation_speed_rev_s},
                  {"dem_model", std::string(c.model == dem::NormalModel::kHertzMindlin ? "hertz_mindlin" : "linear_spring_dashpot")},
                  {"dem_restitution_ball_ball", c.ball_ball.restitution},
                  {"dem_restitution_ball_wall", c.ball_wall.restitution},
                  {"dem_friction_ball_ball", c.ball_ball.friction},
                  {"dem_friction_ball_wall", c.ball_wall.friction},
                  {"dem_equivalent_mass_kg", c.equivalent_mass_kg},
                  {"dem_natural_frequency_hz", c.natural_frequency_hz},
                  {"dem_damping_ratio", c.damping_ratio},
                  {"dem_time_step_s", r.time_step_s},
                  {"dem_fill_height_m", r.fill_height_m},
                  {"dem_equivalent_layers", r.equivalent_layers},
                  {"dem_release_time_s", static_cast<double>(r.release_index) / r.sample_rate_hz}};
  const auto meta = provenance("dem run", {options.input}, nlohmann::json::object());
  rec.provenance = {{"tool", std::string("damprig dem run")},
                    {"version", meta["version"].get<std::string>()},
                    {"commit", meta["commit"].get<std::string>()},
                    {"case_sha256", meta["inputs"][0]["sha256"].get<std::string>()}};
  rig::write_recording(options.output, rec);
  nlohmann::json report = {{"steps", r.steps},
                           {"time_step_s", r.time_step_s},
                           {"particle_steps_per_second", r.particle_steps_per_second},
                           {"energy_balance_error", r.energy_balance_error},
                           {"wall_time_s", r.wall_time_s},
                           {"balls", c.count},
                           {"fill_height_m", r.fill_height_m},
                           {"equivalent_layers", r.equivalent_layers},
                           {"output", options.output}};
  if (options.json) {
    report["provenance"] = meta;
    std::cout << report.dump(2) << '\n';
  } else {
    std::cout << "damprig dem run: " << r.steps << " steps of " << r.time_step_s << " s, " << r.particle_steps_per_second
              << " particle-steps/s, energy balance error " << r.energy_balance_error << "; " << options.output << "\n";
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
  run->add_option("-o,--output", options->output, "RUN.h5 (recording format: tip_displacement [m], speed [rev/s], energies [J])")
      ->required();
  run->add_flag("--json", options->json, "Print steps, time step, speed and energy balance as JSON");
  run->callback([options, &exit_code] { exit_code = run_dem(*options); });
}

}  // namespace damprig::tools
