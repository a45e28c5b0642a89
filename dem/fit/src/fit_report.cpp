#include "damprig/dem_fit/fit_report.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "damprig/dem_fit/fit_plot.hpp"

namespace damprig::dem_fit {
namespace {

using nlohmann::json;
using rig::html_escape;
using rig::report_cell;
using rig::report_number;

json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

}  // namespace

rig::ReportSection fit_report_section(const FitSummary& fit, const std::filesystem::path& path) {
  rig::ReportSection s;
  s.id = "calibration";
  s.title = "The DEM calibrated: " + fit.name;
  s.inputs = {path};
  std::ostringstream h;
  h << "<p>" << html_escape(path.filename().string()) << ": status <b>" << html_escape(fit.status)
    << "</b>, " << fit.design.size() << " points run, chi^2/dof at the best point "
    << report_number(fit.reduced_chi_square) << ".</p>\n";
  if (!fit.consistent_with_noise) {
    const std::string why =
        std::isfinite(fit.reduced_chi_square)
            ? "The misfit at the best point exceeds what the noise explains (chi^2/dof " +
                  report_number(fit.reduced_chi_square) + "): the intervals are widened by sqrt(" +
                  report_number(fit.discrepancy_scale) + ")."
            : "The misfit at the best point is unknown: " + fit.message;
    h << "<p class=\"flag\">" << html_escape(why) << "</p>\n";
    s.warnings.push_back("calibration: " + why);
  }
  h << "<table class=\"parameters\"><tr><th>parameter</th><th>value</th><th>standard error</th>"
       "<th>95 % interval</th><th></th><th>box</th><th></th></tr>\n";
  json parameters = json::array();
  for (std::size_t k = 0; k < fit.names.size(); ++k) {
    const auto at = [](const std::vector<double>& v, std::size_t i) {
      return i < v.size() ? v[i] : std::nan("");
    };
    h << "<tr><td>" << html_escape(fit.names[k]) << "</td>" << report_cell(at(fit.values, k))
      << report_cell(at(fit.std_errors, k)) << report_cell(at(fit.lower_95, k))
      << report_cell(at(fit.upper_95, k)) << report_cell(at(fit.lower, k))
      << report_cell(at(fit.upper, k)) << "</tr>\n";
    parameters.push_back({{"name", fit.names[k]},
                          {"value", number(at(fit.values, k))},
                          {"std_error", number(at(fit.std_errors, k))},
                          {"lower_95", number(at(fit.lower_95, k))},
                          {"upper_95", number(at(fit.upper_95, k))},
                          {"lower", number(at(fit.lower, k))},
                          {"upper", number(at(fit.upper, k))}});
  }
  h << "</table>\n";
  std::size_t bins = 0;
  json targets = json::array();
  for (const TargetResiduals& t : fit.targets) {
    bins += t.amplitude_m.size();
    h << "<h3>" << html_escape(t.name)
      << "</h3>\n<table class=\"target\"><tr><th>A [m]</th>"
         "<th>zeta measured</th><th>zeta calibrated</th><th>sigma</th><th>f_n measured [Hz]</th>"
         "<th>f_n calibrated [Hz]</th></tr>\n";
    for (std::size_t b = 0; b < t.amplitude_m.size(); ++b) {
      h << "<tr>" << report_cell(t.amplitude_m[b]) << report_cell(t.measured_damping_ratio[b])
        << report_cell(t.simulated_damping_ratio[b]) << report_cell(t.damping_sigma[b])
        << report_cell(t.measured_frequency_hz[b]) << report_cell(t.simulated_frequency_hz[b])
        << "</tr>\n";
    }
    h << "</table>\n";
    targets.push_back({{"name", t.name},
                       {"amplitude_m", t.amplitude_m},
                       {"measured_damping_ratio", t.measured_damping_ratio},
                       {"simulated_damping_ratio", t.simulated_damping_ratio},
                       {"damping_sigma", t.damping_sigma},
                       {"measured_frequency_hz", t.measured_frequency_hz},
                       {"simulated_frequency_hz", t.simulated_frequency_hz}});
  }
  // Non-finite entries of the arrays above are NaN in the file; JSON has no NaN.
  for (auto& t : targets) {
    for (auto& [key, value] : t.items()) {
      if (!value.is_array()) continue;
      for (auto& v : value) {
        if (v.is_number_float() && !std::isfinite(v.get<double>())) v = nullptr;
      }
    }
  }
  s.html = h.str() + "{{figure:calibration}}\n";
  s.figures.push_back(
      {"calibration",
       "measured and calibrated zeta(A) and f_n(A) per target, the posterior and "
       "the region the data allow",
       [fit](const std::filesystem::path& image) { return write_fit_plot(fit, image); },
       bins});
  s.summary_json = json({{"name", fit.name},
                         {"status", fit.status},
                         {"reduced_chi_square", number(fit.reduced_chi_square)},
                         {"consistent_with_noise", fit.consistent_with_noise},
                         {"discrepancy_scale", number(fit.discrepancy_scale)},
                         {"points_run", fit.design.size()},
                         {"parameters", parameters},
                         {"targets", targets}})
                       .dump();
  return s;
}

rig::ReportSection prediction_report_section(const std::vector<PredictedCurve>& curves,
                                             const std::filesystem::path& path) {
  rig::ReportSection s;
  s.id = "prediction";
  s.title = "The calibrated DEM at held-out cases and speeds";
  s.inputs = {path};
  std::ostringstream h;
  h << "<p>" << html_escape(path.filename().string())
    << ": the measured bins inside the predicted 95 % band (the zones plot draws the bands).</p>\n"
       "<table class=\"prediction\"><tr><th>configuration</th><th>speed [rev/s]</th><th>bins</th>"
       "<th>zeta inside</th><th>f_n inside</th><th>runs</th><th>failed</th></tr>\n";
  json rows = json::array();
  std::size_t compared = 0, inside = 0;
  for (const PredictedCurve& c : curves) {
    std::size_t zeta_bins = 0, zeta_in = 0, f_bins = 0, f_in = 0;
    for (double v : c.damping_inside) {
      if (!std::isfinite(v)) continue;
      ++zeta_bins;
      zeta_in += v > 0.5 ? 1 : 0;
    }
    for (double v : c.frequency_inside) {
      if (!std::isfinite(v)) continue;
      ++f_bins;
      f_in += v > 0.5 ? 1 : 0;
    }
    compared += zeta_bins + f_bins;
    inside += zeta_in + f_in;
    h << "<tr><td>" << html_escape(c.configuration) << "</td>"
      << report_cell(c.rotation_speed_rev_s) << "<td>" << c.amplitude_m.size() << "</td><td>"
      << zeta_in << " of " << zeta_bins << "</td><td>" << f_in << " of " << f_bins << "</td><td>"
      << c.runs << "</td><td>" << c.failed_runs << "</td></tr>\n";
    rows.push_back({{"configuration", c.configuration},
                    {"rotation_speed_rev_s", c.rotation_speed_rev_s},
                    {"bins", c.amplitude_m.size()},
                    {"damping_inside", zeta_in},
                    {"damping_compared", zeta_bins},
                    {"frequency_inside", f_in},
                    {"frequency_compared", f_bins},
                    {"runs", c.runs},
                    {"failed_runs", c.failed_runs},
                    {"error", c.error}});
  }
  h << "</table>\n<p>In all: <span data-key=\"prediction-inside\">" << inside << "</span> of "
    << "<span data-key=\"prediction-compared\">" << compared
    << "</span> measured bins inside.</p>\n";
  s.html = h.str();
  s.summary_json = json({{"curves", rows}, {"inside", inside}, {"compared", compared}}).dump();
  return s;
}

}  // namespace damprig::dem_fit
