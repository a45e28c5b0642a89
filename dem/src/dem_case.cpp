#include "damprig/dem/dem_case.hpp"

#include <toml++/toml.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <optional>
#include <random>
#include <span>
#include <string_view>

#include "damprig/core/config_keys.hpp"
#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"

namespace damprig::dem {
namespace {

using damprig::detail::message;
constexpr double kPi = std::numbers::pi;

// Limits of a case: beyond them a run is a mistake (2e9 balls hung the insertion), not a slow run.
constexpr int kMaxBalls = 100000;
constexpr double kMaxRotationSpeedRevS = 200.0;
// A cam's tip displacement and a shaker's amplitude: beyond a metre the beam is no longer a small-
// deflection SDOF oscillator, and a value near the limit of a double overflows the container's
// motion.
constexpr double kMaxDisplacementM = 1.0;

// The keys of a case file, by table (docs/dem-case.md).
constexpr std::string_view kCaseTables[] = {
    "particles", "walls", "contact", "cavity", "frame", "beam", "procedure"};
constexpr std::string_view kParticleKeys[] = {
    "count", "diameter_m", "density_kg_m3", "youngs_modulus_pa", "poisson_ratio", "seed", "ball"};
constexpr std::string_view kWallKeys[] = {"youngs_modulus_pa", "poisson_ratio", "density_kg_m3"};
constexpr std::string_view kContactKeys[] = {"model",
                                             "restitution_ball_ball",
                                             "restitution_ball_wall",
                                             "friction_ball_ball",
                                             "friction_ball_wall",
                                             "reference_speed_m_s",
                                             "rolling_model",
                                             "rolling_friction_ball_ball",
                                             "rolling_friction_ball_wall"};
constexpr std::string_view kCavityKeys[] = {
    "diameter_m", "depth_m", "axis", "radius_m", "container_id"};
constexpr std::string_view kFrameKeys[] = {"rotation_speed_rev_s", "gravity_m_s2"};
constexpr std::string_view kBeamKeys[] = {"motion",
                                          "equivalent_mass_kg",
                                          "natural_frequency_hz",
                                          "damping_ratio",
                                          "table",
                                          "amplitude_m",
                                          "frequency_hz"};
constexpr std::string_view kProcedureKeys[] = {"settle_max_s",
                                               "settle_kinetic_energy_j",
                                               "release_displacement_m",
                                               "ramp_s",
                                               "hold_min_s",
                                               "hold_max_s",
                                               "decay_s",
                                               "decay_cycles",
                                               "stop_amplitude_m",
                                               "time_step_s",
                                               "time_step_factor",
                                               "output_interval_s",
                                               "snapshot_interval_s",
                                               "energy_books"};
constexpr std::string_view kBallKeys[] = {"position_m", "velocity_m_s", "angular_velocity_rad_s"};
constexpr std::string_view kBeamTableKeys[] = {
    "rotation_speed_rev_s", "equivalent_mass_kg", "natural_frequency_hz", "damping_ratio"};
const std::pair<std::string_view, std::span<const std::string_view>> kCaseKeys[] = {
    {"particles", kParticleKeys},
    {"walls", kWallKeys},
    {"contact", kContactKeys},
    {"cavity", kCavityKeys},
    {"frame", kFrameKeys},
    {"beam", kBeamKeys},
    {"procedure", kProcedureKeys}};

// The cavity's walls, centred at (R, 0, 0) in the beam frame; the vibration axis is z.
Eigen::Vector3d cavity_axis_vector(const DemCase& c) {
  return c.cavity_axis == CavityAxis::kRadial ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitZ();
}

}  // namespace

namespace {

// Explicit balls must start in the cavity and apart: a ball placed in a wall or in another ball
// starts with an overlap whose Hertz energy no procedure dissipates (two balls at one place gave
// NaN). An overlap of up to 1 % of the radius is allowed (a ball started at its static overlap).
void check_explicit_balls(const DemCase& c, const std::string& file) {
  const double r = 0.5 * c.ball_diameter_m, slack = 0.01 * r;
  const Eigen::Vector3d centre(c.radius_m, 0.0, 0.0);
  const Eigen::Vector3d axis = cavity_axis_vector(c);
  for (std::size_t k = 0; k < c.explicit_balls.size(); ++k) {
    const Eigen::Vector3d d = c.explicit_balls[k].position_m - centre;
    const double along = d.dot(axis), across = (d - along * axis).norm();
    if (std::abs(along) > 0.5 * c.cavity_depth_m - r + slack ||
        across > 0.5 * c.cavity_diameter_m - r + slack) {
      throw Error(message(file,
                          ": [[particles.ball]] ",
                          k + 1,
                          " at (",
                          d.x() + c.radius_m,
                          ", ",
                          d.y(),
                          ", ",
                          d.z(),
                          ") m is not inside the cavity (",
                          along,
                          " m along its axis from the centre, at most ",
                          0.5 * c.cavity_depth_m - r,
                          " m; ",
                          across,
                          " m from the axis, at most ",
                          0.5 * c.cavity_diameter_m - r,
                          " m)"));
    }
  }
  // Pairs closer than two radii, found by sweeping along x.
  std::vector<std::size_t> order(c.explicit_balls.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  const auto x = [&](std::size_t k) { return c.explicit_balls[k].position_m.x(); };
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return x(a) < x(b); });
  for (std::size_t i = 0; i < order.size(); ++i) {
    for (std::size_t j = i + 1; j < order.size() && x(order[j]) - x(order[i]) < 2.0 * r; ++j) {
      const double distance =
          (c.explicit_balls[order[i]].position_m - c.explicit_balls[order[j]].position_m).norm();
      if (distance < 2.0 * r - slack) {
        const std::size_t a = std::min(order[i], order[j]) + 1,
                          b = std::max(order[i], order[j]) + 1;
        throw Error(message(file,
                            ": [[particles.ball]] ",
                            a,
                            " and ",
                            b,
                            " overlap: their centres are ",
                            distance,
                            " m apart, less than a diameter (",
                            2.0 * r,
                            " m)"));
      }
    }
  }
}

}  // namespace

SimulationSetup simulation_setup(const DemCase& c) {
  SimulationSetup s;
  s.particle_material = c.ball_material;
  s.wall_material = c.wall_material;
  s.model = c.model;
  s.particle_particle = c.ball_ball;
  s.particle_wall = c.ball_wall;
  s.reference_speed_m_s = c.reference_speed_m_s;
  s.body_acceleration_m_s2 = {0.0, 0.0, -c.gravity_m_s2};
  const Eigen::Vector3d centre(c.radius_m, 0.0, 0.0);
  const Eigen::Vector3d axis = cavity_axis_vector(c);
  s.planes = {{centre - 0.5 * c.cavity_depth_m * axis, axis},
              {centre + 0.5 * c.cavity_depth_m * axis, -axis}};
  s.cylinders = {{centre, axis, 0.5 * c.cavity_diameter_m}};
  s.rotation_speed_rad_s = 2.0 * kPi * c.rotation_speed_rev_s;
  s.rotation_axis = Eigen::Vector3d::UnitZ();
  s.container.motion = ContainerMotion::kFixed;
  s.container.vibration_axis = Eigen::Vector3d::UnitZ();
  s.rolling = c.rolling;
  s.threads = c.threads;
  s.time_step_factor = c.time_step_factor;
  s.energy_books = c.energy_books;
  return s;
}

std::vector<Sphere> insert_balls(const DemCase& c) {
  if (!c.explicit_balls.empty()) return c.explicit_balls;
  const double r = 0.5 * c.ball_diameter_m;
  const double half_depth = 0.5 * c.cavity_depth_m - r, rho_max = 0.5 * c.cavity_diameter_m - r;
  if (half_depth <= 0.0 || rho_max <= 0.0) {
    throw Error(
        message(c.source.string(), ": balls of ", c.ball_diameter_m, " m do not fit the cavity"));
  }
  const Eigen::Vector3d centre(c.radius_m, 0.0, 0.0);
  const Eigen::Vector3d axis = cavity_axis_vector(c);
  const Eigen::Vector3d u = axis.unitOrthogonal(), w = axis.cross(u);
  std::mt19937_64 generator(c.seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<Sphere> balls;
  long attempts = 0;
  while (static_cast<int>(balls.size()) < c.count) {
    if (++attempts > 2000L * c.count + 100000) {
      throw Error(
          message(c.source.string(),
                  ": could place only ",
                  balls.size(),
                  " of ",
                  c.count,
                  " balls without overlap (random insertion jams near a 0.38 packing fraction)"));
    }
    const double a = unit(generator) * rho_max, b = unit(generator) * rho_max,
                 h = unit(generator) * half_depth;
    if (a * a + b * b > rho_max * rho_max) continue;
    const Eigen::Vector3d x = centre + a * u + b * w + h * axis;
    bool free = true;
    for (const Sphere& other : balls)
      free = free && (other.position_m - x).squaredNorm() >= 4.0 * r * r;
    if (!free) continue;
    Sphere s;
    s.radius_m = r;
    s.position_m = x;
    balls.push_back(s);
  }
  return balls;
}

DemCase beam_at_speed(const DemCase& c) {
  if (c.beam_table.empty()) return c;
  const auto& t = c.beam_table;
  const double w = c.rotation_speed_rev_s;
  if (w < t.front().rotation_speed_rev_s || w > t.back().rotation_speed_rev_s) {
    throw Error(message(c.source.string(),
                        ": rotation speed ",
                        w,
                        " rev/s lies outside the [[beam.table]] (",
                        t.front().rotation_speed_rev_s,
                        "-",
                        t.back().rotation_speed_rev_s,
                        " rev/s)"));
  }
  std::size_t k = 0;
  while (k + 2 < t.size() && w > t[k + 1].rotation_speed_rev_s) ++k;
  const BeamPoint& a = t[k];
  const BeamPoint& b = t[std::min(k + 1, t.size() - 1)];
  const double span = b.rotation_speed_rev_s - a.rotation_speed_rev_s;
  const double u = span > 0.0 ? (w - a.rotation_speed_rev_s) / span : 0.0;
  DemCase out = c;
  out.equivalent_mass_kg = a.equivalent_mass_kg + u * (b.equivalent_mass_kg - a.equivalent_mass_kg);
  out.natural_frequency_hz =
      a.natural_frequency_hz + u * (b.natural_frequency_hz - a.natural_frequency_hz);
  out.damping_ratio = a.damping_ratio + u * (b.damping_ratio - a.damping_ratio);
  return out;
}

BedMeasure measure_bed(const DemCase& c, const std::vector<Sphere>& balls) {
  BedMeasure out;
  if (balls.empty()) return out;
  const Eigen::Vector3d axis = cavity_axis_vector(c);
  const Eigen::Vector3d centre(c.radius_m, 0.0, 0.0);
  const double w = 2.0 * kPi * c.rotation_speed_rev_s;
  const Eigen::Vector3d body(w * w * c.radius_m, 0.0, -c.gravity_m_s2);
  const double along = body.dot(axis);
  const Eigen::Vector3d across = body - along * axis;
  if (along == 0.0 && across.norm() == 0.0)
    return out;  // no body force: no floor, nothing to measure
  // The floor is the wall the body force presses the balls onto: an end cap when the force lies
  // more along the axis than across it (a radial cavity at speed), else the side wall (a radial
  // cavity at standstill under gravity, where measuring from an end cap gave a 16 mm cavity's bed
  // of 54 balls 5.3 layers). Heights are measured from the floor along the force; the volume up to
  // a height h is the cap's area times h, or the depth times a circular segment on the side wall.
  const bool on_cap = std::abs(along) >= across.norm();
  const Eigen::Vector3d down = on_cap ? Eigen::Vector3d((along >= 0.0 ? 1.0 : -1.0) * axis)
                                      : Eigen::Vector3d(across.normalized());
  const double to_floor = on_cap ? 0.5 * c.cavity_depth_m : 0.5 * c.cavity_diameter_m;
  const double radius = 0.5 * c.cavity_diameter_m;
  const auto volume_below = [&](double h) {
    if (on_cap) return 0.25 * kPi * c.cavity_diameter_m * c.cavity_diameter_m * h;
    const double u = std::clamp(h, 0.0, 2.0 * radius);
    return c.cavity_depth_m * (radius * radius * std::acos((radius - u) / radius) -
                               (radius - u) * std::sqrt(2.0 * radius * u - u * u));
  };
  double sum = 0.0, solid = 0.0;
  std::vector<double> height;
  for (const Sphere& s : balls) {
    height.push_back(to_floor - (s.position_m - centre).dot(down));
    sum += height.back();
    solid += 4.0 / 3.0 * kPi * std::pow(s.radius_m, 3);
  }
  out.fill_height_m = 2.0 * sum / static_cast<double>(balls.size());
  out.equivalent_layers = out.fill_height_m / c.ball_diameter_m;
  out.packing_fraction = solid / volume_below(out.fill_height_m);
  // Bulk: the ball volume inside the band [2d, h - 2d] (exact sphere-slab intersections).
  const double low = 2.0 * c.ball_diameter_m, high = out.fill_height_m - 2.0 * c.ball_diameter_m;
  if (high > low) {
    double inside = 0.0;
    for (std::size_t k = 0; k < balls.size(); ++k) {
      const double r = balls[k].radius_m;
      const auto integral = [r](double u) { return kPi * (r * r * u - u * u * u / 3.0); };
      const double from = std::clamp(low - height[k], -r, r),
                   to = std::clamp(high - height[k], -r, r);
      inside += integral(to) - integral(from);
    }
    out.bulk_packing_fraction = inside / (volume_below(high) - volume_below(low));
  }
  return out;
}

DemCase read_dem_case(const std::filesystem::path& path) {
  require_config_file(path);
  toml::table t;
  try {
    t = toml::parse_file(path.string());
  } catch (const toml::parse_error& e) {
    throw Error(message(path.string(), ":", e.source().begin.line, ": ", e.description()));
  }
  DemCase c;
  c.source = path;
  // Unknown tables and keys are refused with the nearest known one: a mistyped key would otherwise
  // fall back to its default without a word.
  const auto refuse_unknown = [&](const toml::table& table,
                                  const std::string& name,
                                  std::span<const std::string_view> known) {
    refuse_unknown_keys(table, path.string(), name, known);
  };
  refuse_unknown(t, "", kCaseTables);
  for (const auto& [name, keys] : kCaseKeys) {
    if (const auto* table = t[name].as_table()) refuse_unknown(*table, std::string(name), keys);
  }
  if (const auto* balls = t["particles"]["ball"].as_array()) {
    for (const auto& node : *balls) {
      if (const auto* entry = node.as_table())
        refuse_unknown(*entry, "[particles.ball]", kBallKeys);
    }
  }
  if (const auto* rows = t["beam"]["table"].as_array()) {
    for (const auto& node : *rows) {
      if (const auto* row = node.as_table()) refuse_unknown(*row, "[beam.table]", kBeamTableKeys);
    }
  }
  const auto number = [&](const char* table, const char* key, double fallback) {
    const auto node = t[table][key];
    if (!node) return fallback;
    const auto v = node.value<double>();
    if (!v || !std::isfinite(*v)) {
      throw Error(message(path.string(),
                          ":",
                          node.node()->source().begin.line,
                          ": [",
                          table,
                          "] ",
                          key,
                          " must be a finite number"));
    }
    return *v;
  };
  const auto text = [&](const char* table, const char* key, const std::string& fallback) {
    const auto node = t[table][key];
    if (!node) return fallback;
    const auto v = node.value<std::string>();
    if (!v) throw Error(message(path.string(), ": [", table, "] ", key, " must be text"));
    return *v;
  };
  {
    const double count = number("particles", "count", c.count);
    if (!(count >= 1.0 && count <= kMaxBalls && count == std::floor(count))) {
      throw Error(message(path.string(),
                          ": [particles] count = ",
                          count,
                          " must be a whole number of balls from 1 to ",
                          kMaxBalls));
    }
    c.count = static_cast<int>(count);
  }
  c.ball_diameter_m = number("particles", "diameter_m", c.ball_diameter_m);
  c.ball_material = {number("particles", "youngs_modulus_pa", 200e9),
                     number("particles", "poisson_ratio", 0.3),
                     number("particles", "density_kg_m3", 7850.0)};
  c.seed = static_cast<std::uint64_t>(number("particles", "seed", 1.0));
  if (const auto* balls = t["particles"]["ball"].as_array()) {
    for (const auto& node : *balls) {
      const auto* entry = node.as_table();
      Sphere s;
      s.radius_m = 0.5 * c.ball_diameter_m;
      const auto vector = [&](const char* key, Eigen::Vector3d& v) {
        if (entry == nullptr || !(*entry)[key]) return;
        const auto* a = (*entry)[key].as_array();
        const bool three = a != nullptr && a->size() == 3 &&
                           std::all_of(a->begin(), a->end(), [](const toml::node& e) {
                             const auto d = e.value<double>();
                             return d && std::isfinite(*d);
                           });
        if (!three) {
          throw Error(message(path.string(),
                              ":",
                              (*entry)[key].node()->source().begin.line,
                              ": [[particles.ball]] ",
                              key,
                              " must be three finite numbers [x, y, z]"));
        }
        for (std::size_t k = 0; k < 3; ++k)
          v[static_cast<Eigen::Index>(k)] = *(*a)[k].value<double>();
      };
      vector("position_m", s.position_m);
      vector("velocity_m_s", s.velocity_m_s);
      vector("angular_velocity_rad_s", s.angular_velocity_rad_s);
      c.explicit_balls.push_back(s);
    }
    if (t["particles"]["count"] && c.count != static_cast<int>(c.explicit_balls.size())) {
      throw Error(message(path.string(),
                          ": [particles] count = ",
                          c.count,
                          " but ",
                          c.explicit_balls.size(),
                          " [[particles.ball]] are given (leave count out, or make them agree)"));
    }
    c.count = static_cast<int>(c.explicit_balls.size());
  }
  c.wall_material = {number("walls", "youngs_modulus_pa", 200e9),
                     number("walls", "poisson_ratio", 0.3),
                     number("walls", "density_kg_m3", 7850.0)};
  const std::string model = text("contact", "model", "hertz_mindlin");
  if (model == "hertz_mindlin") {
    c.model = NormalModel::kHertzMindlin;
  } else if (model == "linear_spring_dashpot") {
    c.model = NormalModel::kLinearSpringDashpot;
  } else {
    throw Error(message(path.string(),
                        ": [contact] model '",
                        model,
                        "' is not hertz_mindlin or linear_spring_dashpot"));
  }
  c.ball_ball = {number("contact", "restitution_ball_ball", 0.8),
                 number("contact", "friction_ball_ball", 0.3),
                 number("contact", "rolling_friction_ball_ball", 0.0)};
  c.ball_wall = {number("contact", "restitution_ball_wall", 0.8),
                 number("contact", "friction_ball_wall", 0.3),
                 number("contact", "rolling_friction_ball_wall", 0.0)};
  const std::string rolling = text("contact", "rolling_model", "none");
  if (rolling == "none") {
    c.rolling = RollingModel::kNone;
  } else if (rolling == "cdt") {
    c.rolling = RollingModel::kConstantTorque;
  } else if (rolling == "epsd2") {
    c.rolling = RollingModel::kElasticPlastic;
  } else {
    throw Error(message(
        path.string(), ": [contact] rolling_model '", rolling, "' is not none, cdt or epsd2"));
  }
  c.reference_speed_m_s = number("contact", "reference_speed_m_s", 1.0);
  c.cavity_diameter_m = number("cavity", "diameter_m", c.cavity_diameter_m);
  c.cavity_depth_m = number("cavity", "depth_m", c.cavity_depth_m);
  const std::string axis = text("cavity", "axis", "radial");
  if (axis != "radial" && axis != "vibration") {
    throw Error(message(path.string(), ": [cavity] axis '", axis, "' is not radial or vibration"));
  }
  c.cavity_axis = axis == "radial" ? CavityAxis::kRadial : CavityAxis::kVibration;
  c.radius_m = number("cavity", "radius_m", c.radius_m);
  c.container_id = text("cavity", "container_id", c.container_id);
  c.rotation_speed_rev_s = number("frame", "rotation_speed_rev_s", 0.0);
  c.gravity_m_s2 = number("frame", "gravity_m_s2", 9.81);
  const std::string motion = text("beam", "motion", "sdof");
  if (motion == "sdof") {
    c.motion = ContainerMotion::kSdof;
  } else if (motion == "fixed") {
    c.motion = ContainerMotion::kFixed;
  } else if (motion == "prescribed") {
    c.motion = ContainerMotion::kPrescribed;
  } else {
    throw Error(
        message(path.string(), ": [beam] motion '", motion, "' is not sdof, fixed or prescribed"));
  }
  c.equivalent_mass_kg = number("beam", "equivalent_mass_kg", c.equivalent_mass_kg);
  c.natural_frequency_hz = number("beam", "natural_frequency_hz", c.natural_frequency_hz);
  c.damping_ratio = number("beam", "damping_ratio", c.damping_ratio);
  if (const auto* rows = t["beam"]["table"].as_array()) {
    for (const auto& node : *rows) {
      const auto* row = node.as_table();
      const auto value = [&](const char* key) {
        const auto v = row != nullptr ? (*row)[key].value<double>() : std::nullopt;
        if (!v || !std::isfinite(*v)) {
          throw Error(message(path.string(),
                              ":",
                              node.source().begin.line,
                              ": [[beam.table]] needs a number '",
                              key,
                              "'"));
        }
        return *v;
      };
      BeamPoint p{value("rotation_speed_rev_s"),
                  value("equivalent_mass_kg"),
                  value("natural_frequency_hz"),
                  value("damping_ratio")};
      if (!(p.equivalent_mass_kg > 0.0) || !(p.natural_frequency_hz > 0.0) ||
          p.damping_ratio < 0.0 ||
          (!c.beam_table.empty() &&
           !(p.rotation_speed_rev_s > c.beam_table.back().rotation_speed_rev_s))) {
        throw Error(message(
            path.string(),
            ":",
            node.source().begin.line,
            ": [[beam.table]] rows need rising rotation_speed_rev_s and positive m_e and f_n"));
      }
      c.beam_table.push_back(p);
    }
  }
  c.prescribed_amplitude_m = number("beam", "amplitude_m", 0.0);
  c.prescribed_frequency_hz = number("beam", "frequency_hz", 0.0);
  c.settle_max_s = number("procedure", "settle_max_s", c.settle_max_s);
  c.settle_kinetic_energy_j =
      number("procedure", "settle_kinetic_energy_j", c.settle_kinetic_energy_j);
  c.release_displacement_m =
      number("procedure", "release_displacement_m", c.release_displacement_m);
  c.ramp_s = number("procedure", "ramp_s", c.ramp_s);
  c.hold_max_s = number("procedure", "hold_max_s", c.hold_max_s);
  c.hold_min_s = number("procedure", "hold_min_s", c.hold_min_s);
  c.stop_amplitude_m = number("procedure", "stop_amplitude_m", 0.0);
  {
    const double cycles = number("procedure", "decay_cycles", 0.0);
    if (cycles != std::floor(cycles) || cycles < 0.0 || cycles > 1e9) {
      throw Error(message(path.string(),
                          ": [procedure] decay_cycles = ",
                          cycles,
                          ": must be a whole number of cycles (0: no limit)"));
    }
    c.decay_cycles = static_cast<long>(cycles);
  }
  c.decay_s = number("procedure", "decay_s", c.decay_s);
  c.time_step_s = number("procedure", "time_step_s", 0.0);
  c.time_step_factor = number("procedure", "time_step_factor", c.time_step_factor);
  c.output_interval_s = number("procedure", "output_interval_s", c.output_interval_s);
  c.snapshot_interval_s = number("procedure", "snapshot_interval_s", 0.0);
  if (const auto node = t["procedure"]["energy_books"]) {
    const auto v = node.value<bool>();
    if (!v || !node.is_boolean()) {
      throw Error(message(path.string(),
                          ":",
                          node.node()->source().begin.line,
                          ": [procedure] energy_books must be true or false"));
    }
    c.energy_books = *v;
  }
  validate_dem_case(c);
  return c;
}

void validate_dem_case(const DemCase& c) {
  const std::string file = c.source.empty() ? std::string("DEM case") : c.source.string();
  const auto require =
      [&](bool ok, const char* table, const char* key, double value, const char* rule) {
        if (!ok) throw Error(message(file, ": [", table, "] ", key, " = ", value, ": ", rule));
      };
  require(c.count >= 1 && c.count <= kMaxBalls,
          "particles",
          "count",
          c.count,
          "must be from 1 to 100000 balls");
  require(c.ball_diameter_m > 0.0 && c.ball_diameter_m < 1.0,
          "particles",
          "diameter_m",
          c.ball_diameter_m,
          "must be positive and below 1 m");
  for (const auto& [table, m] :
       {std::pair<const char*, const Material&>{"particles", c.ball_material},
        std::pair<const char*, const Material&>{"walls", c.wall_material}}) {
    require(m.youngs_modulus_pa > 0.0,
            table,
            "youngs_modulus_pa",
            m.youngs_modulus_pa,
            "must be positive");
    require(m.poisson_ratio > -1.0 && m.poisson_ratio < 0.5,
            table,
            "poisson_ratio",
            m.poisson_ratio,
            "must lie in (-1, 0.5): an isotropic material");
    require(m.density_kg_m3 > 0.0, table, "density_kg_m3", m.density_kg_m3, "must be positive");
  }
  for (const auto& [which, p] :
       {std::pair<const char*, const ContactProperties&>{"ball_ball", c.ball_ball},
        std::pair<const char*, const ContactProperties&>{"ball_wall", c.ball_wall}}) {
    const std::string e = std::string("restitution_") + which,
                      mu = std::string("friction_") + which,
                      mr = std::string("rolling_friction_") + which;
    require(p.restitution > 0.0 && p.restitution <= 1.0,
            "contact",
            e.c_str(),
            p.restitution,
            "must lie in (0, 1]");
    require(p.friction >= 0.0, "contact", mu.c_str(), p.friction, "must not be negative");
    // A rolling resistance mu_r R F beyond the lever of the normal force itself (mu_r > 1) is no
    // rolling friction; mu_r = 1e300 spun the balls out of the range of a double.
    require(p.rolling_friction >= 0.0 && p.rolling_friction <= 1.0,
            "contact",
            mr.c_str(),
            p.rolling_friction,
            "must lie in [0, 1]");
  }
  require(c.reference_speed_m_s > 0.0,
          "contact",
          "reference_speed_m_s",
          c.reference_speed_m_s,
          "must be positive");
  require(
      c.cavity_diameter_m > 0.0, "cavity", "diameter_m", c.cavity_diameter_m, "must be positive");
  require(c.cavity_depth_m > 0.0, "cavity", "depth_m", c.cavity_depth_m, "must be positive");
  require(c.radius_m >= 0.0, "cavity", "radius_m", c.radius_m, "must not be negative");
  require(c.rotation_speed_rev_s >= 0.0 && c.rotation_speed_rev_s <= kMaxRotationSpeedRevS,
          "frame",
          "rotation_speed_rev_s",
          c.rotation_speed_rev_s,
          "must lie in [0, 200] rev/s");
  require(std::isfinite(c.gravity_m_s2), "frame", "gravity_m_s2", c.gravity_m_s2, "must be finite");
  require(c.equivalent_mass_kg > 0.0,
          "beam",
          "equivalent_mass_kg",
          c.equivalent_mass_kg,
          "must be positive");
  require(c.natural_frequency_hz > 0.0,
          "beam",
          "natural_frequency_hz",
          c.natural_frequency_hz,
          "must be positive");
  require(c.damping_ratio >= 0.0 && c.damping_ratio < 1.0,
          "beam",
          "damping_ratio",
          c.damping_ratio,
          "must lie in [0, 1) (an underdamped beam)");
  require(c.prescribed_frequency_hz >= 0.0,
          "beam",
          "frequency_hz",
          c.prescribed_frequency_hz,
          "must not be negative");
  require(std::abs(c.prescribed_amplitude_m) <= kMaxDisplacementM,
          "beam",
          "amplitude_m",
          c.prescribed_amplitude_m,
          "must lie within +-1 m");
  require(
      c.settle_max_s >= 0.0, "procedure", "settle_max_s", c.settle_max_s, "must not be negative");
  require(c.settle_kinetic_energy_j >= 0.0,
          "procedure",
          "settle_kinetic_energy_j",
          c.settle_kinetic_energy_j,
          "must not be negative");
  require(c.ramp_s >= 0.0 && std::isfinite(c.ramp_s),
          "procedure",
          "ramp_s",
          c.ramp_s,
          "must not be negative");
  require(c.ramp_s > 0.0 || c.motion != ContainerMotion::kSdof || c.release_displacement_m == 0.0,
          "procedure",
          "ramp_s",
          c.ramp_s,
          "must be positive when the beam is displaced (the cam ramps the tip to "
          "release_displacement_m)");
  require(std::abs(c.release_displacement_m) <= kMaxDisplacementM,
          "procedure",
          "release_displacement_m",
          c.release_displacement_m,
          "must lie within +-1 m (the cam's tip displacement)");
  require(c.hold_max_s >= 0.0, "procedure", "hold_max_s", c.hold_max_s, "must not be negative");
  require(c.hold_min_s >= 0.0, "procedure", "hold_min_s", c.hold_min_s, "must not be negative");
  require(c.stop_amplitude_m >= 0.0,
          "procedure",
          "stop_amplitude_m",
          c.stop_amplitude_m,
          "must not be negative (0: no limit)");
  require(c.decay_cycles >= 0,
          "procedure",
          "decay_cycles",
          static_cast<double>(c.decay_cycles),
          "must not be negative (0: no limit)");
  require((c.decay_cycles == 0 && c.stop_amplitude_m == 0.0) || c.motion == ContainerMotion::kSdof,
          "procedure",
          c.decay_cycles != 0 ? "decay_cycles" : "stop_amplitude_m",
          c.decay_cycles != 0 ? static_cast<double>(c.decay_cycles) : c.stop_amplitude_m,
          "stops a free decay: it needs [beam] motion = \"sdof\"");
  require((c.decay_cycles == 0 && c.stop_amplitude_m == 0.0) || c.release_displacement_m != 0.0,
          "procedure",
          c.decay_cycles != 0 ? "decay_cycles" : "stop_amplitude_m",
          c.decay_cycles != 0 ? static_cast<double>(c.decay_cycles) : c.stop_amplitude_m,
          "counts the cycles of a free decay: it needs a release_displacement_m");
  require(c.decay_s > 0.0, "procedure", "decay_s", c.decay_s, "must be positive");
  require(c.time_step_s >= 0.0,
          "procedure",
          "time_step_s",
          c.time_step_s,
          "must not be negative (0: the stable step)");
  require(c.time_step_factor > 0.0 && c.time_step_factor <= 2.0,
          "procedure",
          "time_step_factor",
          c.time_step_factor,
          "must lie in (0, 2] (stable steps)");
  require(c.output_interval_s > 0.0,
          "procedure",
          "output_interval_s",
          c.output_interval_s,
          "must be positive");
  require(c.snapshot_interval_s >= 0.0,
          "procedure",
          "snapshot_interval_s",
          c.snapshot_interval_s,
          "must not be negative");
  check_explicit_balls(c, file);
}

}  // namespace damprig::dem
