#include "damprig/dem_fit/prediction.hpp"

#include <algorithm>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>

#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"
#include "damprig/core/parallel_jobs.hpp"
#include "damprig/dem/procedure.hpp"
#include "damprig/dem_fit/damping_curve.hpp"
#include "damprig/dem_recording/run_recording.hpp"
#include "damprig/rig/reduction.hpp"
#include "hdf5_file.hpp"

namespace damprig::dem_fit {
namespace {

namespace fs = std::filesystem;
using damprig::detail::message;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kG0 = 9.81;
// Measured cycles a bin needs to be compared with the band.
constexpr int kMinMeasuredPoints = 3;
// Draw j of a curve runs at seed + kPredictSeedOffset + kDrawSeedOffset + j.
constexpr std::uint64_t kDrawSeedOffset = 1000;

std::string numbered(const char* prefix, std::size_t k) {
  std::string digits = std::to_string(k);
  if (digits.size() < 3) digits.insert(0, 3 - digits.size(), '0');
  return prefix + digits;
}

std::string speed_tag(double speed) {
  char tag[32];
  std::snprintf(tag, sizeof tag, "%05.2frps", speed);
  return tag;
}

struct Job {
  std::size_t curve = 0;
  bool best = false;  // the best point's run (recorded) or a posterior draw
  dem::DemCase c;
  fs::path output;  // the best point's recording
};

std::vector<double> column_mean(const std::vector<std::vector<double>>& rows, std::size_t b) {
  std::vector<double> v;
  for (const auto& r : rows) {
    if (std::isfinite(r[b])) v.push_back(r[b]);
  }
  return v;
}

double mean_of(const std::vector<double>& v) {
  if (v.empty()) return kNaN;
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

double variance_of(const std::vector<double>& v) {
  if (v.size() < 2) return kNaN;
  const double m = mean_of(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return s / static_cast<double>(v.size() - 1);
}

}  // namespace

Prediction predict(const fs::path& fit_file,
                   const FitSummary& fit,
                   const dem_recording::Sweep& sweep,
                   const fs::path& folder,
                   const PredictionSettings& settings,
                   const std::string& version,
                   const std::string& commit) {
  DAMPRIG_CHECK(settings.draws >= 3, "a prediction band needs at least three draws");
  const auto fitted = [&] {
    std::vector<std::pair<std::string, double>> keys;
    for (std::size_t k = 0; k < fit.values.size(); ++k) {
      for (const auto& key : fit.keys[k]) keys.emplace_back(key, fit.values[k]);
    }
    return keys;
  }();
  const auto draws = posterior_draws(fit, static_cast<std::size_t>(settings.draws));
  const auto base_runs = dem_recording::sweep_runs(sweep, folder);
  const rig::ReductionSettings reduction =
      settings.measured ? reduction_settings_of(*settings.measured) : rig::ReductionSettings{};
  const std::uint64_t first = static_cast<std::uint64_t>(fit.seed) + kPredictSeedOffset;

  Prediction out;
  std::vector<Job> jobs;
  for (std::size_t i = 0; i < base_runs.size(); ++i) {
    dem::DemCase base = base_runs[i].c;
    // The beam at each speed from the system characterisation when given: no number typed twice.
    if (settings.system)
      apply_system_beam(
          base, *settings.system, message(fit_file.string(), " for ", base.source.string()));
    const auto with = [&](const std::vector<std::pair<std::string, double>>& keys,
                          std::uint64_t seed) {
      dem::DemCase c = base;
      for (const auto& [key, value] : keys) apply_parameter(c, key, value, base);
      c.seed = seed;
      try {
        dem::validate_dem_case(c);
      } catch (const Error& e) {
        throw Error(message(fit_file.string(),
                            ": the fitted parameters do not fit ",
                            c.source.string(),
                            ": ",
                            e.what()));
      }
      return c;
    };
    PredictedCurve curve;
    curve.case_file = base.source;
    curve.rotation_speed_rev_s = base.rotation_speed_rev_s;
    curve.gamma_r =
        base.radius_m * std::pow(2.0 * std::numbers::pi * base.rotation_speed_rev_s, 2) / kG0;
    out.curves.push_back(std::move(curve));
    for (int k = 0; k < fit.seeds_per_point; ++k) {
      Job j;
      j.curve = i;
      j.best = true;
      j.c = with(fitted, first + static_cast<std::uint64_t>(k));
      j.output =
          folder / (base.source.stem().string() + "_" + speed_tag(base.rotation_speed_rev_s) +
                    "_s" + std::to_string(j.c.seed) + ".h5");
      out.recordings.push_back({j.c, j.output});
      jobs.push_back(std::move(j));
    }
    for (std::size_t d = 0; d < draws.size(); ++d) {
      Job j;
      j.curve = i;
      j.c = with(draws[d], first + kDrawSeedOffset + d);
      jobs.push_back(std::move(j));
    }
  }

  // Every run, in memory; the best point's are written as recordings.
  fs::create_directories(folder);
  std::vector<SimulatedDecay> reduced(jobs.size());
  std::vector<rig::Recording> recordings(jobs.size());
  damprig::run_jobs(
      jobs.size(),
      std::max(1, settings.threads),
      [&](std::size_t k) {
        const Job& j = jobs[k];
        try {
          const dem::DemRunResult run = dem::run_dem_case(j.c);
          const std::string sha = damprig::sha256_file(j.c.source);
          reduced[k] = reduce_run(j.c, run, reduction, "", sha);
          if (j.best) {
            dem_recording::RunProvenance p;
            p.tool = "damprig dem predict";
            p.version = version;
            p.commit = commit;
            p.case_sha256 = sha;
            // Recorded with the cam's hold before the release, so that `damprig reduce` accepts it
            // as it accepts the campaign's records.
            recordings[k] = dem_recording::with_lead_in(dem_recording::run_recording(j.c, run, p),
                                                        kReleaseLeadInS);
          }
        } catch (const std::exception& e) {
          reduced[k].ok = false;
          reduced[k].error = e.what();
          if (j.best) {
            throw Error(message(j.c.source.string(),
                                " at ",
                                j.c.rotation_speed_rev_s,
                                " rev/s (seed ",
                                j.c.seed,
                                "): ",
                                e.what()));
          }
        }
      },
      settings.progress);
  for (std::size_t k = 0; k < jobs.size(); ++k) {
    if (jobs[k].best) rig::write_recording(jobs[k].output, recordings[k]);
  }

  // Per curve: its bins, the best point's mean, the draws' band and the measurement against it.
  const double t = boost::math::quantile(
      boost::math::students_t(static_cast<double>(settings.draws - 1)), 0.975);
  for (std::size_t i = 0; i < out.curves.size(); ++i) {
    PredictedCurve& curve = out.curves[i];
    std::vector<const SimulatedDecay*> best;
    std::vector<const SimulatedDecay*> drawn;
    for (std::size_t k = 0; k < jobs.size(); ++k) {
      if (jobs[k].curve != i) continue;
      // The name the reduction gives these runs ("T-3mm"), from the best point's recording.
      if (jobs[k].best && curve.configuration.empty())
        curve.configuration = rig::configuration_name(recordings[k]);
      ++curve.runs;
      if (!reduced[k].ok) {
        ++curve.failed_runs;
        continue;
      }
      (jobs[k].best ? best : drawn).push_back(&reduced[k]);
    }
    if (best.empty() || drawn.size() < 3) {
      curve.error = message("too few runs were reduced (",
                            best.size(),
                            " of the best point's, ",
                            drawn.size(),
                            " draws)");
      continue;
    }
    // The measured decays of this configuration at this speed, when a measurement is given.
    std::vector<rig::DecayCurvePoint> measured_points;
    if (settings.measured) {
      for (const auto& d : settings.measured->decays) {
        if (!d.accepted || d.configuration != curve.configuration) continue;
        if (std::abs(d.rotation_speed_rev_s - curve.rotation_speed_rev_s) >
            0.02 * std::max(curve.rotation_speed_rev_s, 0.05))
          continue;
        ++curve.measured_decays;
        measured_points.insert(measured_points.end(), d.curve.begin(), d.curve.end());
      }
    }
    double lo = std::numeric_limits<double>::infinity();
    double hi = 0.0;
    const auto widen = [&](double a) {
      if (a > 0.0 && std::isfinite(a)) {
        lo = std::min(lo, a);
        hi = std::max(hi, a);
      }
    };
    if (!measured_points.empty()) {
      for (const auto& p : measured_points) widen(p.amplitude_m);
    } else {
      for (const auto* s : best) {
        for (double a : s->amplitude_m) widen(a);
      }
    }
    if (!(hi > lo)) {
      curve.error = "no amplitude range to put the prediction on";
      continue;
    }
    hi *= 1.0001;
    const int bins = measured_points.empty() ? settings.bins : 5;
    const auto edges = amplitude_bin_edges(lo, hi, bins);
    std::vector<std::vector<double>> best_zeta, best_f, draw_zeta, draw_f;
    for (const auto* s : best) {
      const auto on = simulated_on_bins(s->amplitude_m, s->frequency_hz, s->damping_ratio, edges);
      best_zeta.push_back(on.damping_ratio);
      best_f.push_back(on.frequency_hz);
    }
    for (const auto* s : drawn) {
      const auto on = simulated_on_bins(s->amplitude_m, s->frequency_hz, s->damping_ratio, edges);
      draw_zeta.push_back(on.damping_ratio);
      draw_f.push_back(on.frequency_hz);
    }
    const BinnedCurve measured =
        measured_points.empty() ? BinnedCurve{}
                                : bin_measured_curve(measured_points, edges, kMinMeasuredPoints);
    const double tq =
        drawn.size() == static_cast<std::size_t>(settings.draws)
            ? t
            : boost::math::quantile(boost::math::students_t(static_cast<double>(drawn.size() - 1)),
                                    0.975);
    for (int b = 0; b < bins; ++b) {
      const auto k = static_cast<std::size_t>(b);
      const double a = std::sqrt(edges[k] * edges[k + 1]);
      const double zeta = mean_of(column_mean(best_zeta, k));
      const double f = mean_of(column_mean(best_f, k));
      const double zeta_half =
          tq * std::sqrt(variance_of(column_mean(draw_zeta, k)) +
                         fit.measured_damping_sigma * fit.measured_damping_sigma);
      const double f_half = tq * std::sqrt(variance_of(column_mean(draw_f, k)) +
                                           std::pow(fit.measured_frequency_sigma * f, 2));
      curve.amplitude_m.push_back(a);
      curve.gamma.push_back(a * std::pow(2.0 * std::numbers::pi * f, 2) / kG0);
      curve.damping_ratio.push_back(zeta);
      curve.damping_lower_95.push_back(zeta - zeta_half);
      curve.damping_upper_95.push_back(zeta + zeta_half);
      curve.frequency_hz.push_back(f);
      curve.frequency_lower_95_hz.push_back(f - f_half);
      curve.frequency_upper_95_hz.push_back(f + f_half);
      const double mz = measured_points.empty() ? kNaN : measured.damping_ratio[k];
      const double mf = measured_points.empty() ? kNaN : measured.frequency_hz[k];
      curve.measured_damping_ratio.push_back(mz);
      curve.measured_frequency_hz.push_back(mf);
      const auto inside = [&](double m, double lower, double upper) {
        if (!std::isfinite(m)) return kNaN;
        ++out.measured_bins;
        const bool in = m >= lower && m <= upper;
        out.inside += in ? 1 : 0;
        return in ? 1.0 : 0.0;
      };
      curve.damping_inside.push_back(inside(mz, zeta - zeta_half, zeta + zeta_half));
      curve.frequency_inside.push_back(inside(mf, f - f_half, f + f_half));
    }
  }

  dem_recording::write_campaign_manifest(sweep, out.recordings, folder);
  hdf5::write_file_atomically(folder / "prediction.h5", [&](hdf5::File& file) {
    const hid_t root = file.root();
    hdf5::write_attribute(file, root, "format", std::string("damprig-prediction"));
    hdf5::write_attribute(file, root, "format_version", 1.0);
    hdf5::write_attribute(file, root, "draws", static_cast<double>(settings.draws));
    hdf5::write_attribute(file, root, "seeds_per_point", static_cast<double>(fit.seeds_per_point));
    hdf5::write_attribute(file, root, "first_seed", static_cast<double>(first));
    hdf5::write_attribute(file, root, "measured_bins", static_cast<double>(out.measured_bins));
    hdf5::write_attribute(file, root, "inside", static_cast<double>(out.inside));
    hdf5::write_attribute_group(file,
                                root,
                                "provenance",
                                {{"tool", std::string("damprig dem predict")},
                                 {"version", version},
                                 {"commit", commit},
                                 {"fit_file", fit_file.string()},
                                 {"fit_file_sha256", damprig::sha256_file(fit_file)},
                                 {"sweep_file", sweep.source.string()},
                                 {"sweep_file_sha256", damprig::sha256_file(sweep.source)}});
    const auto curves = hdf5::create_group(file, root, "curves");
    for (std::size_t i = 0; i < out.curves.size(); ++i) {
      const PredictedCurve& c = out.curves[i];
      const auto g = hdf5::create_group(file, curves.get(), numbered("c", i));
      hdf5::write_attribute(file, g.get(), "configuration", c.configuration);
      hdf5::write_attribute(file, g.get(), "case_file", c.case_file.string());
      hdf5::write_attribute(file, g.get(), "rotation_speed_rev_s", c.rotation_speed_rev_s);
      hdf5::write_attribute(file, g.get(), "gamma_r", c.gamma_r);
      hdf5::write_attribute(file, g.get(), "runs", static_cast<double>(c.runs));
      hdf5::write_attribute(file, g.get(), "failed_runs", static_cast<double>(c.failed_runs));
      hdf5::write_attribute(
          file, g.get(), "measured_decays", static_cast<double>(c.measured_decays));
      hdf5::write_attribute(file, g.get(), "error", c.error);
      hdf5::write_vector(file, g.get(), "amplitude_m", c.amplitude_m);
      hdf5::write_vector(file, g.get(), "gamma", c.gamma);
      hdf5::write_vector(file, g.get(), "damping_ratio", c.damping_ratio);
      hdf5::write_vector(file, g.get(), "damping_lower_95", c.damping_lower_95);
      hdf5::write_vector(file, g.get(), "damping_upper_95", c.damping_upper_95);
      hdf5::write_vector(file, g.get(), "natural_frequency_hz", c.frequency_hz);
      hdf5::write_vector(file, g.get(), "frequency_lower_95_hz", c.frequency_lower_95_hz);
      hdf5::write_vector(file, g.get(), "frequency_upper_95_hz", c.frequency_upper_95_hz);
      hdf5::write_vector(file, g.get(), "measured_damping_ratio", c.measured_damping_ratio);
      hdf5::write_vector(file, g.get(), "measured_natural_frequency_hz", c.measured_frequency_hz);
      hdf5::write_vector(file, g.get(), "damping_inside", c.damping_inside);
      hdf5::write_vector(file, g.get(), "frequency_inside", c.frequency_inside);
    }
  });
  return out;
}

std::vector<PredictedCurve> read_prediction(const fs::path& path) {
  if (!fs::exists(path)) throw Error(message(path.string(), ": no such file"));
  const hdf5::File file = hdf5::File::open_read_only(path);
  const auto top = hdf5::read_attributes(file, file.root(), "/");
  if (hdf5::attribute_text(top, "format") != "damprig-prediction" ||
      hdf5::attribute_number(top, "format_version") != 1.0) {
    throw Error(message(path.string(),
                        ": not a prediction.h5 of damprig dem predict (format "
                        "'damprig-prediction', version 1)"));
  }
  std::vector<PredictedCurve> out;
  const auto curves = hdf5::open_group(file, file.root(), "curves");
  for (const auto& name : hdf5::link_names(file, curves.get(), "/curves")) {
    const auto g = hdf5::open_group(file, curves.get(), name);
    const auto a = hdf5::read_attributes(file, g.get(), "/curves/" + name);
    PredictedCurve c;
    c.configuration = hdf5::attribute_text(a, "configuration");
    c.case_file = hdf5::attribute_text(a, "case_file");
    c.rotation_speed_rev_s = hdf5::attribute_number(a, "rotation_speed_rev_s");
    c.gamma_r = hdf5::attribute_number(a, "gamma_r");
    c.error = hdf5::attribute_text(a, "error");
    c.amplitude_m = hdf5::read_vector(file, g.get(), "amplitude_m");
    c.gamma = hdf5::read_vector(file, g.get(), "gamma");
    c.damping_ratio = hdf5::read_vector(file, g.get(), "damping_ratio");
    c.damping_lower_95 = hdf5::read_vector(file, g.get(), "damping_lower_95");
    c.damping_upper_95 = hdf5::read_vector(file, g.get(), "damping_upper_95");
    c.frequency_hz = hdf5::read_vector(file, g.get(), "natural_frequency_hz");
    c.frequency_lower_95_hz = hdf5::read_vector(file, g.get(), "frequency_lower_95_hz");
    c.frequency_upper_95_hz = hdf5::read_vector(file, g.get(), "frequency_upper_95_hz");
    c.measured_damping_ratio = hdf5::read_vector(file, g.get(), "measured_damping_ratio");
    c.measured_frequency_hz = hdf5::read_vector(file, g.get(), "measured_natural_frequency_hz");
    for (const auto* v : {&c.gamma,
                          &c.damping_ratio,
                          &c.damping_lower_95,
                          &c.damping_upper_95,
                          &c.frequency_hz,
                          &c.frequency_lower_95_hz,
                          &c.frequency_upper_95_hz}) {
      if (v->size() != c.amplitude_m.size())
        throw Error(message(path.string(), ": /curves/", name, " has columns of unequal length"));
    }
    out.push_back(std::move(c));
  }
  return out;
}

std::vector<rig::ZoneBand> zone_bands(const std::vector<PredictedCurve>& curves) {
  std::vector<rig::ZoneBand> bands;
  for (const auto& c : curves) {
    if (!(c.gamma_r > 0.0) || c.amplitude_m.empty() || !c.error.empty()) continue;
    rig::ZoneBand b{c.configuration,
                    c.rotation_speed_rev_s,
                    {},
                    c.damping_ratio,
                    c.damping_lower_95,
                    c.damping_upper_95};
    for (double g : c.gamma) b.gamma_ratio.push_back(g / c.gamma_r);
    bands.push_back(std::move(b));
  }
  return bands;
}

}  // namespace damprig::dem_fit
