// damprig plot zones RESULTS.h5 -o zones.svg: damping-zone plots rendered by gnuplot from a script
// and a data file written beside the image (so that a user can restyle them); also one decay, the
// system characterisation and a DEM calibration (plot fit).
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>

#include "cli_support.hpp"
#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"
#include "damprig/dem_fit/calibration.hpp"
#include "damprig/dem_fit/prediction.hpp"
#include "damprig/rig/results.hpp"
#include "damprig/rig/system_characterization.hpp"

extern char** environ;

namespace damprig::tools {
namespace {

struct PlotOptions {
  std::string input;
  std::string output;
};

std::string terminal_for(const std::filesystem::path& image) {
  const std::string ext = image.extension().string();
  if (ext == ".svg") return "svg size 1400,1000 dynamic font 'Sans,12'";
  if (ext == ".png") return "pngcairo size 1400,1000 font 'Sans,11'";
  if (ext == ".pdf") return "pdfcairo size 14in,10in font 'Sans,11'";
  throw Error(image.string() + ": unknown image type '" + ext + "' (use .svg, .png or .pdf)");
}

// Runs gnuplot on a script; a missing gnuplot is a clear error.
void run_gnuplot(const std::filesystem::path& script) {
  std::string program = "gnuplot";
  std::string argument = script.string();
  char* argv[] = {program.data(), argument.data(), nullptr};
  pid_t pid = 0;
  if (::posix_spawnp(&pid, "gnuplot", nullptr, nullptr, argv, environ) != 0) {
    throw Error("gnuplot is not installed (apt-get install gnuplot-nox); the script is " +
                script.string());
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw Error("gnuplot failed on " + script.string());
  }
}

// gnuplot resolves the data file relative to its working directory: run it beside the files.
void render_beside(const std::filesystem::path& script) {
  namespace fs = std::filesystem;
  const auto previous = fs::current_path();
  fs::current_path(fs::absolute(script).parent_path());
  try {
    run_gnuplot(script.filename());
  } catch (...) {
    fs::current_path(previous);
    throw;
  }
  fs::current_path(previous);
}

int run_plot_decay(const PlotOptions& options, const std::string& id) {
  namespace fs = std::filesystem;
  const rig::ResultsFile results = rig::read_results(options.input);
  const fs::path image(options.output);
  const std::string terminal = terminal_for(image);
  const rig::DecayResult* decay = nullptr;
  std::string ids;
  for (const auto& d : results.decays) {
    const std::string name =
        fs::path(d.recording).stem().string() + "_decay" + std::to_string(d.index);
    if (name == id) decay = &d;
    if (d.accepted) ids += (ids.empty() ? "" : ", ") + name;
  }
  if (decay == nullptr) {
    throw Error(
        options.input + ": no decay '" + id + "' (" +
        (ids.empty() ? std::string("no decay of it was analysed") : "analysed decays: " + ids) +
        ")");
  }
  if (!decay->accepted)
    throw Error(options.input + ": decay '" + id + "' was not analysed: " + decay->reason);
  const fs::path data = fs::path(image).replace_extension(".dat");
  const fs::path script = fs::path(image).replace_extension(".gp");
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
  damprig::write_file_atomically(data, [&](std::ostream& out) {
    out << "# damprig plot decay " << id
        << ": t_s tip_displacement_m (mean over the decay removed)\n";
    for (std::size_t k = 0; k < decay->tip_displacement_m.size(); ++k) {
      out << format_number(decay->segment_start_s + static_cast<double>(k) / decay->sample_rate_hz)
          << ' ' << format_number(decay->tip_displacement_m[k] - offset) << '\n';
    }
    out << "\n\n# per cycle: t_s amplitude_m natural_frequency_hz damping_ratio gamma\n";
    for (const auto& p : decay->curve) {
      out << format_number(p.time_s) << ' ' << format_number(p.amplitude_m) << ' '
          << format_number(p.natural_frequency_hz) << ' ' << format_number(p.damping_ratio) << ' '
          << format_number(p.gamma) << '\n';
    }
  });
  const std::string d = data.filename().string();
  damprig::write_file_atomically(script, [&](std::ostream& out) {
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
    out << "plot '" << d
        << "' index 0 using 1:2 with lines lc rgb 'gray40' title 'signal (offset removed)', '" << d
        << "' index 1 using 1:2 with linespoints pt 7 ps 0.5 lc rgb 'red' title 'envelope (per "
           "cycle)', '"
        << d << "' index 1 using 1:(-$2) with linespoints pt 7 ps 0.5 lc rgb 'red' notitle\n";
    out << "set xlabel 'amplitude A [m]'\nset ylabel 'f_n [Hz]'\n";
    out << "plot '" << d << "' index 1 using 2:3 with linespoints pt 7 title 'backbone f_n(A)'\n";
    out << "set ylabel 'damping ratio'\n";
    out << "plot '" << d
        << "' index 1 using 2:4 with linespoints pt 7 lc rgb 'blue' title 'damping curve "
           "zeta(A)'\n";
    out << "unset multiplot\n";
  });
  render_beside(script);
  std::cout << "damprig plot decay: " << image.string() << "\n";
  return kSuccess;
}

int run_plot_system(const PlotOptions& options) {
  namespace fs = std::filesystem;
  const fs::path image(options.output);
  const std::string terminal = terminal_for(image);
  const fs::path data = fs::path(image).replace_extension(".dat");
  const fs::path script = fs::path(image).replace_extension(".gp");
  const rig::SystemCharacterization system = rig::read_system(options.input);
  damprig::write_file_atomically(data, [&](std::ostream& out) {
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
  damprig::write_file_atomically(script, [&](std::ostream& out) {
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
  render_beside(script);
  std::cout << "damprig plot system: " << image.string() << "\n";
  return kSuccess;
}

// The decays of one results file that the zones plot shows, by container.
struct ZoneSet {
  std::string label;  // legend prefix: "" for the measured set, e.g. "DEM, calibrated: " beside it
  std::map<std::string, std::vector<const rig::DecayResult*>> by_container;
};

ZoneSet zone_set(const rig::ResultsFile& results, std::string label) {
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
        << ": gamma_over_gamma_r damping_ratio gamma_r ball_diameter_mm\n";
    const auto it = set.by_container.find(container);
    if (it != set.by_container.end()) {
      for (const auto* d : it->second) {
        for (const auto& p : d->curve) {
          out << format_number(p.gamma_ratio) << ' ' << format_number(p.damping_ratio) << ' '
              << format_number(d->gamma_r) << ' ' << format_number(d->ball_diameter_m * 1e3)
              << '\n';
        }
      }
    } else {
      out << "NaN NaN NaN NaN\n";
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

int run_plot_zones(const PlotOptions& options,
                   const std::string& beside,
                   const std::string& beside_title,
                   const std::string& band) {
  namespace fs = std::filesystem;
  const fs::path image(options.output);
  const std::string terminal = terminal_for(image);
  const rig::ResultsFile results = rig::read_results(options.input);
  std::vector<ZoneSet> sets{zone_set(results, "")};
  if (sets.front().by_container.empty())
    throw Error(options.input + ": no analysed decays with balls in a rotating test to plot");
  std::optional<rig::ResultsFile> other;
  if (!beside.empty()) {
    other = rig::read_results(beside);
    sets.push_back(zone_set(*other, beside_title + ": "));
    if (sets.back().by_container.empty())
      throw Error(beside + ": no analysed decays with balls in a rotating test to plot");
  }
  // The prediction's 95 % bands (damprig dem predict), at the speeds where Gamma_R > 0.
  std::vector<dem_fit::PredictedCurve> bands;
  if (!band.empty()) {
    for (auto& c : dem_fit::read_prediction(band)) {
      if (c.gamma_r > 0.0 && !c.amplitude_m.empty() && c.error.empty())
        bands.push_back(std::move(c));
    }
  }
  const auto container_of = [](const std::string& configuration) {
    return configuration.substr(0, configuration.find('-'));
  };
  const fs::path data = fs::path(image).replace_extension(".dat");
  const fs::path script = fs::path(image).replace_extension(".gp");
  std::set<std::string> containers;
  for (const auto& set : sets) {
    for (const auto& [container, decays] : set.by_container) containers.insert(container);
  }
  std::map<std::string, const rig::DampingZones*> zones;
  for (const auto& z : results.zones) zones[z.configuration] = &z;

  // Data: per set, one gnuplot index per container for the cycles, then one per container for the
  // release values; columns documented in the file.
  damprig::write_file_atomically(data, [&](std::ostream& out) {
    out << "# damprig plot zones: " << options.input << (beside.empty() ? "" : " beside " + beside)
        << "\n";
    for (const auto& set : sets) write_zone_blocks(out, set, containers);
    for (const auto& c : bands) {
      out << "# band of " << c.configuration << " at " << format_number(c.rotation_speed_rev_s)
          << " rev/s: gamma_over_gamma_r damping_ratio lower_95 upper_95\n";
      for (std::size_t k = 0; k < c.amplitude_m.size(); ++k) {
        out << format_number(c.gamma[k] / c.gamma_r) << ' ' << format_number(c.damping_ratio[k])
            << ' ' << format_number(c.damping_lower_95[k]) << ' '
            << format_number(c.damping_upper_95[k]) << '\n';
      }
      out << "\n\n";
    }
  });
  const std::size_t band_index = sets.size() * 2 * containers.size();
  const std::size_t per_set = 2 * containers.size();
  // The measured set in filled markers coloured by Gamma_R; the set beside it in open markers and
  // dashed lines, so that the two read apart in one panel.
  const auto series_name = [&](std::size_t s, double ball) {
    return (s == 0 ? std::string(beside.empty() ? "" : "measured, ") : beside_title + ", ") +
           format_number(ball * 1e3) + " mm balls";
  };

  damprig::write_file_atomically(script, [&](std::ostream& out) {
    out << "# damprig plot zones: edit and rerun with `gnuplot " << script.filename().string()
        << "`\n";
    if (!beside.empty()) out << "# 'beside': " << beside << " (open markers, dashed lines)\n";
    out << "set terminal " << terminal << "\n";
    out << "set output '" << image.filename().string() << "'\n";
    out << "set multiplot layout " << containers.size()
        << ",2 title 'Damping zones: " << fs::path(options.input).filename().string()
        << (beside.empty() ? "" : " beside " + fs::path(beside).filename().string()) << "'\n";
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
  render_beside(script);
  std::cout << "damprig plot zones: " << image.string() << " (script " << script.string()
            << ", data " << data.string() << ")\n";
  return kSuccess;
}

// damprig plot fit FIT.h5: per target the measured zeta(A) and f_n(A) with their noise beside the
// calibrated model's; per parameter its posterior marginal with the 95 % interval and the points
// the fit ran; for two parameters the 68 % and 95 % highest-density regions over the design.
int run_plot_fit(const PlotOptions& options) {
  namespace fs = std::filesystem;
  const fs::path image(options.output);
  const std::string terminal = terminal_for(image);
  const dem_fit::FitSummary fit = dem_fit::read_fit(options.input);
  const fs::path data = fs::path(image).replace_extension(".dat");
  const fs::path script = fs::path(image).replace_extension(".gp");
  const std::size_t n = fit.names.size();
  const bool region = n == 2 && fit.posterior.grid;
  damprig::write_file_atomically(data, [&](std::ostream& out) {
    for (const auto& t : fit.targets) {
      out << "# target " << t.name
          << ": amplitude_m measured_damping_ratio simulated_damping_ratio damping_sigma "
             "measured_frequency_hz simulated_frequency_hz frequency_sigma_hz\n";
      for (std::size_t k = 0; k < t.amplitude_m.size(); ++k) {
        out << format_number(t.amplitude_m[k]) << ' ' << format_number(t.measured_damping_ratio[k])
            << ' ' << format_number(t.simulated_damping_ratio[k]) << ' '
            << format_number(t.damping_sigma[k]) << ' ' << format_number(t.measured_frequency_hz[k])
            << ' ' << format_number(t.simulated_frequency_hz[k]) << ' '
            << format_number(t.frequency_sigma[k] * t.measured_frequency_hz[k]) << '\n';
      }
      out << "\n\n";
    }
    out << "# design points that ran: cost then the parameters (" << n << ")\n";
    for (const auto& e : fit.design) {
      if (!e.ok || !std::isfinite(e.cost)) continue;
      out << format_number(e.cost);
      for (double v : e.parameters) out << ' ' << format_number(v);
      out << '\n';
    }
    out << "\n\n";
    // Each parameter's marginal: the posterior's weight summed over equal values.
    for (std::size_t k = 0; k < n; ++k) {
      std::map<double, double> marginal;
      for (std::size_t i = 0; i < fit.posterior.weight.size(); ++i)
        marginal[fit.posterior.parameters[i * n + k]] += fit.posterior.weight[i];
      out << "# marginal of " << fit.names[k] << ": value weight\n";
      for (const auto& [value, weight] : marginal)
        out << format_number(value) << ' ' << format_number(weight) << '\n';
      out << "\n\n";
    }
    if (region) {
      out << "# posterior grid: " << fit.names[0] << ' ' << fit.names[1] << " ln_density\n";
      const auto g = static_cast<std::size_t>(fit.posterior.grid_size);
      for (std::size_t row = 0; row < g; ++row) {
        for (std::size_t col = 0; col < g; ++col) {
          const std::size_t i = row * g + col;
          out << format_number(fit.posterior.parameters[i * 2]) << ' '
              << format_number(fit.posterior.parameters[i * 2 + 1]) << ' '
              << format_number(fit.posterior.log_density[i]) << '\n';
        }
        out << '\n';
      }
    }
  });
  const std::string d = data.filename().string();
  const std::size_t design_index = fit.targets.size();
  const std::size_t rows = fit.targets.size() + 1;
  const std::size_t columns = std::max<std::size_t>(2, n + (region ? 1 : 0));
  damprig::write_file_atomically(script, [&](std::ostream& out) {
    out << "# damprig plot fit: edit and rerun with `gnuplot " << script.filename().string()
        << "`\n";
    out << "set terminal " << terminal << "\nset output '" << image.filename().string() << "'\n";
    char title[512];
    std::snprintf(title,
                  sizeof title,
                  "Calibration: %s (%s, chi^2/dof = %.3g)",
                  fit.name.c_str(),
                  fit.status.c_str(),
                  fit.reduced_chi_square);
    out << "set multiplot layout " << rows << "," << columns << " title '" << title
        << "' noenhanced\n";
    out << "set grid\nset format y '%g'\nset logscale x\nset xlabel 'amplitude A [m]'\n";
    for (std::size_t t = 0; t < fit.targets.size(); ++t) {
      out << "set title '" << fit.targets[t].name
          << ": damping' noenhanced\nset ylabel 'damping ratio'\n";
      out << "plot '" << d << "' index " << t
          << " using 1:2:4 with yerrorbars pt 7 lc rgb 'black' title 'measured', '" << d
          << "' index " << t
          << " using 1:3 with linespoints pt 5 lc rgb 'red' title 'calibrated DEM'\n";
      out << "set title '" << fit.targets[t].name
          << ": backbone' noenhanced\nset ylabel 'f_n [Hz]'\n";
      out << "plot '" << d << "' index " << t
          << " using 1:5:7 with yerrorbars pt 7 lc rgb 'black' title 'measured', '" << d
          << "' index " << t
          << " using 1:6 with linespoints pt 5 lc rgb 'red' title 'calibrated DEM'\n";
      for (std::size_t k = 2; k < columns; ++k) out << "set multiplot next\n";
    }
    out << "unset logscale x\nset ylabel 'posterior weight'\n";
    for (std::size_t k = 0; k < n; ++k) {
      out << "set title '" << fit.names[k] << ": posterior, 95 % interval dashed' noenhanced\n"
          << "set xlabel '" << fit.names[k] << "' noenhanced\n"
          << "set xrange [" << format_number(fit.lower[k]) << ":" << format_number(fit.upper[k])
          << "]\n";
      for (int e = 0; e < 2; ++e) {
        const double x = e == 0 ? fit.lower_95[k] : fit.upper_95[k];
        out << "set arrow " << e + 1 << " from " << format_number(x) << ", graph 0 to "
            << format_number(x) << ", graph 1 nohead dt 2 lc rgb 'red'\n";
      }
      out << "plot '" << d << "' index " << design_index + 1 + k
          << " using 1:2 with impulses lc rgb 'blue' title 'marginal'\nunset arrow 1\nunset "
             "arrow 2\n";
    }
    if (region) {
      out << "set title '68 % and 95 % regions, points run' noenhanced\n"
          << "set xlabel '" << fit.names[0] << "' noenhanced\nset ylabel '" << fit.names[1]
          << "' noenhanced\n"
          << "set xrange [" << format_number(fit.lower[0]) << ":" << format_number(fit.upper[0])
          << "]\nset yrange [" << format_number(fit.lower[1]) << ":" << format_number(fit.upper[1])
          << "]\n"
          << "set view map\nset contour base\nunset surface\nset cntrparam levels discrete "
          << format_number(fit.posterior.level_95) << "," << format_number(fit.posterior.level_68)
          << "\nunset clabel\n"
          << "splot '" << d << "' index " << design_index + 1 + n
          << " using 1:2:3 with lines lc rgb 'red' title 'regions', '" << d << "' index "
          << design_index << " using 2:3:(0) with points pt 7 ps 0.5 lc rgb 'blue' nocontour "
          << "title 'runs'\n";
    }
    out << "unset multiplot\n";
  });
  render_beside(script);
  std::cout << "damprig plot fit: " << image.string() << " (script " << script.string() << ", data "
            << data.string() << ")\n";
  return kSuccess;
}

}  // namespace

void register_plot_command(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<PlotOptions>();
  CLI::App* plot =
      app.add_subcommand("plot", "Plots rendered with gnuplot (svg, png or pdf by extension)");
  plot->require_subcommand(1);
  CLI::App* zones = plot->add_subcommand(
      "zones", "Damping ratio against Gamma/Gamma_R and against Gamma_R, with zone limits");
  zones->add_option("RESULTS", options->input, "RESULTS.h5 from damprig reduce")->required();
  zones->add_option("-o,--output", options->output, "Image: .svg, .png or .pdf")->required();
  auto beside = std::make_shared<std::string>();
  zones->add_option(
      "--beside",
      *beside,
      "A second RESULTS.h5 drawn beside the first (open markers, dashed): e.g. the reduced runs of "
      "damprig dem predict beside the measured campaign");
  auto beside_title = std::make_shared<std::string>("beside");
  zones->add_option("--beside-title", *beside_title, "Legend name of the --beside results")
      ->capture_default_str();
  auto band = std::make_shared<std::string>();
  zones->add_option("--band",
                    *band,
                    "prediction.h5 of damprig dem predict: its 95 % predictive bands of zeta "
                    "drawn in the Gamma/Gamma_R panels");
  zones->callback([options, beside, beside_title, band, &exit_code] {
    exit_code = run_plot_zones(*options, *beside, *beside_title, *band);
  });

  auto decay_options = std::make_shared<PlotOptions>();
  auto decay_id = std::make_shared<std::string>();
  CLI::App* decay = plot->add_subcommand(
      "decay", "One decay: signal with envelope, backbone f_n(A), damping curve zeta(A)");
  decay->add_option("RESULTS", decay_options->input, "RESULTS.h5 from damprig reduce")->required();
  decay
      ->add_option(
          "--decay", *decay_id, "Decay ID: <recording stem>_decay<k>, e.g. B-4mm_01.40rps_decay1")
      ->required();
  decay->add_option("-o,--output", decay_options->output, "Image: .svg, .png or .pdf")->required();
  decay->callback([decay_options, decay_id, &exit_code] {
    exit_code = run_plot_decay(*decay_options, *decay_id);
  });

  auto system_options = std::make_shared<PlotOptions>();
  CLI::App* system = plot->add_subcommand(
      "system", "f_n, zeta, m_e, k_e, c_e against Omega from damprig characterize");
  system->add_option("SYSTEM", system_options->input, "SYSTEM.h5")->required();
  system->add_option("-o,--output", system_options->output, "Image: .svg, .png or .pdf")
      ->required();
  system->callback([system_options, &exit_code] { exit_code = run_plot_system(*system_options); });

  auto fit_options = std::make_shared<PlotOptions>();
  CLI::App* fit = plot->add_subcommand(
      "fit",
      "Measured against calibrated zeta(A) and f_n(A) per target, the posterior per parameter and "
      "its region for two");
  fit->add_option("FIT", fit_options->input, "FIT.h5 from damprig dem fit")->required();
  fit->add_option("-o,--output", fit_options->output, "Image: .svg, .png or .pdf")->required();
  fit->callback([fit_options, &exit_code] { exit_code = run_plot_fit(*fit_options); });
}

}  // namespace damprig::tools
