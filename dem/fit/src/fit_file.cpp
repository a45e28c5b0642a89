// FIT.h5 (docs/dem-fit.md, "FIT.h5") and the calibrated case files.
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"
#include "damprig/dem_fit/calibration.hpp"
#include "hdf5_file.hpp"

namespace damprig::dem_fit {
namespace {

namespace fs = std::filesystem;
using damprig::detail::message;

std::string join(const std::vector<std::string>& parts, const char* separator) {
  std::string out;
  for (std::size_t k = 0; k < parts.size(); ++k) out += (k ? separator : "") + parts[k];
  return out;
}

std::string numbered(const char* prefix, std::size_t k) {
  std::string digits = std::to_string(k);
  if (digits.size() < 3) digits.insert(0, 3 - digits.size(), '0');
  return prefix + digits;
}

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> out;
  std::string part;
  for (char ch : text) {
    if (ch == separator) {
      out.push_back(part);
      part.clear();
    } else {
      part += ch;
    }
  }
  out.push_back(part);
  return out;
}

}  // namespace

std::string calibrated_case_text(const FitConfig& config,
                                 const PreparedTarget& target,
                                 const std::vector<double>& values) {
  toml::table t = toml::parse_file(target.target.case_file.string());
  auto table = [&](const char* name) -> toml::table& {
    if (!t.contains(name)) t.insert_or_assign(name, toml::table{});
    return *t[name].as_table();
  };
  for (std::size_t k = 0; k < values.size(); ++k) {
    for (const auto& key : config.parameters[k].keys) {
      if (key == "contact.youngs_modulus_scale") {
        table("particles")
            .insert_or_assign("youngs_modulus_pa",
                              target.base.ball_material.youngs_modulus_pa * values[k]);
        table("walls").insert_or_assign("youngs_modulus_pa",
                                        target.base.wall_material.youngs_modulus_pa * values[k]);
        continue;
      }
      const auto dot = key.find('.');
      table(key.substr(0, dot).c_str()).insert_or_assign(key.substr(dot + 1), values[k]);
    }
  }
  std::ostringstream out;
  out << "# Calibrated by damprig dem fit (" << config.source.filename().string() << ", target '"
      << target.target.name << "') from " << target.target.case_file.filename().string() << ".\n"
      << t << "\n";
  return out.str();
}

void write_fit(const fs::path& path,
               const FitConfig& config,
               const FitResult& r,
               const std::string& version,
               const std::string& commit) {
  const std::size_t n = r.names.size();
  const auto value_or_nan = [](const std::vector<double>& v, std::size_t k) {
    return k < v.size() ? v[k] : std::numeric_limits<double>::quiet_NaN();
  };
  hdf5::write_file_atomically(path, [&](hdf5::File& file) {
    const hid_t root = file.root();
    hdf5::write_attribute(file, root, "format", std::string("damprig-fit"));
    hdf5::write_attribute(file, root, "format_version", static_cast<double>(kFitFormatVersion));
    hdf5::write_attribute(file, root, "name", config.name);
    hdf5::write_attribute(file, root, "status", r.status);
    hdf5::write_attribute(file, root, "message", r.message);
    hdf5::write_attribute(file, root, "cost", r.cost);
    hdf5::write_attribute(file, root, "reduced_chi_square", r.reduced_chi_square);
    hdf5::write_attribute(file, root, "consistent_with_noise", r.consistent_with_noise ? 1.0 : 0.0);
    hdf5::write_attribute(file, root, "discrepancy_scale", r.discrepancy_scale);
    hdf5::write_attribute(file, root, "emulator_share", r.emulator_share);
    hdf5::write_attribute(file, root, "rounds", static_cast<double>(r.rounds));
    hdf5::write_attribute(file, root, "residuals", static_cast<double>(r.residual_count));
    hdf5::write_attribute(file, root, "seed", static_cast<double>(config.seed));
    hdf5::write_attribute(
        file, root, "seeds_per_point", static_cast<double>(config.solver.seeds_per_point));
    hdf5::write_attribute(file, root, "simulations", static_cast<double>(r.simulations.size()));

    std::map<std::string, hdf5::AttributeValue> provenance{
        {"tool", std::string("damprig dem fit")},
        {"version", version},
        {"commit", commit},
        {"fit_file", config.source.string()},
        {"fit_file_sha256", damprig::sha256_file(config.source)},
        {"results_file", config.results.string()},
        {"results_file_sha256", damprig::sha256_file(config.results)}};
    if (!config.system.empty()) {
      provenance["system_file"] = config.system.string();
      provenance["system_file_sha256"] = damprig::sha256_file(config.system);
    }
    for (std::size_t t = 0; t < config.targets.size(); ++t) {
      provenance[numbered("case_file_", t)] = config.targets[t].case_file.string();
      provenance[numbered("case_file_sha256_", t)] =
          damprig::sha256_file(config.targets[t].case_file);
    }
    hdf5::write_attribute_group(file, root, "provenance", provenance);

    const auto parameters = hdf5::create_group(file, root, "parameters");
    for (std::size_t k = 0; k < n; ++k) {
      const FitParameter& p = config.parameters[k];
      const auto g = hdf5::create_group(file, parameters.get(), numbered("p", k));
      hdf5::write_attribute(file, g.get(), "name", p.name);
      hdf5::write_attribute(file, g.get(), "keys", join(p.keys, ";"));
      hdf5::write_attribute(file,
                            g.get(),
                            "transform",
                            std::string(p.transform == Transform::kLog ? "log" : "linear"));
      hdf5::write_attribute(file, g.get(), "value", value_or_nan(r.values, k));
      hdf5::write_attribute(file, g.get(), "posterior_mean", value_or_nan(r.posterior_mean, k));
      hdf5::write_attribute(file, g.get(), "std_error", value_or_nan(r.std_errors, k));
      hdf5::write_attribute(file, g.get(), "lower_95", value_or_nan(r.lower_95, k));
      hdf5::write_attribute(file, g.get(), "upper_95", value_or_nan(r.upper_95, k));
      hdf5::write_attribute(file, g.get(), "lower_68", value_or_nan(r.lower_68, k));
      hdf5::write_attribute(file, g.get(), "upper_68", value_or_nan(r.upper_68, k));
      hdf5::write_attribute(file, g.get(), "start", p.start);
      hdf5::write_attribute(file, g.get(), "lower", p.lower);
      hdf5::write_attribute(file, g.get(), "upper", p.upper);
      hdf5::write_attribute(file, g.get(), "sensitivity", value_or_nan(r.sensitivity, k));
    }
    if (r.correlation.size() == n * n)
      hdf5::write_array(file, parameters.get(), "correlation", {n, n}, r.correlation);
    if (r.singular_values.size() == n) {
      hdf5::write_vector(file, parameters.get(), "singular_values", r.singular_values);
      hdf5::write_array(
          file, parameters.get(), "right_singular_vectors", {n, n}, r.right_singular_vectors);
    }

    const auto posterior = hdf5::create_group(file, root, "posterior");
    const std::size_t points = r.posterior.weight.size();
    hdf5::write_attribute(
        file, posterior.get(), "grid_size", static_cast<double>(r.posterior.grid_size));
    hdf5::write_attribute(file, posterior.get(), "level_68", r.posterior.level_68);
    hdf5::write_attribute(file, posterior.get(), "level_95", r.posterior.level_95);
    hdf5::write_array(file, posterior.get(), "parameters", {points, n}, r.posterior.parameters);
    hdf5::write_vector(file, posterior.get(), "log_density", r.posterior.log_density);
    hdf5::write_vector(file, posterior.get(), "weight", r.posterior.weight);

    const auto design = hdf5::create_group(file, root, "design");
    std::vector<double> values;
    std::vector<double> costs;
    std::vector<double> rounds;
    std::vector<double> ok;
    std::map<std::string, hdf5::AttributeValue> phases;
    std::map<std::string, hdf5::AttributeValue> errors;
    for (std::size_t k = 0; k < r.design.size(); ++k) {
      const DesignPoint& d = r.design[k];
      values.insert(values.end(), d.parameters.begin(), d.parameters.end());
      costs.push_back(d.cost);
      rounds.push_back(static_cast<double>(d.round));
      ok.push_back(d.ok ? 1.0 : 0.0);
      phases[numbered("point_", k)] = d.phase;
      if (!d.ok) errors[numbered("point_", k)] = d.error;
    }
    hdf5::write_array(file, design.get(), "parameters", {r.design.size(), n}, values);
    hdf5::write_vector(file, design.get(), "cost", costs);
    hdf5::write_vector(file, design.get(), "round", rounds);
    hdf5::write_vector(file, design.get(), "ok", ok);
    hdf5::write_attribute_group(file, design.get(), "phase", phases);
    hdf5::write_attribute_group(file, design.get(), "errors", errors);

    const auto simulations = hdf5::create_group(file, root, "simulations");
    std::vector<double> target;
    std::vector<double> seed;
    std::vector<double> run_ok;
    std::vector<double> cost;
    std::vector<double> steps;
    std::vector<double> run_values;
    std::vector<double> offset{0.0};
    std::vector<double> amplitude;
    std::vector<double> frequency;
    std::vector<double> damping;
    std::map<std::string, hdf5::AttributeValue> run_errors;
    std::map<std::string, hdf5::AttributeValue> run_phases;
    for (std::size_t k = 0; k < r.simulations.size(); ++k) {
      const SimulatedDecay& s = r.simulations[k];
      target.push_back(static_cast<double>(s.target));
      seed.push_back(static_cast<double>(s.seed));
      run_ok.push_back(s.ok ? 1.0 : 0.0);
      cost.push_back(s.cost);
      steps.push_back(static_cast<double>(s.steps));
      run_values.insert(run_values.end(), s.parameters.begin(), s.parameters.end());
      amplitude.insert(amplitude.end(), s.amplitude_m.begin(), s.amplitude_m.end());
      frequency.insert(frequency.end(), s.frequency_hz.begin(), s.frequency_hz.end());
      damping.insert(damping.end(), s.damping_ratio.begin(), s.damping_ratio.end());
      offset.push_back(static_cast<double>(amplitude.size()));
      run_phases[numbered("run_", k)] = s.phase;
      if (!s.ok) run_errors[numbered("run_", k)] = s.error;
    }
    hdf5::write_vector(file, simulations.get(), "target", target);
    hdf5::write_vector(file, simulations.get(), "seed", seed);
    hdf5::write_vector(file, simulations.get(), "ok", run_ok);
    hdf5::write_vector(file, simulations.get(), "cost", cost);
    hdf5::write_vector(file, simulations.get(), "steps", steps);
    hdf5::write_array(file, simulations.get(), "parameters", {r.simulations.size(), n}, run_values);
    hdf5::write_vector(file, simulations.get(), "curve_offset", offset);
    hdf5::write_vector(file, simulations.get(), "amplitude_m", amplitude);
    hdf5::write_vector(file, simulations.get(), "natural_frequency_hz", frequency);
    hdf5::write_vector(file, simulations.get(), "damping_ratio", damping);
    hdf5::write_attribute_group(file, simulations.get(), "phase", run_phases);
    hdf5::write_attribute_group(file, simulations.get(), "errors", run_errors);

    const auto targets = hdf5::create_group(file, root, "targets");
    for (std::size_t t = 0; t < r.targets.size(); ++t) {
      const TargetResiduals& tr = r.targets[t];
      const auto g = hdf5::create_group(file, targets.get(), numbered("t", t));
      hdf5::write_attribute(file, g.get(), "name", tr.name);
      hdf5::write_attribute(file, g.get(), "case_file", config.targets[t].case_file.string());
      hdf5::write_attribute(file, g.get(), "bins", static_cast<double>(tr.bins));
      hdf5::write_attribute(file,
                            g.get(),
                            "calibrated_case",
                            t < r.calibrated_cases.size() ? r.calibrated_cases[t] : std::string());
      hdf5::write_vector(file, g.get(), "amplitude_m", tr.amplitude_m);
      hdf5::write_vector(file, g.get(), "measured_damping_ratio", tr.measured_damping_ratio);
      hdf5::write_vector(file, g.get(), "simulated_damping_ratio", tr.simulated_damping_ratio);
      hdf5::write_vector(file, g.get(), "damping_sigma", tr.damping_sigma);
      hdf5::write_vector(file, g.get(), "dem_damping_sigma", tr.dem_damping_sigma);
      hdf5::write_vector(file, g.get(), "measured_frequency_hz", tr.measured_frequency_hz);
      hdf5::write_vector(file, g.get(), "simulated_frequency_hz", tr.simulated_frequency_hz);
      hdf5::write_vector(file, g.get(), "relative_frequency_sigma", tr.frequency_sigma);
      hdf5::write_vector(file, g.get(), "dem_relative_frequency_sigma", tr.dem_frequency_sigma);
      hdf5::write_vector(file, g.get(), "residuals", tr.residuals);
    }
  });
}

namespace {

double median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t h = v.size() / 2;
  return v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

}  // namespace

FitSummary read_fit(const fs::path& path) {
  if (!fs::exists(path)) throw Error(message(path.string(), ": no such file"));
  const hdf5::File file = hdf5::File::open_read_only(path);
  const auto top = hdf5::read_attributes(file, file.root(), "/");
  if (hdf5::attribute_text(top, "format") != "damprig-fit") {
    throw Error(
        message(path.string(), ": not a FIT.h5 of damprig dem fit (no format 'damprig-fit')"));
  }
  const double version = hdf5::attribute_number(top, "format_version");
  if (version != kFitFormatVersion) {
    throw Error(message(path.string(),
                        ": FIT.h5 format_version ",
                        version,
                        "; this build reads version ",
                        kFitFormatVersion,
                        " (fit again with this damprig)"));
  }
  FitSummary f;
  f.name = hdf5::attribute_text(top, "name");
  f.status = hdf5::attribute_text(top, "status");
  f.message = hdf5::attribute_text(top, "message");
  f.reduced_chi_square = hdf5::attribute_number(top, "reduced_chi_square");
  f.consistent_with_noise = hdf5::attribute_number(top, "consistent_with_noise") > 0.5;
  f.discrepancy_scale = hdf5::attribute_number(top, "discrepancy_scale");
  f.seed = static_cast<int>(hdf5::attribute_number(top, "seed"));
  f.seeds_per_point = static_cast<int>(hdf5::attribute_number(top, "seeds_per_point"));
  if (!(f.seed >= 1) || !(f.seeds_per_point >= 1))
    throw Error(message(path.string(), ": the seed attributes are missing or not positive"));
  if (f.status == "failed") {
    throw Error(message(path.string(),
                        ": the fit failed (",
                        hdf5::attribute_text(top, "message"),
                        "); it holds no fitted parameters"));
  }
  const auto parameters = hdf5::open_group(file, file.root(), "parameters");
  for (const auto& name : hdf5::link_names(file, parameters.get(), "/parameters")) {
    if (name.rfind('p', 0) != 0 || name.size() != 4) continue;
    const auto g = hdf5::open_group(file, parameters.get(), name);
    const auto a = hdf5::read_attributes(file, g.get(), "/parameters/" + name);
    f.names.push_back(hdf5::attribute_text(a, "name"));
    f.values.push_back(hdf5::attribute_number(a, "value"));
    f.std_errors.push_back(hdf5::attribute_number(a, "std_error"));
    f.lower_95.push_back(hdf5::attribute_number(a, "lower_95"));
    f.upper_95.push_back(hdf5::attribute_number(a, "upper_95"));
    f.lower.push_back(hdf5::attribute_number(a, "lower"));
    f.upper.push_back(hdf5::attribute_number(a, "upper"));
    if (!std::isfinite(f.values.back()))
      throw Error(message(path.string(), ": /parameters/", name, " has no finite value"));
    f.keys.push_back(split(hdf5::attribute_text(a, "keys"), ';'));
    for (const auto& key : f.keys.back()) {
      if (!is_fittable_key(key))
        throw Error(
            message(path.string(), ": /parameters/", name, " names an unknown key '", key, "'"));
    }
  }
  const std::size_t n = f.names.size();
  if (n == 0) throw Error(message(path.string(), ": /parameters holds no fitted parameter"));
  const auto rows = [&](const hdf5::Handle& group,
                        const std::string& what,
                        std::size_t count) -> std::vector<double> {
    std::vector<std::size_t> shape;
    auto values = hdf5::read_array(file, group.get(), "parameters", shape);
    if (count > 0 && (shape.size() != 2 || shape[0] != count || shape[1] != n)) {
      throw Error(message(path.string(), ": /", what, "/parameters does not match its rows"));
    }
    return values;
  };
  const auto design = hdf5::open_group(file, file.root(), "design");
  const auto costs = hdf5::read_vector(file, design.get(), "cost");
  const auto ok = hdf5::read_vector(file, design.get(), "ok");
  const auto values = rows(design, "design", costs.size());
  const auto phases = hdf5::read_attributes(
      file, hdf5::open_group(file, design.get(), "phase").get(), "/design/phase");
  for (std::size_t k = 0; k < costs.size(); ++k) {
    DesignPoint d;
    d.parameters.assign(values.begin() + static_cast<std::ptrdiff_t>(k * n),
                        values.begin() + static_cast<std::ptrdiff_t>((k + 1) * n));
    d.cost = costs[k];
    d.ok = k < ok.size() && ok[k] != 0.0;
    d.phase = hdf5::attribute_text(phases, numbered("point_", k));
    f.design.push_back(std::move(d));
  }
  const auto posterior = hdf5::open_group(file, file.root(), "posterior");
  const auto pa = hdf5::read_attributes(file, posterior.get(), "/posterior");
  f.posterior.weight = hdf5::read_vector(file, posterior.get(), "weight");
  f.posterior.log_density = hdf5::read_vector(file, posterior.get(), "log_density");
  f.posterior.parameters = rows(posterior, "posterior", f.posterior.weight.size());
  f.posterior.grid_size = static_cast<int>(hdf5::attribute_number(pa, "grid_size"));
  f.posterior.grid = f.posterior.grid_size > 0;
  f.posterior.level_68 = hdf5::attribute_number(pa, "level_68");
  f.posterior.level_95 = hdf5::attribute_number(pa, "level_95");
  if (f.posterior.log_density.size() != f.posterior.weight.size() || f.posterior.weight.empty())
    throw Error(message(path.string(), ": /posterior has no points, or columns of unequal length"));
  const auto targets = hdf5::open_group(file, file.root(), "targets");
  std::vector<double> damping_sigma;
  std::vector<double> frequency_sigma;
  for (const auto& name : hdf5::link_names(file, targets.get(), "/targets")) {
    const auto g = hdf5::open_group(file, targets.get(), name);
    TargetResiduals t;
    t.name = hdf5::attribute_text(hdf5::read_attributes(file, g.get(), "/targets/" + name), "name");
    t.amplitude_m = hdf5::read_vector(file, g.get(), "amplitude_m");
    t.measured_damping_ratio = hdf5::read_vector(file, g.get(), "measured_damping_ratio");
    t.simulated_damping_ratio = hdf5::read_vector(file, g.get(), "simulated_damping_ratio");
    t.damping_sigma = hdf5::read_vector(file, g.get(), "damping_sigma");
    t.dem_damping_sigma = hdf5::read_vector(file, g.get(), "dem_damping_sigma");
    t.measured_frequency_hz = hdf5::read_vector(file, g.get(), "measured_frequency_hz");
    t.simulated_frequency_hz = hdf5::read_vector(file, g.get(), "simulated_frequency_hz");
    t.frequency_sigma = hdf5::read_vector(file, g.get(), "relative_frequency_sigma");
    t.dem_frequency_sigma = hdf5::read_vector(file, g.get(), "dem_relative_frequency_sigma");
    for (const auto* v : {&t.measured_damping_ratio,
                          &t.simulated_damping_ratio,
                          &t.damping_sigma,
                          &t.dem_damping_sigma,
                          &t.measured_frequency_hz,
                          &t.simulated_frequency_hz,
                          &t.frequency_sigma,
                          &t.dem_frequency_sigma}) {
      if (v->size() != t.amplitude_m.size())
        throw Error(message(path.string(), ": /targets/", name, " has columns of unequal length"));
    }
    // A prediction band's measurement part: the likelihood's sigma (the measurement and the DEM's
    // scatter over the measured releases), which errs on the wide side.
    damping_sigma.insert(damping_sigma.end(), t.damping_sigma.begin(), t.damping_sigma.end());
    frequency_sigma.insert(
        frequency_sigma.end(), t.frequency_sigma.begin(), t.frequency_sigma.end());
    f.targets.push_back(std::move(t));
  }
  f.measured_damping_sigma = median(damping_sigma);
  f.measured_frequency_sigma = median(frequency_sigma);
  return f;
}

std::vector<std::pair<std::string, double>> read_fitted_keys(const fs::path& path) {
  const FitSummary f = read_fit(path);
  std::vector<std::pair<std::string, double>> out;
  for (std::size_t k = 0; k < f.values.size(); ++k) {
    for (const auto& key : f.keys[k]) out.emplace_back(key, f.values[k]);
  }
  return out;
}

std::vector<std::vector<std::pair<std::string, double>>> posterior_draws(const FitSummary& fit,
                                                                         std::size_t count) {
  const std::size_t n = fit.names.size();
  std::vector<std::vector<std::pair<std::string, double>>> out;
  // Systematic resampling: the points at cumulative weights (k + 0.5) / count.
  double cumulative = 0.0;
  std::size_t i = 0;
  for (std::size_t k = 0; k < count; ++k) {
    const double target = (static_cast<double>(k) + 0.5) / static_cast<double>(count);
    while (i + 1 < fit.posterior.weight.size() && cumulative + fit.posterior.weight[i] < target) {
      cumulative += fit.posterior.weight[i];
      ++i;
    }
    std::vector<std::pair<std::string, double>> draw;
    for (std::size_t p = 0; p < n; ++p) {
      for (const auto& key : fit.keys[p])
        draw.emplace_back(key, fit.posterior.parameters[i * n + p]);
    }
    out.push_back(std::move(draw));
  }
  return out;
}

}  // namespace damprig::dem_fit
