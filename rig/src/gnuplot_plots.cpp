#include "damprig/rig/gnuplot_plots.hpp"

#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"

extern char** environ;

namespace damprig::rig {
namespace {

namespace fs = std::filesystem;

// The decays of one results file that the zones plot shows, by container.
struct ZoneSet {
  std::string label;  // legend prefix: "" for the measured set, e.g. "DEM, calibrated: " beside it
  std::map<std::string, std::vector<const DecayResult*>> by_container;
};

ZoneSet zone_set(const ResultsFile& results, std::string label) {
  ZoneSet set{std::move(label), {}};
  for (const auto& d : results.decays) {
    if (d.accepted && d.ball_diameter_m > 0.0 && d.gamma_r > 0.0)
      set.by_container[d.container_id].push_back(&d);
  }
  return set;
}

// Data blocks of one set: its cycles per container, then its release values per container (one
// gnuplot index each; containers without decays in this set get an empty block so that the
// indices of both sets line up).
void write_zone_blocks(std::ostream& out,
                       const ZoneSet& set,
                       const std::set<std::string>& containers) {
  for (const auto& container : containers) {
    out << "# " << set.label << "container " << container
        << ": gamma_over_gamma_r damping_ratio gamma_r ball_diameter_mm damping_ratio_std_error\n";
    const auto it = set.by_container.find(container);
    if (it != set.by_container.end()) {
      for (const auto* d : it->second) {
        for (const auto& p : d->curve) {
          out << format_number(p.gamma_ratio) << ' ' << format_number(p.damping_ratio) << ' '
              << format_number(d->gamma_r) << ' ' << format_number(d->ball_diameter_m * 1e3) << ' '
              << format_number(p.damping_ratio_std_error) << '\n';
        }
      }
    } else {
      out << "NaN NaN NaN NaN NaN\n";
    }
    out << "\n\n";
  }
  for (const auto& container : containers) {
    out << "# " << set.label << "container " << container
        << " at release: gamma_r damping_ratio ball_diameter_mm\n";
    std::map<double, std::vector<std::pair<double, double>>> by_ball;
    const auto it = set.by_container.find(container);
    if (it != set.by_container.end()) {
      for (const auto* d : it->second) {
        if (!d->curve.empty())
          by_ball[d->ball_diameter_m].push_back({d->gamma_r, d->curve.front().damping_ratio});
      }
    }
    if (by_ball.empty()) out << "NaN NaN NaN\n";
    for (auto& [ball, rows] : by_ball) {
      std::sort(rows.begin(), rows.end());
      for (const auto& [gr, zeta] : rows)
        out << format_number(gr) << ' ' << format_number(zeta) << ' ' << format_number(ball * 1e3)
            << '\n';
      out << '\n';
    }
    out << "\n";
  }
}

}  // namespace

std::string gnuplot_terminal(const fs::path& image) {
  const std::string ext = image.extension().string();
  if (ext == ".svg") return "svg size 1400,1000 dynamic font 'Sans,12'";
  if (ext == ".png") return "pngcairo size 1400,1000 font 'Sans,11'";
  if (ext == ".pdf") return "pdfcairo size 14in,10in font 'Sans,11'";
  throw Error(image.string() + ": unknown image type '" + ext + "' (use .svg, .png or .pdf)");
}

GnuplotFiles gnuplot_files_for(const fs::path& image) {
  return {fs::path(image).replace_extension(".gp"), fs::path(image).replace_extension(".dat")};
}

std::string results_name(const ResultsFile& results, const fs::path& source) {
  const auto it = results.provenance.find("campaign");
  if (it != results.provenance.end()) {
    if (const auto* name = std::get_if<std::string>(&it->second); name && !name->empty())
      return *name;
  }
  return source.filename().string();
}

void render_gnuplot(const fs::path& script) {
  const std::string folder = fs::absolute(script).parent_path().string();
  if (folder.find('\'') != std::string::npos)
    throw Error(script.string() + ": a folder whose name holds a quote cannot be given to gnuplot");
  std::string program = "gnuplot";
  std::string change = "-e";
  std::string command = "cd '" + folder + "'";
  std::string argument = script.filename().string();
  char* argv[] = {program.data(), change.data(), command.data(), argument.data(), nullptr};
  pid_t pid = 0;
  if (::posix_spawnp(&pid, "gnuplot", nullptr, nullptr, argv, environ) != 0) {
    throw Error("gnuplot is not installed (apt-get install gnuplot-nox); the script is " +
                script.string());
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw Error("gnuplot failed on " + script.string());
}

GnuplotFiles write_decay_plot(const ResultsFile& results,
                              const std::string& source,
                              const std::string& id,
                              const fs::path& image,
                              std::size_t max_record_points) {
  const std::string terminal = gnuplot_terminal(image);
  const DecayResult* decay = nullptr;
  std::string ids;
  for (const auto& d : results.decays) {
    const std::string name = decay_id(d);
    if (name == id) decay = &d;
    if (d.accepted) ids += (ids.empty() ? "" : ", ") + name;
  }
  if (decay == nullptr) {
    throw Error(
        source + ": no decay '" + id + "' (" +
        (ids.empty() ? std::string("no decay of it was analysed") : "analysed decays: " + ids) +
        ")");
  }
  if (!decay->accepted)
    throw Error(source + ": decay '" + id + "' was not analysed: " + decay->reason);
  const GnuplotFiles files = gnuplot_files_for(image);
  const fs::path& data = files.data;
  const fs::path& script = files.script;
  // The level the decay settles about: the mean over the analysed decay (the hold before it is
  // not).
  double offset = 0.0;
  std::size_t used = 0;
  for (std::size_t k = 0; k < decay->tip_displacement_m.size(); ++k) {
    const double t = decay->segment_start_s + static_cast<double>(k) / decay->sample_rate_hz;
    if (t >= decay->analysis.start_time_s && t <= decay->analysis.end_time_s) {
      offset += decay->tip_displacement_m[k];
      ++used;
    }
  }
  if (used > 0) offset /= static_cast<double>(used);
  write_file_atomically(data, [&](std::ostream& out) {
    out << "# damprig plot decay " << id
        << ": t_s tip_displacement_m (mean over the decay removed)\n";
    const std::vector<double>& x = decay->tip_displacement_m;
    const auto sample = [&](std::size_t k) {
      out << format_number(decay->segment_start_s + static_cast<double>(k) / decay->sample_rate_hz)
          << ' ' << format_number(x[k] - offset) << '\n';
    };
    const std::size_t stretches = max_record_points / 2;
    if (stretches == 0 || x.size() <= max_record_points) {
      for (std::size_t k = 0; k < x.size(); ++k) sample(k);
    } else {
      // The smallest and the largest sample of each stretch, in time order.
      for (std::size_t b = 0; b < stretches; ++b) {
        const std::size_t first = b * x.size() / stretches;
        const std::size_t last = (b + 1) * x.size() / stretches;
        const auto [low, high] = std::minmax_element(x.begin() + static_cast<std::ptrdiff_t>(first),
                                                     x.begin() + static_cast<std::ptrdiff_t>(last));
        const auto a = static_cast<std::size_t>(low - x.begin());
        const auto c = static_cast<std::size_t>(high - x.begin());
        sample(std::min(a, c));
        if (a != c) sample(std::max(a, c));
      }
    }
    out << "\n\n# per cycle: t_s amplitude_m natural_frequency_hz damping_ratio gamma "
           "natural_frequency_std_error_hz damping_ratio_std_error (nan: none)\n";
    for (const auto& p : decay->curve) {
      out << format_number(p.time_s) << ' ' << format_number(p.amplitude_m) << ' '
          << format_number(p.natural_frequency_hz) << ' ' << format_number(p.damping_ratio) << ' '
          << format_number(p.gamma) << ' ' << format_number(p.natural_frequency_std_error_hz) << ' '
          << format_number(p.damping_ratio_std_error) << '\n';
    }
  });
  const std::string d = data.filename().string();
  write_file_atomically(script, [&](std::ostream& out) {
    out << "# damprig plot decay: edit and rerun with `gnuplot " << script.filename().string()
        << "`\n";
    out << "set terminal " << terminal << "\nset output '" << image.filename().string() << "'\n";
    char title[256];
    std::snprintf(title,
                  sizeof title,
                  "Decay %s (%s, %.3g rev/s, Gamma_R = %.3g)",
                  id.c_str(),
                  decay->configuration.c_str(),
                  decay->rotation_speed_rev_s,
                  decay->gamma_r);
    out << "set multiplot layout 3,1 title '" << title << "' noenhanced\n";
    out << "set grid\nset format y '%g'\nset xlabel 't [s]'\nset ylabel 'tip displacement [m]'\n";
    // The detected release and end of the decay.
    out << "set arrow 1 from " << format_number(decay->analysis.start_time_s) << ", graph 0 to "
        << format_number(decay->analysis.start_time_s)
        << ", graph 1 nohead dt 2 lc rgb 'dark-green'\nset arrow 2 from "
        << format_number(decay->analysis.end_time_s) << ", graph 0 to "
        << format_number(decay->analysis.end_time_s)
        << ", graph 1 nohead dt 2 lc rgb 'dark-green'\nset label 1 'release' at "
        << format_number(decay->analysis.start_time_s)
        << ", graph 0.06 offset 0.5,0 textcolor rgb 'dark-green'\nset label 2 'end' at "
        << format_number(decay->analysis.end_time_s)
        << ", graph 0.06 right offset -0.5,0 textcolor rgb 'dark-green'\n";
    out << "plot '" << d
        << "' index 0 using 1:2 with lines lc rgb 'gray40' title 'signal (offset removed)', '" << d
        << "' index 1 using 1:2 with linespoints pt 7 ps 0.5 lc rgb 'red' title 'envelope (per "
           "cycle)', '"
        << d << "' index 1 using 1:(-$2) with linespoints pt 7 ps 0.5 lc rgb 'red' notitle\n";
    out << "unset arrow\nunset label\nset xlabel 'amplitude A [m]'\nset ylabel 'f_n [Hz]'\n";
    // Each point with its 2-sigma bar where the cycle method states an error (a nan skips it), the
    // bars drawn first so that the points lie on them.
    out << "plot '" << d
        << "' index 1 using 2:3:(2*$6) with yerrorbars ps 0 lc rgb 'gray50' title '2 sigma', '" << d
        << "' index 1 using 2:3 with linespoints pt 7 title 'backbone f_n(A)'\n";
    out << "set ylabel 'damping ratio'\n";
    out << "plot '" << d
        << "' index 1 using 2:4:(2*$7) with yerrorbars ps 0 lc rgb 'gray50' title '2 sigma', '" << d
        << "' index 1 using 2:4 with linespoints pt 7 lc rgb 'blue' title 'damping curve "
           "zeta(A)'\n";
    out << "unset multiplot\n";
  });
  return files;
}

GnuplotFiles write_system_plot(const SystemCharacterization& system, const fs::path& image) {
  const std::string terminal = gnuplot_terminal(image);
  const GnuplotFiles files = gnuplot_files_for(image);
  const fs::path& data = files.data;
  const fs::path& script = files.script;
  write_file_atomically(data, [&](std::ostream& out) {
    out << "# damprig plot system: rotation_speed_rev_s natural_frequency_hz damping_ratio "
           "equivalent_mass_kg "
           "equivalent_stiffness_n_m equivalent_damping_n_s_m\n";
    for (const auto& p : system.points) {
      out << format_number(p.rotation_speed_rev_s) << ' ' << format_number(p.natural_frequency_hz)
          << ' ' << format_number(p.damping_ratio) << ' ' << format_number(p.equivalent_mass_kg)
          << ' ' << format_number(p.equivalent_stiffness_n_m) << ' '
          << format_number(p.equivalent_damping_n_s_m) << '\n';
    }
  });
  const std::string d = data.filename().string();
  write_file_atomically(script, [&](std::ostream& out) {
    out << "# damprig plot system: edit and rerun with `gnuplot " << script.filename().string()
        << "`\n";
    out << "set terminal " << terminal << "\nset output '" << image.filename().string() << "'\n";
    char title[256];
    std::snprintf(
        title,
        sizeof title,
        "Beam plus empty container: f0 = %.4g Hz, Southwell S = %.4g +- %.2g (beam model %.4g)",
        system.natural_frequency_at_rest_hz,
        system.southwell_coefficient,
        system.southwell_standard_error,
        system.model_southwell_coefficient);
    out << "set multiplot layout 3,2 title '" << title << "' noenhanced\n";
    out << "set grid\nset format y '%g'\nset xlabel 'Omega [rev/s]'\n";
    out << "f0 = " << format_number(system.natural_frequency_at_rest_hz)
        << "\nS = " << format_number(system.southwell_coefficient) << "\n";
    out << "set ylabel 'f_n [Hz]'\nplot '" << d
        << "' using 1:2 with points pt 7 title 'measured', sqrt(f0**2 + S*x**2) title 'Southwell "
           "fit'\n";
    out << "set ylabel 'zeta'\nplot '" << d << "' using 1:3 with linespoints pt 7 notitle\n";
    out << "set ylabel 'm_e [kg]'\nplot '" << d << "' using 1:4 with linespoints pt 7 notitle\n";
    out << "set ylabel 'k_e [N/m]'\nplot '" << d << "' using 1:5 with linespoints pt 7 notitle\n";
    out << "set ylabel 'c_e [N s/m]'\nplot '" << d << "' using 1:6 with linespoints pt 7 notitle\n";
    out << "unset multiplot\n";
  });
  return files;
}

GnuplotFiles write_zones_plot(const ZoneResults& measured,
                              const ZoneResults* beside,
                              const std::vector<ZoneBand>& bands,
                              const fs::path& image) {
  const std::string terminal = gnuplot_terminal(image);
  const ResultsFile& results = *measured.results;
  std::vector<ZoneSet> sets{zone_set(results, "")};
  if (sets.front().by_container.empty())
    throw Error(measured.name + ": no analysed decays with balls in a rotating test to plot");
  if (beside != nullptr) {
    sets.push_back(zone_set(*beside->results, beside->name + ": "));
    if (sets.back().by_container.empty())
      throw Error(beside->name + ": no analysed decays with balls in a rotating test to plot");
  }
  const auto container_of = [](const std::string& configuration) {
    return configuration.substr(0, configuration.find('-'));
  };
  const GnuplotFiles files = gnuplot_files_for(image);
  const fs::path& data = files.data;
  const fs::path& script = files.script;
  std::set<std::string> containers;
  for (const auto& set : sets) {
    for (const auto& [container, decays] : set.by_container) containers.insert(container);
  }
  std::map<std::string, const DampingZones*> zones;
  for (const auto& z : results.zones) zones[z.configuration] = &z;

  // Data: per set, one gnuplot index per container for the cycles, then one per container for the
  // release values; columns documented in the file.
  write_file_atomically(data, [&](std::ostream& out) {
    out << "# damprig plot zones: " << measured.name
        << (beside == nullptr ? "" : " beside " + beside->name) << "\n";
    for (const auto& set : sets) write_zone_blocks(out, set, containers);
    for (const auto& c : bands) {
      out << "# band of " << c.configuration << " at " << format_number(c.rotation_speed_rev_s)
          << " rev/s: gamma_over_gamma_r damping_ratio lower_95 upper_95\n";
      for (std::size_t k = 0; k < c.gamma_ratio.size(); ++k) {
        out << format_number(c.gamma_ratio[k]) << ' ' << format_number(c.damping_ratio[k]) << ' '
            << format_number(c.lower_95[k]) << ' ' << format_number(c.upper_95[k]) << '\n';
      }
      out << "\n\n";
    }
  });
  const std::size_t band_index = sets.size() * 2 * containers.size();
  const std::size_t per_set = 2 * containers.size();
  // The measured set in filled markers coloured by Gamma_R; the set beside it in open markers and
  // dashed lines, so that the two read apart in one panel.
  const auto series_name = [&](std::size_t s, double ball) {
    return (s == 0 ? std::string(beside == nullptr ? "" : measured.name + ", ")
                   : beside->name + ", ") +
           format_number(ball * 1e3) + " mm balls";
  };

  write_file_atomically(script, [&](std::ostream& out) {
    out << "# damprig plot zones: edit and rerun with `gnuplot " << script.filename().string()
        << "`\n";
    if (beside != nullptr)
      out << "# 'beside': " << beside->name << " (open markers, dashed lines)\n";
    out << "set terminal " << terminal << "\n";
    out << "set output '" << image.filename().string() << "'\n";
    out << "set multiplot layout " << containers.size()
        << ",2 title 'Damping zones: " << measured.name
        << (beside == nullptr ? "" : " beside " + beside->name) << "' noenhanced\n";
    out << "set grid\nset key top left box opaque\nset palette rgb 33,13,10\nset logscale cb\nset "
           "cblabel 'Gamma_R'\n";
    out << "# dashed black: transition Gamma/Gamma_R; red dashed: Gamma_R beyond which the high "
           "zone no longer\n"
           "# occurs at the release amplitude; blue dotted: Gamma_R beyond which the low zone "
           "stops working\n";
    std::size_t block = 0;
    for (const auto& container : containers) {
      out << "set title 'Container " << container << ": damping ratio against Gamma/Gamma_R'\n";
      out << "set logscale x\nset xlabel 'Gamma / Gamma_R'\nset ylabel 'damping ratio zeta'\nunset "
             "arrow\n";
      int arrow = 1;
      for (const auto& [name, z] : zones) {
        if (name.rfind(container + "-", 0) == 0 && z->status == "ok") {
          out << "set arrow " << arrow++ << " from " << format_number(z->transition_gamma_ratio)
              << ", graph 0 to " << format_number(z->transition_gamma_ratio)
              << ", graph 1 nohead dt 2 lw 2\n";
          out << "set label " << arrow << " '" << name << " transition' at "
              << format_number(z->transition_gamma_ratio)
              << ", graph 0.95 rotate by 90 right offset -1,0\n";
        }
      }
      out << "plot ";
      bool first = true;
      // Each point's 2-sigma bar (where the cycle method states one) under the points.
      for (std::size_t s = 0; s < sets.size(); ++s) {
        if (sets[s].by_container.find(container) == sets[s].by_container.end()) continue;
        out << (first ? "" : ", ") << "'" << data.filename().string() << "' index "
            << s * per_set + block
            << " using 1:2:(2*$5) with yerrorbars ps 0 lc rgb 'gray60' notitle";
        first = false;
      }
      for (std::size_t s = 0; s < sets.size(); ++s) {
        const auto it = sets[s].by_container.find(container);
        if (it == sets[s].by_container.end()) continue;
        std::set<double> balls;
        for (const auto* d : it->second) balls.insert(d->ball_diameter_m);
        int pt = s == 0 ? 5 : 4;
        for (double ball : balls) {
          out << (first ? "" : ", ") << "'" << data.filename().string() << "' index "
              << s * per_set + block << " using 1:($4 == " << format_number(ball * 1e3)
              << " ? $2 : NaN):3 with points pt " << pt << " ps 0.6 lc palette title '"
              << series_name(s, ball) << "'";
          pt += 2;
          first = false;
        }
      }
      for (std::size_t b = 0; b < bands.size(); ++b) {
        if (container_of(bands[b].configuration) != container) continue;
        out << (first ? "" : ", ") << "'" << data.filename().string() << "' index "
            << band_index + b
            << " using 1:3:4 with filledcurves fs transparent solid 0.25 lc rgb 'gray40' title '"
            << bands[b].configuration << " at " << format_number(bands[b].rotation_speed_rev_s)
            << " rev/s: 95 % predictive band', '" << data.filename().string() << "' index "
            << band_index + b << " using 1:2 with lines lc rgb 'gray20' notitle";
        first = false;
      }
      out << "\n";
      out << "unset label\nunset arrow\n";
      out << "set title 'Container " << container
          << ": damping ratio at the release amplitude against Gamma_R'\n";
      out << "set logscale x\nset xlabel 'Gamma_R'\nset ylabel 'zeta at release'\n";
      arrow = 1;
      for (const auto& [name, z] : zones) {
        if (name.rfind(container + "-", 0) != 0 || z->status != "ok") continue;
        if (std::isfinite(z->high_zone_limit_gamma_r) && z->high_zone_limit_gamma_r > 0.0) {
          out << "set arrow " << arrow++ << " from " << format_number(z->high_zone_limit_gamma_r)
              << ", graph 0 to " << format_number(z->high_zone_limit_gamma_r)
              << ", graph 1 nohead dt 2 lw 2 lc rgb 'red'\n";
        }
        if (std::isfinite(z->low_zone_limit_gamma_r) && z->low_zone_limit_gamma_r > 0.0) {
          out << "set arrow " << arrow++ << " from " << format_number(z->low_zone_limit_gamma_r)
              << ", graph 0 to " << format_number(z->low_zone_limit_gamma_r)
              << ", graph 1 nohead dt 3 lw 2 lc rgb 'blue'\n";
        }
      }
      out << "unset colorbox\nplot ";
      first = true;
      for (std::size_t s = 0; s < sets.size(); ++s) {
        const auto it = sets[s].by_container.find(container);
        if (it == sets[s].by_container.end()) continue;
        std::set<double> balls;
        for (const auto* d : it->second) balls.insert(d->ball_diameter_m);
        int line = 1;
        for (double ball : balls) {
          out << (first ? "" : ", ") << "'" << data.filename().string() << "' index "
              << s * per_set + containers.size() + block
              << " using 1:($3 == " << format_number(ball * 1e3)
              << " ? $2 : NaN) with linespoints pt " << (s == 0 ? 7 : 6) << " dt "
              << (s == 0 ? 1 : 2) << " lc " << line << " title '" << series_name(s, ball) << "'";
          ++line;
          first = false;
        }
      }
      out << "\nset colorbox\n";
      out << "unset arrow\n";
      ++block;
    }
    out << "unset multiplot\n";
  });
  return files;
}

}  // namespace damprig::rig
