#include "damprig/dem_fit/fit_config.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>

#include "damprig/core/config_keys.hpp"
#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"

namespace damprig::dem_fit {
namespace {

namespace fs = std::filesystem;
using damprig::detail::message;

constexpr std::string_view kTopKeys[] = {
    "name", "results", "system", "seed", "target", "parameter", "residuals", "solver"};
constexpr std::string_view kTargetKeys[] = {
    "name", "case", "configuration", "rotation_speed_rev_s", "recording", "decay"};
constexpr std::string_view kParameterKeys[] = {"name", "keys", "start", "lower", "upper"};
constexpr std::string_view kResidualKeys[] = {"amplitude_min_m",
                                              "amplitude_max_m",
                                              "bins",
                                              "min_points_per_bin",
                                              "damping_weight",
                                              "frequency_weight"};
constexpr std::string_view kSolverKeys[] = {"explore_points_per_parameter",
                                            "noise_repeats",
                                            "seeds_per_point",
                                            "batch_points",
                                            "min_rounds",
                                            "max_rounds",
                                            "max_runs",
                                            "emulator_tolerance",
                                            "reuse_settled_bed"};
constexpr std::string_view kCoefficientKeys[] = {"contact.restitution_ball_ball",
                                                 "contact.restitution_ball_wall",
                                                 "contact.friction_ball_ball",
                                                 "contact.friction_ball_wall",
                                                 "contact.rolling_friction_ball_ball",
                                                 "contact.rolling_friction_ball_wall"};
constexpr std::string_view kModulusKeys[] = {
    "particles.youngs_modulus_pa", "walls.youngs_modulus_pa", "contact.youngs_modulus_scale"};

int line_of(const toml::node& n) { return static_cast<int>(n.source().begin.line); }

fs::path resolve(const fs::path& base, const std::string& file) {
  const fs::path p(file);
  return p.is_absolute() ? p : base.parent_path() / p;
}

}  // namespace

bool is_fittable_key(const std::string& key) {
  return std::find(std::begin(kCoefficientKeys), std::end(kCoefficientKeys), key) !=
             std::end(kCoefficientKeys) ||
         std::find(std::begin(kModulusKeys), std::end(kModulusKeys), key) != std::end(kModulusKeys);
}

Transform transform_of(const std::string& key) {
  return std::find(std::begin(kModulusKeys), std::end(kModulusKeys), key) != std::end(kModulusKeys)
             ? Transform::kLog
             : Transform::kLinear;
}

void apply_parameter(dem::DemCase& c,
                     const std::string& key,
                     double value,
                     const dem::DemCase& base) {
  if (key == "contact.restitution_ball_ball") {
    c.ball_ball.restitution = value;
  } else if (key == "contact.restitution_ball_wall") {
    c.ball_wall.restitution = value;
  } else if (key == "contact.friction_ball_ball") {
    c.ball_ball.friction = value;
  } else if (key == "contact.friction_ball_wall") {
    c.ball_wall.friction = value;
  } else if (key == "contact.rolling_friction_ball_ball") {
    c.ball_ball.rolling_friction = value;
  } else if (key == "contact.rolling_friction_ball_wall") {
    c.ball_wall.rolling_friction = value;
  } else if (key == "particles.youngs_modulus_pa") {
    c.ball_material.youngs_modulus_pa = value;
  } else if (key == "walls.youngs_modulus_pa") {
    c.wall_material.youngs_modulus_pa = value;
  } else if (key == "contact.youngs_modulus_scale") {
    c.ball_material.youngs_modulus_pa = base.ball_material.youngs_modulus_pa * value;
    c.wall_material.youngs_modulus_pa = base.wall_material.youngs_modulus_pa * value;
  } else {
    throw Error(message("'", key, "' is not a parameter damprig dem fit can fit"));
  }
}

double to_unit(const FitParameter& p, double value) {
  if (p.transform == Transform::kLog)
    return std::log(value / p.lower) / std::log(p.upper / p.lower);
  return (value - p.lower) / (p.upper - p.lower);
}

double from_unit(const FitParameter& p, double z) {
  if (p.transform == Transform::kLog) return p.lower * std::pow(p.upper / p.lower, z);
  return p.lower + z * (p.upper - p.lower);
}

FitConfig read_fit_config(const fs::path& path,
                          const fs::path& results_override,
                          const fs::path& system_override) {
  const std::string file = path.string();
  require_config_file(path);
  toml::table t;
  try {
    t = toml::parse_file(file);
  } catch (const toml::parse_error& e) {
    throw Error(message(file, ":", e.source().begin.line, ": ", e.description()));
  }
  refuse_unknown_keys(t, file, "", kTopKeys);
  auto fail = [&](int line, const std::string& what) {
    throw Error(message(file, ":", line, ": ", what));
  };
  auto number =
      [&](const toml::node_view<const toml::node>& v, const std::string& key, double fallback) {
        if (!v) return fallback;
        const auto x = v.value<double>();
        if (!x || !std::isfinite(*x))
          fail(line_of(*v.node()), "'" + key + "' must be a finite number");
        return *x;
      };
  // A count: a whole number within [lowest, highest], refused (not truncated) otherwise.
  auto whole = [&](const toml::node_view<const toml::node>& v,
                   const std::string& key,
                   int fallback,
                   int lowest,
                   int highest) {
    if (!v) return fallback;
    const double x = number(v, key, 0.0);
    if (x != std::floor(x)) {
      fail(line_of(*v.node()), "'" + key + "' must be a whole number, not " + message(x));
    }
    if (x < lowest || x > highest) {
      fail(line_of(*v.node()),
           "'" + key + "' must be from " + std::to_string(lowest) + " to " +
               std::to_string(highest));
    }
    return static_cast<int>(x);
  };
  auto text = [&](const toml::node_view<const toml::node>& v,
                  const std::string& key) -> std::string {
    if (!v) return "";
    const auto s = v.value<std::string>();
    if (!s) fail(line_of(*v.node()), "'" + key + "' must be a string");
    return *s;
  };
  const toml::table& ct = t;
  FitConfig f;
  f.source = path;
  f.name = text(ct["name"], "name");
  if (f.name.empty()) f.name = path.stem().string();
  const std::string results = text(ct["results"], "results");
  if (!results_override.empty()) {
    f.results = results_override;
    if (!fs::is_regular_file(f.results))
      throw Error(message(f.results.string(), ": no such results file"));
  } else {
    if (results.empty())
      throw Error(message(file, ": 'results' must name the RESULTS.h5 of damprig reduce"));
    f.results = resolve(path, results);
    if (!fs::is_regular_file(f.results)) {
      fail(line_of(*ct["results"].node()),
           "results file " + f.results.string() + " does not exist");
    }
  }
  const std::string system = text(ct["system"], "system");
  if (!system_override.empty()) {
    f.system = system_override;
    if (!fs::is_regular_file(f.system))
      throw Error(message(f.system.string(), ": no such system file"));
  } else if (!system.empty()) {
    f.system = resolve(path, system);
    if (!fs::is_regular_file(f.system)) {
      fail(line_of(*ct["system"].node()), "system file " + f.system.string() + " does not exist");
    }
  }
  const double seed = number(ct["seed"], "seed", 1.0);
  if (seed < 1.0 || seed != std::floor(seed) || seed > 1e15)
    fail(line_of(*ct["seed"].node()), "'seed' must be a whole number >= 1");
  f.seed = static_cast<std::uint64_t>(seed);

  const auto* targets = ct["target"].as_array();
  if (targets == nullptr || targets->empty())
    throw Error(message(file, ": at least one [[target]] is needed"));
  for (const auto& node : *targets) {
    const auto* tt = node.as_table();
    if (tt == nullptr) fail(line_of(node), "[[target]] must be a table");
    refuse_unknown_keys(*tt, file, "target", kTargetKeys);
    const toml::node_view<const toml::node> v(tt);
    FitTarget target;
    target.line = line_of(node);
    const std::string case_file = text(v["case"], "case");
    if (case_file.empty())
      fail(target.line, "[[target]] needs 'case', the DEM case file that models it");
    target.case_file = resolve(path, case_file);
    if (!fs::is_regular_file(target.case_file)) {
      fail(line_of(*v["case"].node()),
           "case file " + target.case_file.string() + " does not exist");
    }
    target.configuration = text(v["configuration"], "configuration");
    target.recording = text(v["recording"], "recording");
    if (v["rotation_speed_rev_s"]) {
      target.rotation_speed_rev_s = number(v["rotation_speed_rev_s"], "rotation_speed_rev_s", 0.0);
      if (target.rotation_speed_rev_s < 0.0)
        fail(line_of(*v["rotation_speed_rev_s"].node()),
             "'rotation_speed_rev_s' must be >= 0 [rev/s]");
    }
    const double decay = number(v["decay"], "decay", 0.0);
    if (decay < 0.0 || decay != std::floor(decay))
      fail(line_of(*v["decay"].node()), "'decay' must be a 1-based index");
    target.decay = static_cast<std::size_t>(decay);
    const bool by_speed = !target.configuration.empty() && target.rotation_speed_rev_s >= 0.0;
    const bool by_recording = !target.recording.empty() && target.decay >= 1;
    if (by_speed == by_recording) {
      fail(target.line,
           "a [[target]] names either 'configuration' and 'rotation_speed_rev_s', or 'recording' "
           "and 'decay'");
    }
    if (by_recording && (!target.configuration.empty() || target.rotation_speed_rev_s >= 0.0)) {
      fail(target.line,
           "a [[target]] named by 'recording' and 'decay' takes neither 'configuration' nor "
           "'rotation_speed_rev_s'");
    }
    target.name = text(v["name"], "name");
    if (target.name.empty()) {
      target.name = by_speed
                        ? target.configuration + " at " +
                              std::to_string(target.rotation_speed_rev_s).substr(0, 5) + " rev/s"
                        : target.recording + " decay " + std::to_string(target.decay);
    }
    for (const auto& other : f.targets) {
      if (other.name == target.name)
        fail(target.line, "target '" + target.name + "' is listed twice");
    }
    // The case is read (and validated) now, so that a bad case stops the fit before any run.
    (void)dem::read_dem_case(target.case_file);
    f.targets.push_back(std::move(target));
  }

  const auto* parameters = ct["parameter"].as_array();
  if (parameters == nullptr || parameters->empty())
    throw Error(message(file, ": at least one [[parameter]] is needed"));
  std::vector<std::string> used_keys;
  for (const auto& node : *parameters) {
    const auto* pt = node.as_table();
    if (pt == nullptr) fail(line_of(node), "[[parameter]] must be a table");
    refuse_unknown_keys(*pt, file, "parameter", kParameterKeys);
    const toml::node_view<const toml::node> v(pt);
    FitParameter p;
    p.line = line_of(node);
    p.name = text(v["name"], "name");
    const auto* keys = v["keys"].as_array();
    if (keys == nullptr || keys->empty())
      fail(p.line, "[[parameter]] needs 'keys', the case-file keys it sets");
    for (const auto& k : *keys) {
      const auto key = k.value<std::string>();
      if (!key) fail(line_of(k), "'keys' must be strings");
      if (!is_fittable_key(*key)) {
        std::vector<std::string_view> known(std::begin(kCoefficientKeys),
                                            std::end(kCoefficientKeys));
        known.insert(known.end(), std::begin(kModulusKeys), std::end(kModulusKeys));
        fail(line_of(k),
             "'" + *key + "' cannot be fitted (" +
                 unknown_key_message(*key, "parameter.keys", known) + ")");
      }
      if (std::find(used_keys.begin(), used_keys.end(), *key) != used_keys.end()) {
        fail(line_of(k), "key '" + *key + "' is set by two parameters");
      }
      if (!p.keys.empty() && transform_of(*key) != transform_of(p.keys.front())) {
        fail(line_of(k), "a parameter ties keys of one kind: coefficients or moduli, not both");
      }
      used_keys.push_back(*key);
      p.keys.push_back(*key);
    }
    if (p.name.empty()) p.name = p.keys.front();
    if (p.name.find_first_of("/;\n") != std::string::npos)
      fail(p.line, "parameter name '" + p.name + "' may not hold '/', ';' or a line break");
    p.transform = transform_of(p.keys.front());
    for (const char* key : {"start", "lower", "upper"}) {
      if (!v[key]) fail(p.line, std::string("[[parameter]] '") + p.name + "' needs '" + key + "'");
    }
    p.start = number(v["start"], "start", 0.0);
    p.lower = number(v["lower"], "lower", 0.0);
    p.upper = number(v["upper"], "upper", 0.0);
    if (!(p.lower < p.upper))
      fail(line_of(*v["lower"].node()),
           "parameter '" + p.name + "': 'lower' must be below 'upper'");
    if (!(p.lower < p.start && p.start < p.upper)) {
      fail(line_of(*v["start"].node()),
           "parameter '" + p.name + "': 'start' must lie strictly between 'lower' and 'upper'");
    }
    if (p.transform == Transform::kLog && p.lower <= 0.0) {
      fail(line_of(*v["lower"].node()),
           "parameter '" + p.name + "': a modulus or scale needs 'lower' > 0");
    }
    for (const auto& other : f.parameters) {
      if (other.name == p.name) fail(p.line, "parameter '" + p.name + "' is listed twice");
    }
    f.parameters.push_back(std::move(p));
  }
  // Each bound must be a value the case accepts: the box's corners are validated as cases.
  {
    const dem::DemCase base = dem::read_dem_case(f.targets.front().case_file);
    for (const auto& p : f.parameters) {
      for (double x : {p.lower, p.upper}) {
        dem::DemCase c = base;
        for (const auto& key : p.keys) apply_parameter(c, key, x, base);
        try {
          dem::validate_dem_case(c);
        } catch (const Error& e) {
          fail(p.line,
               "parameter '" + p.name + "': bound " + std::to_string(x) +
                   " is not a valid case value (" + e.what() + ")");
        }
      }
    }
  }

  if (const auto* rt = ct["residuals"].as_table()) {
    refuse_unknown_keys(*rt, file, "residuals", kResidualKeys);
    const toml::node_view<const toml::node> v(rt);
    auto& r = f.residuals;
    r.amplitude_min_m = number(v["amplitude_min_m"], "amplitude_min_m", 0.0);
    r.amplitude_max_m = number(v["amplitude_max_m"], "amplitude_max_m", 0.0);
    r.bins = whole(v["bins"], "bins", r.bins, 1, 100);
    r.min_points_per_bin =
        whole(v["min_points_per_bin"], "min_points_per_bin", r.min_points_per_bin, 2, 1000000);
    r.damping_weight = number(v["damping_weight"], "damping_weight", r.damping_weight);
    r.frequency_weight = number(v["frequency_weight"], "frequency_weight", r.frequency_weight);
    const int line = line_of(*rt);
    if (r.amplitude_min_m < 0.0 || r.amplitude_max_m < 0.0)
      fail(line, "[residuals] amplitudes must be >= 0 [m]");
    if (r.amplitude_max_m > 0.0 && r.amplitude_min_m >= r.amplitude_max_m) {
      fail(line, "[residuals] 'amplitude_min_m' must be below 'amplitude_max_m'");
    }
    if (r.damping_weight < 0.0 || r.frequency_weight < 0.0 ||
        r.damping_weight + r.frequency_weight <= 0.0) {
      fail(line, "[residuals] weights must be >= 0 and not both 0");
    }
  }
  if (const auto* st = ct["solver"].as_table()) {
    refuse_unknown_keys(*st, file, "solver", kSolverKeys);
    const toml::node_view<const toml::node> v(st);
    auto& s = f.solver;
    const int line = line_of(*st);
    s.explore_points_per_parameter = whole(v["explore_points_per_parameter"],
                                           "explore_points_per_parameter",
                                           s.explore_points_per_parameter,
                                           1,
                                           1000);
    // A scatter needs two seeds.
    s.noise_repeats = whole(v["noise_repeats"], "noise_repeats", s.noise_repeats, 2, 100);
    s.seeds_per_point = whole(v["seeds_per_point"], "seeds_per_point", s.seeds_per_point, 1, 100);
    s.batch_points = whole(v["batch_points"], "batch_points", s.batch_points, 0, 1000);
    s.min_rounds = whole(v["min_rounds"], "min_rounds", s.min_rounds, 0, 1000);
    s.max_rounds = whole(v["max_rounds"], "max_rounds", s.max_rounds, 0, 1000);
    s.max_runs = whole(v["max_runs"], "max_runs", s.max_runs, 1, 100000000);
    s.emulator_tolerance =
        number(v["emulator_tolerance"], "emulator_tolerance", s.emulator_tolerance);
    if (v["reuse_settled_bed"]) {
      const auto b = v["reuse_settled_bed"].value<bool>();
      if (!b)
        fail(line_of(*v["reuse_settled_bed"].node()), "'reuse_settled_bed' must be true or false");
      s.reuse_settled_bed = *b;
    }
    if (s.min_rounds > s.max_rounds)
      fail(line, "[solver] 'min_rounds' must not exceed 'max_rounds'");
    if (!(s.emulator_tolerance > 0.0 && s.emulator_tolerance <= 10.0))
      fail(line, "[solver] 'emulator_tolerance' must be in (0, 10]");
  }
  return f;
}

}  // namespace damprig::dem_fit
