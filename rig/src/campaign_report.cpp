#include "damprig/rig/campaign_report.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <system_error>
#include <tuple>

#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"
#include "damprig/core/version.hpp"

namespace damprig::rig {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kFormat = "damprig-report";

// A number for summary.json: null where JSON has none.
json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string() + ": cannot be read");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// gnuplot's SVG with its ids made the figure's own: every inline SVG defines the same gpPt* and
// gnuplot_* names, which one page must hold once each.
std::string inline_svg(std::string svg, const std::string& name) {
  if (const auto start = svg.find("<svg"); start != std::string::npos) svg.erase(0, start);
  for (const std::string prefix : {"gpPt", "gpDot", "gpPat", "gnuplot_"}) {
    const std::string replacement = name + "-" + prefix;
    for (std::size_t at = svg.find(prefix); at != std::string::npos;
         at = svg.find(prefix, at + replacement.size())) {
      svg.replace(at, prefix.size(), replacement);
    }
  }
  return svg;
}

bool is_report(const fs::path& dir) {
  const fs::path summary = dir / "summary.json";
  if (!fs::is_regular_file(summary)) return false;
  try {
    const json j = json::parse(read_text(summary));
    return j.is_object() && j.value("format", std::string()) == kFormat;
  } catch (const std::exception&) {
    return false;
  }
}

// The accepted decays of one configuration at one speed.
struct DecayGroup {
  std::string configuration;
  double rotation_speed_rev_s = 0.0;
  std::vector<const DecayResult*> accepted;
  std::size_t rejected = 0;
  std::size_t points = 0;
};

std::vector<DecayGroup> group_decays(const ResultsFile& results) {
  std::vector<DecayGroup> groups;
  for (const DecayResult& d : results.decays) {
    auto it = std::find_if(groups.begin(), groups.end(), [&](const DecayGroup& g) {
      return g.configuration == d.configuration &&
             std::abs(g.rotation_speed_rev_s - d.rotation_speed_rev_s) <=
                 0.02 * std::max(0.05, g.rotation_speed_rev_s);
    });
    if (it == groups.end()) {
      groups.push_back({d.configuration, d.rotation_speed_rev_s, {}, 0, 0});
      it = groups.end() - 1;
    }
    if (d.accepted) {
      it->accepted.push_back(&d);
      it->points += d.curve.size();
    } else {
      ++it->rejected;
    }
  }
  std::stable_sort(groups.begin(), groups.end(), [](const DecayGroup& a, const DecayGroup& b) {
    return a.configuration != b.configuration ? a.configuration < b.configuration
                                              : a.rotation_speed_rev_s < b.rotation_speed_rev_s;
  });
  return groups;
}

std::string speed_text(double rev_s) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g rev/s", rev_s);
  return buffer;
}

// The decays of a group overlaid: zeta(A) and f_n(A), each point with its 2-sigma bar.
GnuplotFiles write_group_plot(const DecayGroup& group, const fs::path& image) {
  const GnuplotFiles files = gnuplot_files_for(image);
  write_file_atomically(files.data, [&](std::ostream& out) {
    for (const DecayResult* d : group.accepted) {
      out << "# " << decay_id(*d)
          << ": amplitude_m natural_frequency_hz damping_ratio natural_frequency_std_error_hz "
             "damping_ratio_std_error\n";
      for (const DecayCurvePoint& p : d->curve) {
        out << format_number(p.amplitude_m) << ' ' << format_number(p.natural_frequency_hz) << ' '
            << format_number(p.damping_ratio) << ' '
            << format_number(p.natural_frequency_std_error_hz) << ' '
            << format_number(p.damping_ratio_std_error) << '\n';
      }
      out << "\n\n";
    }
  });
  const std::string data = files.data.filename().string();
  write_file_atomically(files.script, [&](std::ostream& out) {
    out << "set terminal " << gnuplot_terminal(image) << "\nset output '"
        << image.filename().string() << "'\n";
    out << "set multiplot layout 1,2 title '" << group.configuration << " at "
        << speed_text(group.rotation_speed_rev_s) << ": " << group.accepted.size()
        << " decays' noenhanced\nset grid\nset logscale x\nset xlabel 'amplitude A [m]'\n";
    for (const auto& [column, error, label] :
         {std::tuple{3, 5, "damping ratio"}, std::tuple{2, 4, "f_n [Hz]"}}) {
      out << "set ylabel '" << label << "'\nplot ";
      for (std::size_t i = 0; i < group.accepted.size(); ++i) {
        const std::string id = decay_id(*group.accepted[i]);
        out << (i == 0 ? "" : ", ") << "'" << data << "' index " << i << " using 1:" << column
            << ":(2*$" << error << ") with yerrorbars ps 0 lc " << i + 1 << " notitle, '" << data
            << "' index " << i << " using 1:" << column << " with linespoints pt 7 ps 0.5 lc "
            << i + 1 << " title '" << id << "' noenhanced";
      }
      out << "\n";
    }
    out << "unset multiplot\n";
  });
  return files;
}

struct Page {
  std::ostringstream html;
  json summary = json::object();
  std::vector<ReportFigure> figures;
  std::vector<std::string> warnings;
  // "{{figure:NAME}}" in the body, filled in after the figures are rendered.
  static std::string placeholder(const std::string& name) { return "{{figure:" + name + "}}"; }
  void figure(ReportFigure f) {
    html << placeholder(f.name) << "\n";
    figures.push_back(std::move(f));
  }
};

void summary_section(const CampaignReportInputs& in,
                     const std::vector<DecayGroup>& groups,
                     const std::vector<std::string>& warnings,
                     Page& page) {
  std::size_t accepted = 0;
  for (const auto& d : in.results.decays) accepted += d.accepted ? 1 : 0;
  const std::size_t rejected = in.results.decays.size() - accepted;
  auto& h = page.html;
  h << "<section id=\"summary\"><h2>Summary</h2>\n<p><span data-key=\"decays\">"
    << in.results.decays.size() << "</span> decays: <span data-key=\"accepted\">" << accepted
    << "</span> accepted, <span data-key=\"rejected\">" << rejected << "</span> rejected.</p>\n";
  h << "<table class=\"groups\"><tr><th>configuration</th><th>speed [rev/s]</th><th>accepted</th>"
       "<th>rejected</th><th>cycles</th></tr>\n";
  json j_groups = json::array();
  for (const auto& g : groups) {
    h << "<tr><td>" << html_escape(g.configuration) << "</td>"
      << report_cell(g.rotation_speed_rev_s) << "<td>" << g.accepted.size() << "</td><td>"
      << g.rejected << "</td><td>" << g.points << "</td></tr>\n";
    j_groups.push_back({{"configuration", g.configuration},
                        {"rotation_speed_rev_s", g.rotation_speed_rev_s},
                        {"accepted", g.accepted.size()},
                        {"rejected", g.rejected},
                        {"cycles", g.points}});
  }
  h << "</table>\n";
  json j_rejected = json::array();
  if (rejected > 0) {
    h << "<h3>Rejected decays</h3>\n<table class=\"rejected\"><tr><th>decay</th><th>configuration"
         "</th><th>speed [rev/s]</th><th>reason</th></tr>\n";
    for (const auto& d : in.results.decays) {
      if (d.accepted) continue;
      h << "<tr><td>" << html_escape(decay_id(d)) << "</td><td>" << html_escape(d.configuration)
        << "</td>" << report_cell(d.rotation_speed_rev_s) << "<td>" << html_escape(d.reason)
        << "</td></tr>\n";
      j_rejected.push_back({{"decay", decay_id(d)}, {"reason", d.reason}});
    }
    h << "</table>\n";
  }
  h << "<h3>Warnings</h3>\n";
  if (warnings.empty()) {
    h << "<p>None.</p>\n";
  } else {
    h << "<ul class=\"warnings\">\n";
    for (const auto& w : warnings) h << "<li>" << html_escape(w) << "</li>\n";
    h << "</ul>\n";
  }
  h << "</section>\n";
  page.summary["decays"] = {
      {"total", in.results.decays.size()}, {"accepted", accepted}, {"rejected", rejected}};
  page.summary["groups"] = j_groups;
  page.summary["rejected"] = j_rejected;
  page.summary["warnings"] = warnings;
}

void zones_section(const CampaignReportInputs& in, const std::string& name, Page& page) {
  auto& h = page.html;
  h << "<section id=\"zones\"><h2>Damping zones</h2>\n";
  const ZoneResults measured{&in.results, name};
  std::optional<ZoneResults> beside;
  if (in.beside) beside = ZoneResults{&*in.beside, in.beside_title};
  // The decays the zones plot draws: analysed, with balls, in a rotating test.
  std::size_t drawn = 0, points = 0;
  for (const auto& d : in.results.decays) {
    if (!(d.accepted && d.gamma_r > 0.0 && d.ball_diameter_m > 0.0)) continue;
    ++drawn;
    points += d.curve.size();
  }
  if (drawn > 0) {
    page.figure({"zones",
                 "zeta against Gamma/Gamma_R and at the release against Gamma_R" +
                     std::string(beside ? ", beside " + beside->name : ""),
                 [&in, measured, beside](const fs::path& image) {
                   return write_zones_plot(measured, beside ? &*beside : nullptr, in.bands, image);
                 },
                 points});
  } else {
    h << "<p>No analysed decay with balls in a rotating test: no zones to draw.</p>\n";
  }
  json j_zones = json::array();
  if (!in.results.zones.empty()) {
    h << "<table class=\"zones\"><tr><th>configuration</th><th>status</th><th>points</th>"
         "<th>transition Gamma/Gamma_R</th><th>zeta below</th><th>zeta above</th>"
         "<th>Gamma at release</th><th>Gamma_R,high</th><th>Gamma_R,low</th>"
         "<th>zeta of the empty container</th></tr>\n";
    for (const DampingZones& z : in.results.zones) {
      h << "<tr><td>" << html_escape(z.configuration) << "</td><td>" << html_escape(z.status)
        << "</td><td>" << z.points << "</td>" << report_cell(z.transition_gamma_ratio)
        << report_cell(z.low_zone_damping_ratio) << report_cell(z.high_zone_damping_ratio)
        << report_cell(z.release_gamma) << report_cell(z.high_zone_limit_gamma_r)
        << report_cell(z.low_zone_limit_gamma_r) << report_cell(z.reference_damping_ratio)
        << "</tr>\n";
      j_zones.push_back({{"configuration", z.configuration},
                         {"status", z.status},
                         {"points", z.points},
                         {"transition_gamma_ratio", number(z.transition_gamma_ratio)},
                         {"low_zone_damping_ratio", number(z.low_zone_damping_ratio)},
                         {"high_zone_damping_ratio", number(z.high_zone_damping_ratio)},
                         {"release_gamma", number(z.release_gamma)},
                         {"high_zone_limit_gamma_r", number(z.high_zone_limit_gamma_r)},
                         {"low_zone_limit_gamma_r", number(z.low_zone_limit_gamma_r)},
                         {"reference_damping_ratio", number(z.reference_damping_ratio)}});
    }
    h << "</table>\n";
  }
  h << "</section>\n";
  page.summary["zones"] = j_zones;
}

void curves_section(const std::vector<DecayGroup>& groups, Page& page) {
  page.html << "<section id=\"curves\"><h2>Damping curves and backbones</h2>\n<p>Per configuration "
               "and speed, every accepted decay's per-cycle zeta(A) and f_n(A), each point with "
               "its 2-sigma bar where the cycle method states one.</p>\n";
  std::size_t k = 0;
  for (const auto& g : groups) {
    if (g.accepted.empty()) continue;
    page.figure({"curves-" + std::to_string(k++),
                 g.configuration + " at " + speed_text(g.rotation_speed_rev_s),
                 [g](const fs::path& image) { return write_group_plot(g, image); },
                 g.points});
  }
  page.html << "</section>\n";
}

void decays_section(const CampaignReportInputs& in,
                    const CampaignReportOptions& options,
                    Page& page) {
  auto& h = page.html;
  h << "<section id=\"decays\"><h2>Decays</h2>\n";
  json j = json::array();
  std::size_t k = 0;
  for (const DecayResult& d : in.results.decays) {
    if (!d.accepted) continue;
    const std::string id = decay_id(d);
    const auto& a = d.analysis;
    h << "<details class=\"decay\" id=\"decay-" << html_escape(id) << "\"><summary>"
      << html_escape(id) << ": " << html_escape(d.configuration) << ", "
      << speed_text(d.rotation_speed_rev_s) << ", zeta " << report_number(a.damping_ratio)
      << ", f_n " << report_number(a.natural_frequency_hz) << " Hz</summary>\n";
    h << "<table class=\"decay-numbers\"><tr><th>release [s]</th><th>end [s]</th><th>cycles</th>"
         "<th>f_n [Hz]</th><th>zeta</th><th>zeta, log decrement</th><th>zeta, FREEVIB</th>"
         "<th>initial amplitude [m]</th><th>Gamma at release</th><th>Gamma_R</th><th>status</th>"
         "</tr>\n<tr>"
      << report_cell(a.start_time_s, 6) << report_cell(a.end_time_s, 6) << "<td>" << a.cycles
      << "</td>" << report_cell(a.natural_frequency_hz) << report_cell(a.damping_ratio)
      << report_cell(a.damping_ratio_logdec) << report_cell(a.damping_ratio_freevib)
      << report_cell(a.initial_amplitude) << report_cell(d.release_gamma) << report_cell(d.gamma_r)
      << "<td>" << to_string(a.status) << "</td></tr></table>\n";
    page.figure({"decay-" + std::to_string(k++),
                 id + ": the record with the detected release and end, f_n(A) and zeta(A)",
                 [&in, id, &options](const fs::path& image) {
                   return write_decay_plot(
                       in.results, in.results_path.string(), id, image, options.max_record_points);
                 },
                 d.curve.size()});
    h << "</details>\n";
    j.push_back({{"decay", id},
                 {"configuration", d.configuration},
                 {"rotation_speed_rev_s", d.rotation_speed_rev_s},
                 {"start_time_s", number(a.start_time_s)},
                 {"end_time_s", number(a.end_time_s)},
                 {"cycles", a.cycles},
                 {"natural_frequency_hz", number(a.natural_frequency_hz)},
                 {"damping_ratio", number(a.damping_ratio)},
                 {"damping_ratio_logdec", number(a.damping_ratio_logdec)},
                 {"damping_ratio_freevib", number(a.damping_ratio_freevib)},
                 {"initial_amplitude_m", number(a.initial_amplitude)},
                 {"release_gamma", number(d.release_gamma)},
                 {"gamma_r", number(d.gamma_r)},
                 {"status", to_string(a.status)},
                 {"curve_points", d.curve.size()}});
  }
  h << "</section>\n";
  page.summary["accepted_decays"] = j;
}

void system_section(const CampaignReportInputs& in, Page& page) {
  if (!in.system) return;
  const SystemCharacterization& s = *in.system;
  auto& h = page.html;
  h << "<section id=\"system\"><h2>The beam: system characterisation</h2>\n<p>Southwell fit: f0 "
    << report_number(s.natural_frequency_at_rest_hz) << " Hz, S "
    << report_number(s.southwell_coefficient) << " +- " << report_number(s.southwell_standard_error)
    << " (the beam model's " << report_number(s.model_southwell_coefficient) << "); status "
    << html_escape(s.status) << ".</p>\n";
  page.figure({"system",
               "f_n with the Southwell fit, zeta, m_e, k_e and c_e against the rotation speed",
               [&in](const fs::path& image) { return write_system_plot(*in.system, image); },
               s.points.size()});
  h << "<table class=\"system\"><tr><th>speed [rev/s]</th><th>f_n [Hz]</th><th>zeta</th>"
       "<th>m_e [kg]</th><th>k_e [N/m]</th><th>c_e [N s/m]</th><th>decays</th></tr>\n";
  json points = json::array();
  for (const SystemPoint& p : s.points) {
    h << "<tr>" << report_cell(p.rotation_speed_rev_s) << report_cell(p.natural_frequency_hz)
      << report_cell(p.damping_ratio) << report_cell(p.equivalent_mass_kg)
      << report_cell(p.equivalent_stiffness_n_m) << report_cell(p.equivalent_damping_n_s_m)
      << "<td>" << p.decays << "</td></tr>\n";
    points.push_back({{"rotation_speed_rev_s", p.rotation_speed_rev_s},
                      {"natural_frequency_hz", number(p.natural_frequency_hz)},
                      {"damping_ratio", number(p.damping_ratio)},
                      {"equivalent_mass_kg", number(p.equivalent_mass_kg)},
                      {"equivalent_stiffness_n_m", number(p.equivalent_stiffness_n_m)},
                      {"equivalent_damping_n_s_m", number(p.equivalent_damping_n_s_m)},
                      {"decays", p.decays}});
  }
  h << "</table>\n</section>\n";
  page.summary["system"] = {
      {"natural_frequency_at_rest_hz", number(s.natural_frequency_at_rest_hz)},
      {"southwell_coefficient", number(s.southwell_coefficient)},
      {"southwell_standard_error", number(s.southwell_standard_error)},
      {"model_southwell_coefficient", number(s.model_southwell_coefficient)},
      {"status", s.status},
      {"points", points}};
}

void provenance_section(const CampaignReportInputs& in, Page& page) {
  std::vector<fs::path> inputs{in.results_path};
  if (in.system_path) inputs.push_back(*in.system_path);
  if (in.beside_path) inputs.push_back(*in.beside_path);
  for (const auto& s : in.sections) inputs.insert(inputs.end(), s.inputs.begin(), s.inputs.end());
  auto& h = page.html;
  h << "<footer id=\"provenance\"><h2>Provenance</h2>\n<p>damprig " << version()
    << " wrote this report from:</p>\n<table class=\"inputs\"><tr><th>input</th><th>SHA-256</th>"
       "</tr>\n";
  json j_inputs = json::array();
  for (const auto& p : inputs) {
    const std::string sha = sha256_file(p);
    h << "<tr><td>" << html_escape(p.string()) << "</td><td><code>" << sha << "</code></td></tr>\n";
    j_inputs.push_back({{"path", p.string()}, {"sha256", sha}});
  }
  h << "</table>\n<p>The results file's own provenance:</p>\n<table class=\"provenance\">\n";
  json j_results = json::object();
  for (const auto& [key, value] : in.results.provenance) {
    std::string text;
    if (const auto* s = std::get_if<std::string>(&value)) {
      text = *s;
      j_results[key] = *s;
    } else {
      text = format_number(std::get<double>(value));
      j_results[key] = number(std::get<double>(value));
    }
    h << "<tr><th>" << html_escape(key) << "</th><td>" << html_escape(text) << "</td></tr>\n";
  }
  h << "</table>\n</footer>\n";
  page.summary["provenance"] = {{"tool", "damprig"},
                                {"version", version()},
                                {"inputs", j_inputs},
                                {"results_provenance", j_results}};
}

const char* kStyle = R"(body{font-family:sans-serif;margin:1.5em auto;max-width:1200px;color:#222}
h1{font-size:1.6em}h2{border-bottom:1px solid #999;margin-top:1.6em}
table{border-collapse:collapse;margin:0.6em 0;font-size:0.9em}
th,td{border:1px solid #bbb;padding:2px 6px;text-align:left}td.n{text-align:right}
figure{margin:0.8em 0}figure svg{width:100%;height:auto}figcaption{font-size:0.85em;color:#444}
details{margin:0.4em 0;border:1px solid #ddd;padding:0.3em 0.6em}summary{cursor:pointer}
ul.warnings li{color:#a40}.flag{color:#a40;font-weight:bold}
@media print{details{border:none}details>*{display:block}body{max-width:none}
figure{break-inside:avoid}section{break-before:page}#summary{break-before:auto}})";

}  // namespace

std::string html_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string report_number(double value, int digits) {
  if (std::isnan(value)) return "-";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, value);
  return buffer;
}

std::string report_cell(double value, int digits) {
  return "<td class=\"n\" data-value=\"" + (std::isfinite(value) ? format_number(value) : "") +
         "\">" + report_number(value, digits) + "</td>";
}

CampaignReportOutcome write_campaign_report(const CampaignReportInputs& in,
                                            const fs::path& dir,
                                            const CampaignReportOptions& options) {
  const fs::path target = fs::absolute(dir).lexically_normal();
  if (fs::exists(target) && !is_report(target)) {
    throw Error(dir.string() +
                ": exists and is not a previous report (no summary.json of a damprig report in "
                "it); choose another folder or remove it");
  }
  const std::vector<DecayGroup> groups = group_decays(in.results);
  const std::string name = results_name(in.results, in.results_path);
  std::vector<std::string> warnings;
  for (const auto& d : in.results.decays) {
    if (d.accepted && d.analysis.status == reduce::DecayStatus::kFitNotConverged)
      warnings.push_back(decay_id(d) + ": the least-squares fit did not converge");
  }
  for (const auto& z : in.results.zones) {
    if (z.status != "ok") warnings.push_back(z.configuration + ": zones: " + z.status);
  }
  for (const auto& s : in.sections)
    warnings.insert(warnings.end(), s.warnings.begin(), s.warnings.end());

  Page page;
  page.summary["format"] = kFormat;
  page.summary["format_version"] = 1;
  page.summary["campaign"] = name;
  summary_section(in, groups, warnings, page);
  zones_section(in, name, page);
  curves_section(groups, page);
  decays_section(in, options, page);
  system_section(in, page);
  for (const ReportSection& s : in.sections) {
    page.html << "<section id=\"" << html_escape(s.id) << "\"><h2>" << html_escape(s.title)
              << "</h2>\n"
              << s.html << "\n</section>\n";
    page.figures.insert(page.figures.end(), s.figures.begin(), s.figures.end());
    try {
      page.summary[s.id] = json::parse(s.summary_json);
    } catch (const json::exception& e) {
      throw Error("report section '" + s.id + "': its summary is not JSON: " + e.what());
    }
  }
  provenance_section(in, page);

  // The folder is built beside its place and renamed into it.
  const fs::path parent = target.parent_path();
  fs::create_directories(parent);
  const fs::path temporary =
      parent / ("." + target.filename().string() + ".tmp-" + std::to_string(::getpid()));
  fs::remove_all(temporary);
  fs::create_directories(temporary / "work");
  CampaignReportOutcome outcome;
  try {
    std::string body = page.html.str();
    json j_figures = json::array();
    std::set<std::string> names;
    for (std::size_t i = 0; i < page.figures.size(); ++i) {
      const ReportFigure& f = page.figures[i];
      if (!names.insert(f.name).second) throw Error("report: two figures named " + f.name);
      const fs::path image = temporary / "work" / (f.name + ".svg");
      const GnuplotFiles files = f.write(image);
      render_gnuplot(files.script);
      const std::string svg = inline_svg(read_text(image), f.name);
      const std::string html = "<figure id=\"figure-" + f.name + "\" data-points=\"" +
                               std::to_string(f.points) + "\">" + svg + "<figcaption>" +
                               html_escape(f.title) + " (" + std::to_string(f.points) +
                               " points)</figcaption></figure>";
      const std::string mark = Page::placeholder(f.name);
      const auto at = body.find(mark);
      if (at == std::string::npos) throw Error("report: figure " + f.name + " has no place");
      body.replace(at, mark.size(), html);
      j_figures.push_back({{"name", f.name}, {"title", f.title}, {"points", f.points}});
      if (options.progress) options.progress(i + 1, page.figures.size());
    }
    page.summary["figures"] = j_figures;
    fs::remove_all(temporary / "work");
    {
      std::ofstream out(temporary / "index.html", std::ios::binary);
      out << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>"
          << html_escape("Campaign report: " + name) << "</title><style>" << kStyle
          << "</style></head>\n<body>\n<h1>" << html_escape("Campaign report: " + name)
          << "</h1>\n<p>From " << html_escape(in.results_path.filename().string())
          << (in.system_path ? " and " + html_escape(in.system_path->filename().string()) : "")
          << ". Sections: <a href=\"#summary\">summary</a>, <a href=\"#zones\">damping zones</a>, "
             "<a href=\"#curves\">curves</a>, <a href=\"#decays\">decays</a>"
          << (in.system ? ", <a href=\"#system\">system</a>" : "");
      for (const auto& s : in.sections)
        out << ", <a href=\"#" << html_escape(s.id) << "\">" << html_escape(s.title) << "</a>";
      out << ", <a href=\"#provenance\">provenance</a>.</p>\n" << body << "</body></html>\n";
      if (!out) throw Error(temporary.string() + ": the page could not be written");
    }
    {
      std::ofstream out(temporary / "summary.json", std::ios::binary);
      out << page.summary.dump(2) << "\n";
      if (!out) throw Error(temporary.string() + ": summary.json could not be written");
    }
    outcome.figures = page.figures.size();
    outcome.page_bytes = fs::file_size(temporary / "index.html");
    // A previous report steps aside before the new one takes its name, and goes after.
    const fs::path previous =
        parent / ("." + target.filename().string() + ".old-" + std::to_string(::getpid()));
    if (fs::exists(target)) fs::rename(target, previous);
    fs::rename(temporary, target);
    fs::remove_all(previous);
  } catch (...) {
    std::error_code ignored;
    fs::remove_all(temporary, ignored);
    throw;
  }
  return outcome;
}

}  // namespace damprig::rig
