#include "damprig/rig/system_characterization.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"
#include "damprig/core/version.hpp"
#include "damprig/rig/reduction.hpp"
#include "hdf5_file.hpp"

namespace damprig::rig {
namespace {

double median(std::vector<double> v) {
  auto middle = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), middle, v.end());
  return *middle;
}

}  // namespace

SystemCharacterization characterize_system(const std::vector<RecordingReduction>& recordings,
                                           const BeamModel& beam) {
  SystemCharacterization out;
  std::vector<const DecayResult*> empty;
  for (const auto& r : recordings) {
    for (const auto& d : r.decays) {
      const auto& c = d.configuration;
      if (d.accepted && is_empty_container(c)) empty.push_back(&d);
    }
  }
  std::sort(empty.begin(), empty.end(), [](const DecayResult* a, const DecayResult* b) {
    return a->rotation_speed_rev_s < b->rotation_speed_rev_s;
  });
  for (std::size_t i = 0; i < empty.size();) {
    std::size_t j = i;
    std::vector<double> speed, f, zeta;
    while (j < empty.size() &&
           empty[j]->rotation_speed_rev_s <= empty[i]->rotation_speed_rev_s * 1.02 + 1e-6) {
      speed.push_back(empty[j]->rotation_speed_rev_s);
      f.push_back(empty[j]->analysis.natural_frequency_hz);
      zeta.push_back(empty[j]->analysis.damping_ratio);
      ++j;
    }
    SystemPoint p;
    p.rotation_speed_rev_s = median(speed);
    p.natural_frequency_hz = median(f);
    p.damping_ratio = median(zeta);
    p.decays = j - i;
    const double omega = 2.0 * std::numbers::pi * p.natural_frequency_hz;
    p.equivalent_mass_kg = beam.at(p.rotation_speed_rev_s).modal_mass_kg;
    p.equivalent_stiffness_n_m = p.equivalent_mass_kg * omega * omega;
    p.equivalent_damping_n_s_m = 2.0 * p.damping_ratio * p.equivalent_mass_kg * omega;
    out.points.push_back(p);
    i = j;
  }
  if (out.points.size() < 3) {
    out.status = "fewer than three rotation speeds with empty-container decays";
    return out;
  }
  const auto n = static_cast<Eigen::Index>(out.points.size());
  Eigen::MatrixXd design(n, 2);
  Eigen::VectorXd target(n);
  double max_speed = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& p = out.points[static_cast<std::size_t>(i)];
    design(i, 0) = 1.0;
    design(i, 1) = p.rotation_speed_rev_s * p.rotation_speed_rev_s;
    target(i) = p.natural_frequency_hz * p.natural_frequency_hz;
    max_speed = std::max(max_speed, p.rotation_speed_rev_s);
  }
  const Eigen::Vector2d fit = design.colPivHouseholderQr().solve(target);
  const double variance = (target - design * fit).squaredNorm() / static_cast<double>(n - 2);
  const Eigen::Matrix2d covariance = variance * (design.transpose() * design).inverse();
  out.natural_frequency_at_rest_hz = std::sqrt(std::max(fit(0), 0.0));
  out.southwell_coefficient = fit(1);
  out.southwell_standard_error = std::sqrt(covariance(1, 1));
  out.model_southwell_coefficient = max_speed > 0.0 ? beam.southwell_coefficient(max_speed) : 0.0;
  return out;
}

void write_system(const std::filesystem::path& path,
                  const SystemCharacterization& s,
                  Metadata provenance) {
  provenance["tool"] = std::string("damprig");
  provenance["version"] = std::string(damprig::version());
  provenance["commit"] = std::string(damprig::git_commit());
  hdf5::write_file_atomically(path, [&](hdf5::File& file) {
    hdf5::write_attribute(file, file.root(), "format", std::string("damprig-system"));
    hdf5::write_attribute(file, file.root(), "format_version", 1.0);
    hdf5::write_attribute(file, file.root(), "status", s.status);
    hdf5::write_attribute(
        file, file.root(), "natural_frequency_at_rest_hz", s.natural_frequency_at_rest_hz);
    hdf5::write_attribute(file, file.root(), "southwell_coefficient", s.southwell_coefficient);
    hdf5::write_attribute(
        file, file.root(), "southwell_standard_error", s.southwell_standard_error);
    hdf5::write_attribute(
        file, file.root(), "model_southwell_coefficient", s.model_southwell_coefficient);
    hdf5::write_attribute_group(file, file.root(), "provenance", provenance);
    std::vector<double> omega, f, zeta, m, k, c, count;
    for (const auto& p : s.points) {
      omega.push_back(p.rotation_speed_rev_s);
      f.push_back(p.natural_frequency_hz);
      zeta.push_back(p.damping_ratio);
      m.push_back(p.equivalent_mass_kg);
      k.push_back(p.equivalent_stiffness_n_m);
      c.push_back(p.equivalent_damping_n_s_m);
      count.push_back(static_cast<double>(p.decays));
    }
    hdf5::write_vector(file, file.root(), "rotation_speed_rev_s", omega);
    hdf5::write_vector(file, file.root(), "natural_frequency_hz", f);
    hdf5::write_vector(file, file.root(), "damping_ratio", zeta);
    hdf5::write_vector(file, file.root(), "equivalent_mass_kg", m);
    hdf5::write_vector(file, file.root(), "equivalent_stiffness_n_m", k);
    hdf5::write_vector(file, file.root(), "equivalent_damping_n_s_m", c);
    hdf5::write_vector(file, file.root(), "decays", count);
  });
}

SystemCharacterization read_system(const std::filesystem::path& path) {
  const auto file = hdf5::File::open_read_only(path);
  const auto root = hdf5::read_attributes(file, file.root(), "the root group");
  const auto text = [&](const char* key) { return hdf5::attribute_text(root, key); };
  const auto number = [&](const char* key) { return hdf5::attribute_number(root, key); };
  if (text("format") != "damprig-system") {
    throw Error(damprig::detail::message(
        path.string(), ": not a damprig system file (from damprig characterize)"));
  }
  SystemCharacterization s;
  s.status = text("status");
  s.natural_frequency_at_rest_hz = number("natural_frequency_at_rest_hz");
  s.southwell_coefficient = number("southwell_coefficient");
  s.southwell_standard_error = number("southwell_standard_error");
  s.model_southwell_coefficient = number("model_southwell_coefficient");
  const auto omega = hdf5::read_vector(file, file.root(), "rotation_speed_rev_s");
  const auto f = hdf5::read_vector(file, file.root(), "natural_frequency_hz");
  const auto zeta = hdf5::read_vector(file, file.root(), "damping_ratio");
  const auto m = hdf5::read_vector(file, file.root(), "equivalent_mass_kg");
  const auto k = hdf5::read_vector(file, file.root(), "equivalent_stiffness_n_m");
  const auto c = hdf5::read_vector(file, file.root(), "equivalent_damping_n_s_m");
  const auto count = hdf5::read_vector(file, file.root(), "decays");
  for (std::size_t i = 0; i < omega.size(); ++i) {
    s.points.push_back(
        {omega[i], f[i], zeta[i], m[i], k[i], c[i], static_cast<std::size_t>(count[i])});
  }
  return s;
}

}  // namespace damprig::rig
