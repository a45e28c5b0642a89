#include "damprig/rig/results.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"
#include "damprig/core/version.hpp"
#include "hdf5_file.hpp"

namespace damprig::rig {
namespace {

using damprig::detail::message;
constexpr const char* kFormat = "damprig-results";

}  // namespace

void write_results(const std::filesystem::path& path,
                   const std::vector<RecordingReduction>& recordings,
                   const std::vector<DampingZones>& zones,
                   Metadata provenance) {
  provenance["tool"] = std::string("damprig");
  provenance["version"] = std::string(damprig::version());
  provenance["commit"] = std::string(damprig::git_commit());
  hdf5::write_file_atomically(path, [&](hdf5::File& file) {
    hdf5::write_attribute(file, file.root(), "format", std::string(kFormat));
    hdf5::write_attribute(file, file.root(), "format_version", 1.0);
    hdf5::write_attribute_group(file, file.root(), "provenance", provenance);
    const auto recordings_group = hdf5::create_group(file, file.root(), "recordings");
    const auto decays_group = hdf5::create_group(file, file.root(), "decays");
    for (const RecordingReduction& r : recordings) {
      const auto g = hdf5::create_group(file, recordings_group.get(), r.recording);
      hdf5::write_attribute(file, g.get(), "path", r.path.string());
      hdf5::write_attribute(file, g.get(), "sha256", r.sha256);
      hdf5::write_attribute(file, g.get(), "error", r.error);
      hdf5::write_attribute(file, g.get(), "decays", static_cast<double>(r.decays.size()));
      for (const DecayResult& d : r.decays) {
        const Metadata scalars{
            {"recording", d.recording},
            {"index", static_cast<double>(d.index)},
            {"configuration", d.configuration},
            {"container_id", d.container_id},
            {"ball_diameter_m", d.ball_diameter_m},
            {"radius_m", d.radius_m},
            {"accepted", d.accepted ? 1.0 : 0.0},
            {"reason", d.reason},
            {"status", std::string(reduce::to_string(d.analysis.status))},
            {"rotation_speed_rev_s", d.rotation_speed_rev_s},
            {"gamma_r", d.gamma_r},
            {"strain_to_tip_ratio", d.strain_to_tip_ratio},
            {"release_gamma", d.release_gamma},
            {"start_time_s", d.analysis.start_time_s},
            {"end_time_s", d.analysis.end_time_s},
            {"cycles", static_cast<double>(d.analysis.cycles)},
            {"initial_amplitude_m", d.analysis.initial_amplitude},
            {"natural_frequency_hz", d.analysis.natural_frequency_hz},
            {"damping_ratio", d.analysis.damping_ratio},
            {"natural_frequency_hz_logdec", d.analysis.natural_frequency_hz_logdec},
            {"damping_ratio_logdec", d.analysis.damping_ratio_logdec},
            {"natural_frequency_hz_freevib", d.analysis.natural_frequency_hz_freevib},
            {"damping_ratio_freevib", d.analysis.damping_ratio_freevib}};
        hdf5::write_attribute_group(file, decays_group.get(), decay_id(d), scalars);
        const auto dg = hdf5::open_group(file, decays_group.get(), decay_id(d));
        std::vector<double> t, a, f, zeta, gamma, ratio, cycle, f_error, zeta_error;
        for (const DecayCurvePoint& p : d.curve) {
          f_error.push_back(p.natural_frequency_std_error_hz);
          zeta_error.push_back(p.damping_ratio_std_error);
          cycle.push_back(static_cast<double>(p.cycle));
          t.push_back(p.time_s);
          a.push_back(p.amplitude_m);
          f.push_back(p.natural_frequency_hz);
          zeta.push_back(p.damping_ratio);
          gamma.push_back(p.gamma);
          ratio.push_back(std::isfinite(p.gamma_ratio) ? p.gamma_ratio : -1.0);
        }
        hdf5::write_vector(file, dg.get(), "t_s", t);
        hdf5::write_vector(file, dg.get(), "amplitude_m", a);
        hdf5::write_vector(file, dg.get(), "natural_frequency_hz", f);
        hdf5::write_vector(file, dg.get(), "damping_ratio", zeta);
        hdf5::write_vector(file, dg.get(), "gamma", gamma);
        hdf5::write_vector(file, dg.get(), "gamma_over_gamma_r", ratio);
        hdf5::write_vector(file, dg.get(), "cycle", cycle);
        hdf5::write_vector(file, dg.get(), "natural_frequency_std_error_hz", f_error);
        hdf5::write_vector(file, dg.get(), "damping_ratio_std_error", zeta_error);
        hdf5::write_attribute(file, dg.get(), "segment_start_s", d.segment_start_s);
        hdf5::write_attribute(file, dg.get(), "sample_rate_hz", d.sample_rate_hz);
        hdf5::write_vector(file, dg.get(), "tip_displacement_m", d.tip_displacement_m);
      }
    }
    const auto zones_group = hdf5::create_group(file, file.root(), "zones");
    for (const DampingZones& z : zones) {
      const Metadata values{{"status", z.status},
                            {"points", static_cast<double>(z.points)},
                            {"transition_gamma_ratio", z.transition_gamma_ratio},
                            {"low_zone_damping_ratio", z.low_zone_damping_ratio},
                            {"high_zone_damping_ratio", z.high_zone_damping_ratio},
                            {"release_gamma", z.release_gamma},
                            {"high_zone_limit_gamma_r", z.high_zone_limit_gamma_r},
                            {"low_zone_limit_gamma_r", z.low_zone_limit_gamma_r},
                            {"reference_damping_ratio", z.reference_damping_ratio}};
      hdf5::write_attribute_group(file, zones_group.get(), z.configuration, values);
    }
  });
}

std::string decay_id(const DecayResult& decay) {
  return std::filesystem::path(decay.recording).stem().string() + "_decay" +
         std::to_string(decay.index);
}

ResultsFile read_results(const std::filesystem::path& path) {
  const auto file = hdf5::File::open_read_only(path);
  const auto root = hdf5::read_attributes(file, file.root(), "the root group");
  if (hdf5::attribute_text(root, "format") != kFormat) {
    throw Error(message(
        path.string(), ": not a damprig results file (root attribute format != '", kFormat, "')"));
  }
  ResultsFile out;
  {
    const auto g = hdf5::open_group(file, file.root(), "provenance");
    out.provenance = hdf5::read_attributes(file, g.get(), "/provenance");
  }
  const auto decays = hdf5::open_group(file, file.root(), "decays");
  for (const auto& name : hdf5::link_names(file, decays.get(), "/decays")) {
    const auto g = hdf5::open_group(file, decays.get(), name);
    const auto a = hdf5::read_attributes(file, g.get(), "/decays/" + name);
    DecayResult d;
    d.recording = hdf5::attribute_text(a, "recording");
    d.index = static_cast<std::size_t>(hdf5::attribute_number(a, "index"));
    d.configuration = hdf5::attribute_text(a, "configuration");
    d.container_id = hdf5::attribute_text(a, "container_id");
    d.ball_diameter_m = hdf5::attribute_number(a, "ball_diameter_m");
    d.radius_m = hdf5::attribute_number(a, "radius_m");
    d.accepted = hdf5::attribute_number(a, "accepted") > 0.5;
    d.reason = hdf5::attribute_text(a, "reason");
    d.rotation_speed_rev_s = hdf5::attribute_number(a, "rotation_speed_rev_s");
    d.gamma_r = hdf5::attribute_number(a, "gamma_r");
    d.strain_to_tip_ratio = hdf5::attribute_number(a, "strain_to_tip_ratio");
    d.release_gamma = hdf5::attribute_number(a, "release_gamma");
    d.analysis.start_time_s = hdf5::attribute_number(a, "start_time_s");
    d.analysis.end_time_s = hdf5::attribute_number(a, "end_time_s");
    const std::string status = hdf5::attribute_text(a, "status");
    bool known = false;
    for (auto v : {reduce::DecayStatus::kOk,
                   reduce::DecayStatus::kTooShort,
                   reduce::DecayStatus::kNoDecayFound,
                   reduce::DecayStatus::kTooFewCycles,
                   reduce::DecayStatus::kFitNotConverged}) {
      if (status == reduce::to_string(v)) {
        d.analysis.status = v;
        known = true;
      }
    }
    if (!known)
      throw Error(
          message(path.string(), ": /decays/", name, " has an unknown status '", status, "'"));
    d.analysis.cycles = static_cast<std::size_t>(hdf5::attribute_number(a, "cycles"));
    d.analysis.natural_frequency_hz_logdec =
        hdf5::attribute_number(a, "natural_frequency_hz_logdec");
    d.analysis.natural_frequency_hz_freevib =
        hdf5::attribute_number(a, "natural_frequency_hz_freevib");
    d.analysis.natural_frequency_hz = hdf5::attribute_number(a, "natural_frequency_hz");
    d.analysis.damping_ratio = hdf5::attribute_number(a, "damping_ratio");
    d.analysis.damping_ratio_logdec = hdf5::attribute_number(a, "damping_ratio_logdec");
    d.analysis.damping_ratio_freevib = hdf5::attribute_number(a, "damping_ratio_freevib");
    d.analysis.initial_amplitude = hdf5::attribute_number(a, "initial_amplitude_m");
    d.segment_start_s = hdf5::attribute_number(a, "segment_start_s");
    d.sample_rate_hz = hdf5::attribute_number(a, "sample_rate_hz");
    d.tip_displacement_m = hdf5::read_vector(file, g.get(), "tip_displacement_m");
    const auto t = hdf5::read_vector(file, g.get(), "t_s");
    const auto amp = hdf5::read_vector(file, g.get(), "amplitude_m");
    const auto f = hdf5::read_vector(file, g.get(), "natural_frequency_hz");
    const auto zeta = hdf5::read_vector(file, g.get(), "damping_ratio");
    const auto gamma = hdf5::read_vector(file, g.get(), "gamma");
    const auto ratio = hdf5::read_vector(file, g.get(), "gamma_over_gamma_r");
    // Files written before the curves carried their cycle number count the points instead.
    const auto cycle = hdf5::has_link(g.get(), "cycle") ? hdf5::read_vector(file, g.get(), "cycle")
                                                        : std::vector<double>{};
    // The points' standard errors, where the file holds them (NaN: none).
    const auto optional_column = [&](const char* column_name) {
      return hdf5::has_link(g.get(), column_name)
                 ? hdf5::read_vector(file, g.get(), column_name)
                 : std::vector<double>(t.size(), std::numeric_limits<double>::quiet_NaN());
    };
    const auto f_error = optional_column("natural_frequency_std_error_hz");
    const auto zeta_error = optional_column("damping_ratio_std_error");
    for (const auto* column : {&amp, &f, &zeta, &gamma, &ratio, &f_error, &zeta_error}) {
      if (column->size() != t.size())
        throw Error(
            message(path.string(), ": /decays/", name, " has curve columns of unequal length"));
    }
    for (std::size_t k = 0; k < t.size(); ++k) {
      d.curve.push_back({t[k],
                         amp[k],
                         f[k],
                         zeta[k],
                         gamma[k],
                         ratio[k] < 0.0 ? std::numeric_limits<double>::infinity() : ratio[k],
                         k < cycle.size() ? static_cast<std::size_t>(cycle[k]) : k,
                         f_error[k],
                         zeta_error[k]});
    }
    out.decays.push_back(std::move(d));
  }
  const auto zones = hdf5::open_group(file, file.root(), "zones");
  for (const auto& name : hdf5::link_names(file, zones.get(), "/zones")) {
    const auto g = hdf5::open_group(file, zones.get(), name);
    const auto a = hdf5::read_attributes(file, g.get(), "/zones/" + name);
    DampingZones z;
    z.configuration = name;
    z.status = hdf5::attribute_text(a, "status");
    z.points = static_cast<std::size_t>(hdf5::attribute_number(a, "points"));
    z.transition_gamma_ratio = hdf5::attribute_number(a, "transition_gamma_ratio");
    z.low_zone_damping_ratio = hdf5::attribute_number(a, "low_zone_damping_ratio");
    z.high_zone_damping_ratio = hdf5::attribute_number(a, "high_zone_damping_ratio");
    z.release_gamma = hdf5::attribute_number(a, "release_gamma");
    z.high_zone_limit_gamma_r = hdf5::attribute_number(a, "high_zone_limit_gamma_r");
    z.low_zone_limit_gamma_r = hdf5::attribute_number(a, "low_zone_limit_gamma_r");
    z.reference_damping_ratio = hdf5::attribute_number(a, "reference_damping_ratio");
    out.zones.push_back(z);
  }
  return out;
}

}  // namespace damprig::rig
