// The rig's plots as gnuplot scripts and data files written beside the image (so that a user can
// restyle them): one decay, the system characterisation, the damping zones. `damprig plot` renders
// them by running gnuplot on the script, from the script's folder. The image's extension picks the
// terminal: .svg, .png or .pdf.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "damprig/rig/results.hpp"
#include "damprig/rig/system_characterization.hpp"

namespace damprig::rig {

// What a plot wrote: the script (IMAGE.gp) and its data (IMAGE.dat).
struct GnuplotFiles {
  std::filesystem::path script;
  std::filesystem::path data;
};

// The gnuplot terminal for an image file by its extension; throws damprig::Error naming the file
// for another one.
std::string gnuplot_terminal(const std::filesystem::path& image);

// The paths of the script and data file beside `image`.
GnuplotFiles gnuplot_files_for(const std::filesystem::path& image);

// Runs gnuplot on a script from the script's folder (where its data file lies); throws
// damprig::Error when gnuplot is missing or fails, naming the script.
void render_gnuplot(const std::filesystem::path& script);

// One decay of `results` (read from `source`) by its ID "<recording stem>_decay<k>": the signal
// about its mean with the per-cycle envelope and the detected release and end, the backbone f_n(A)
// and the damping curve zeta(A) with their 2-sigma bars. With max_record_points > 0 a longer record
// is drawn as the smallest and largest sample of each of max_record_points / 2 stretches (its
// envelope kept, for a report of many decays). Throws damprig::Error naming `source` for an unknown
// ID (listing the analysed ones) or a decay that was not analysed.
GnuplotFiles write_decay_plot(const ResultsFile& results,
                              const std::string& source,
                              const std::string& id,
                              const std::filesystem::path& image,
                              std::size_t max_record_points = 0);

// f_n (with the Southwell fit), zeta, m_e, k_e and c_e against the rotation speed.
GnuplotFiles write_system_plot(const SystemCharacterization& system,
                               const std::filesystem::path& image);

// A set of results drawn in the zones plot, named in its title and legends.
struct ZoneResults {
  const ResultsFile* results = nullptr;
  std::string name;  // the campaign's name (results_name), or the --beside title
};

// A 95 % predictive band of zeta against Gamma/Gamma_R (damprig dem predict) drawn with the zones.
struct ZoneBand {
  std::string configuration;
  double rotation_speed_rev_s = 0.0;
  std::vector<double> gamma_ratio, damping_ratio, lower_95, upper_95;
};

// Per container, zeta against Gamma/Gamma_R (points coloured by Gamma_R, the transitions marked)
// and zeta at the release against Gamma_R (the zone limits marked), of `measured` and, when given,
// of `beside` in open markers and dashed lines, with the bands. Throws damprig::Error naming the
// set that holds no analysed decay with balls in a rotating test.
GnuplotFiles write_zones_plot(const ZoneResults& measured,
                              const ZoneResults* beside,
                              const std::vector<ZoneBand>& bands,
                              const std::filesystem::path& image);

// The name a results file goes by in titles: the campaign's name that `damprig reduce` stored in
// its provenance, or else the file's name.
std::string results_name(const ResultsFile& results, const std::filesystem::path& source);

}  // namespace damprig::rig
