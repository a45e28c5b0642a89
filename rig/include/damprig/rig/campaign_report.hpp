// The campaign report (`damprig report`): one self-contained HTML page a test engineer reads, and
// summary.json beside it with every number the page shows. Sections: a summary (configurations,
// speeds, decays accepted and rejected with the reasons, warnings), the damping zones with their
// limits, per configuration and speed the decays' zeta(A) and f_n(A) overlaid with 2-sigma bars,
// each decay in a folded section (its record with the release and end, its curves, its numbers),
// the system characterisation, the sections other parts supply (the calibration's), and the
// provenance at the foot. Figures are gnuplot's SVG, inlined; records are decimated so that the
// page stays small. The folder is written as a temporary folder and renamed into place.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "damprig/rig/gnuplot_plots.hpp"
#include "damprig/rig/results.hpp"
#include "damprig/rig/system_characterization.hpp"

namespace damprig::rig {

// A figure of a section: a writer of its gnuplot script and data for an image path (the report
// renders it to SVG and inlines it), and the number of data points it draws (the page states it).
struct ReportFigure {
  std::string name;   // unique in the report: letters, digits, '-' and '_'
  std::string title;  // the caption
  std::function<GnuplotFiles(const std::filesystem::path& image)> write;
  std::size_t points = 0;
};

// A section that another part of damprig supplies (dem_fit's calibration section): its body as
// HTML, where "{{figure:NAME}}" stands for the figure of that name, and its numbers as the text of
// a JSON object for summary.json.
struct ReportSection {
  std::string id;  // the HTML anchor and the key in summary.json
  std::string title;
  std::string html;
  std::vector<ReportFigure> figures;
  std::string summary_json = "{}";
  std::vector<std::string> warnings;          // listed in the summary too
  std::vector<std::filesystem::path> inputs;  // named, with their SHA-256, in the provenance
};

struct CampaignReportInputs {
  std::filesystem::path results_path;  // RESULTS.h5 of damprig reduce
  ResultsFile results;
  std::optional<std::filesystem::path> system_path;  // SYSTEM.h5 of damprig characterize
  std::optional<SystemCharacterization> system;
  std::vector<ReportSection> sections;
  // Extra sets drawn beside the measurement in the zones plot (a prediction's reduced campaign),
  // with their 95 % bands.
  std::optional<std::filesystem::path> beside_path;
  std::optional<ResultsFile> beside;
  std::string beside_title;
  std::vector<ZoneBand> bands;
};

struct CampaignReportOptions {
  std::size_t max_record_points = 1200;  // per decay record drawn
  // Called after each figure is rendered: (done, total).
  std::function<void(std::size_t, std::size_t)> progress;
};

struct CampaignReportOutcome {
  std::size_t figures = 0;
  std::uintmax_t page_bytes = 0;
};

// Writes DIR/index.html and DIR/summary.json. An existing DIR is replaced only when it holds a
// previous report (its summary.json names the format "damprig-report"); otherwise, and for any
// failure, throws damprig::Error naming the folder or the input, and DIR is left as it was.
CampaignReportOutcome write_campaign_report(const CampaignReportInputs& inputs,
                                            const std::filesystem::path& dir,
                                            const CampaignReportOptions& options = {});

// Text made safe for HTML (& < > " ').
std::string html_escape(const std::string& text);

// A number for the page: `digits` significant digits, "-" for NaN, "inf" for infinity; the exact
// value goes in the cell's data-value (report_cell).
std::string report_number(double value, int digits = 4);

// A table cell with the number shown and its exact value as data-value, so that a reader (or a
// test) finds the file's number behind the rounded one.
std::string report_cell(double value, int digits = 4);

}  // namespace damprig::rig
