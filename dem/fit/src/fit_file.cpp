// FIT.h5 (docs/dem-fit.md, "FIT.h5") and the calibrated case files.
#include <toml++/toml.h>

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
  hdf5::write_file_atomically(path, [&](hdf5::File& file) {
    const hid_t root = file.root();
    hdf5::write_attribute(file, root, "format", std::string("damprig-fit"));
    hdf5::write_attribute(file, root, "format_version", 1.0);
    hdf5::write_attribute(file, root, "name", config.name);
    hdf5::write_attribute(file, root, "status", r.status);
    hdf5::write_attribute(file, root, "cost", r.cost);
    hdf5::write_attribute(file, root, "reduced_chi_square", r.reduced_chi_square);
    hdf5::write_attribute(file, root, "consistent_with_noise", r.consistent_with_noise ? 1.0 : 0.0);
    hdf5::write_attribute(file, root, "iterations", static_cast<double>(r.iterations));
    hdf5::write_attribute(file, root, "seed", static_cast<double>(config.seed));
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
                            std::string(p.transform == Transform::kLog ? "log" : "logit"));
      hdf5::write_attribute(file, g.get(), "value", r.values[k]);
      hdf5::write_attribute(file, g.get(), "std_error", r.std_errors[k]);
      hdf5::write_attribute(file, g.get(), "start", p.start);
      hdf5::write_attribute(file, g.get(), "lower", p.lower);
      hdf5::write_attribute(file, g.get(), "upper", p.upper);
      if (!r.seed_scatter.empty())
        hdf5::write_attribute(file, g.get(), "seed_scatter", r.seed_scatter[k]);
      if (!r.sensitivity.empty())
        hdf5::write_attribute(file, g.get(), "sensitivity", r.sensitivity[k]);
    }
    hdf5::write_array(file, parameters.get(), "correlation", {n, n}, r.correlation);
    hdf5::write_vector(file, parameters.get(), "singular_values", r.singular_values);
    hdf5::write_array(
        file, parameters.get(), "right_singular_vectors", {n, n}, r.right_singular_vectors);

    const auto solver = hdf5::create_group(file, root, "solver");
    hdf5::write_attribute(file, solver.get(), "report", r.solver_report);
    hdf5::write_vector(file, solver.get(), "iteration_cost", r.iteration_cost);

    const auto explored = hdf5::create_group(file, root, "explored");
    std::vector<double> points;
    std::vector<double> costs;
    for (const auto& e : r.explored) {
      points.insert(points.end(), e.parameters.begin(), e.parameters.end());
      costs.push_back(e.cost);
    }
    hdf5::write_array(file, explored.get(), "parameters", {r.explored.size(), n}, points);
    hdf5::write_vector(file, explored.get(), "cost", costs);

    const auto simulations = hdf5::create_group(file, root, "simulations");
    std::vector<double> target;
    std::vector<double> seed;
    std::vector<double> ok;
    std::vector<double> cost;
    std::vector<double> steps;
    std::vector<double> values;
    std::vector<double> offset{0.0};
    std::vector<double> amplitude;
    std::vector<double> frequency;
    std::vector<double> damping;
    std::map<std::string, hdf5::AttributeValue> errors;
    for (std::size_t k = 0; k < r.simulations.size(); ++k) {
      const SimulatedDecay& s = r.simulations[k];
      target.push_back(static_cast<double>(s.target));
      seed.push_back(static_cast<double>(s.seed));
      ok.push_back(s.ok ? 1.0 : 0.0);
      cost.push_back(s.cost);
      steps.push_back(static_cast<double>(s.steps));
      values.insert(values.end(), s.parameters.begin(), s.parameters.end());
      amplitude.insert(amplitude.end(), s.amplitude_m.begin(), s.amplitude_m.end());
      frequency.insert(frequency.end(), s.frequency_hz.begin(), s.frequency_hz.end());
      damping.insert(damping.end(), s.damping_ratio.begin(), s.damping_ratio.end());
      offset.push_back(static_cast<double>(amplitude.size()));
      if (!s.ok) errors[numbered("run_", k)] = s.error;
    }
    hdf5::write_vector(file, simulations.get(), "target", target);
    hdf5::write_vector(file, simulations.get(), "seed", seed);
    hdf5::write_vector(file, simulations.get(), "ok", ok);
    hdf5::write_vector(file, simulations.get(), "cost", cost);
    hdf5::write_vector(file, simulations.get(), "steps", steps);
    hdf5::write_array(file, simulations.get(), "parameters", {r.simulations.size(), n}, values);
    hdf5::write_vector(file, simulations.get(), "curve_offset", offset);
    hdf5::write_vector(file, simulations.get(), "amplitude_m", amplitude);
    hdf5::write_vector(file, simulations.get(), "natural_frequency_hz", frequency);
    hdf5::write_vector(file, simulations.get(), "damping_ratio", damping);
    hdf5::write_attribute_group(file, simulations.get(), "errors", errors);

    const auto targets = hdf5::create_group(file, root, "targets");
    for (std::size_t t = 0; t < r.targets.size(); ++t) {
      const TargetResiduals& tr = r.targets[t];
      const auto g = hdf5::create_group(file, targets.get(), numbered("t", t));
      hdf5::write_attribute(file, g.get(), "name", tr.name);
      hdf5::write_attribute(file, g.get(), "case_file", config.targets[t].case_file.string());
      hdf5::write_attribute(file, g.get(), "calibrated_case", r.calibrated_cases[t]);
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

FitSummary read_fit(const fs::path& path) {
  if (!fs::exists(path)) throw Error(message(path.string(), ": no such file"));
  const hdf5::File file = hdf5::File::open_read_only(path);
  const auto top = hdf5::read_attributes(file, file.root(), "/");
  if (hdf5::attribute_text(top, "format") != "damprig-fit") {
    throw Error(
        message(path.string(), ": not a FIT.h5 of damprig dem fit (no format 'damprig-fit')"));
  }
  FitSummary f;
  f.name = hdf5::attribute_text(top, "name");
  f.status = hdf5::attribute_text(top, "status");
  f.reduced_chi_square = hdf5::attribute_number(top, "reduced_chi_square");
  const auto parameters = hdf5::open_group(file, file.root(), "parameters");
  for (const auto& name : hdf5::link_names(file, parameters.get(), "/parameters")) {
    if (name.rfind('p', 0) != 0 || name.size() != 4) continue;
    const auto g = hdf5::open_group(file, parameters.get(), name);
    const auto a = hdf5::read_attributes(file, g.get(), "/parameters/" + name);
    f.names.push_back(hdf5::attribute_text(a, "name"));
    f.values.push_back(hdf5::attribute_number(a, "value"));
    f.std_errors.push_back(hdf5::attribute_number(a, "std_error"));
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
  const auto explored = hdf5::open_group(file, file.root(), "explored");
  std::vector<std::size_t> shape;
  const auto points = hdf5::read_array(file, explored.get(), "parameters", shape);
  const auto costs = hdf5::read_vector(file, explored.get(), "cost");
  if (!costs.empty() && (shape.size() != 2 || shape[0] != costs.size() || shape[1] != n)) {
    throw Error(
        message(path.string(), ": /explored/parameters does not match its costs and parameters"));
  }
  for (std::size_t k = 0; k < costs.size(); ++k) {
    f.explored.push_back(
        {std::vector<double>(points.begin() + static_cast<std::ptrdiff_t>(k * n),
                             points.begin() + static_cast<std::ptrdiff_t>((k + 1) * n)),
         costs[k]});
  }
  const auto targets = hdf5::open_group(file, file.root(), "targets");
  for (const auto& name : hdf5::link_names(file, targets.get(), "/targets")) {
    const auto g = hdf5::open_group(file, targets.get(), name);
    TargetResiduals t;
    t.name = hdf5::attribute_text(hdf5::read_attributes(file, g.get(), "/targets/" + name), "name");
    t.amplitude_m = hdf5::read_vector(file, g.get(), "amplitude_m");
    t.measured_damping_ratio = hdf5::read_vector(file, g.get(), "measured_damping_ratio");
    t.simulated_damping_ratio = hdf5::read_vector(file, g.get(), "simulated_damping_ratio");
    t.damping_sigma = hdf5::read_vector(file, g.get(), "damping_sigma");
    t.measured_frequency_hz = hdf5::read_vector(file, g.get(), "measured_frequency_hz");
    t.simulated_frequency_hz = hdf5::read_vector(file, g.get(), "simulated_frequency_hz");
    t.frequency_sigma = hdf5::read_vector(file, g.get(), "relative_frequency_sigma");
    for (const auto* v : {&t.measured_damping_ratio,
                          &t.simulated_damping_ratio,
                          &t.damping_sigma,
                          &t.measured_frequency_hz,
                          &t.simulated_frequency_hz,
                          &t.frequency_sigma}) {
      if (v->size() != t.amplitude_m.size())
        throw Error(message(path.string(), ": /targets/", name, " has columns of unequal length"));
    }
    f.targets.push_back(std::move(t));
  }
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

}  // namespace damprig::dem_fit
