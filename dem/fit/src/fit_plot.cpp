#include "damprig/dem_fit/fit_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "damprig/core/output_file.hpp"

namespace damprig::dem_fit {

namespace fs = std::filesystem;

rig::GnuplotFiles write_fit_plot(const FitSummary& fit, const fs::path& image) {
  const std::string terminal = rig::gnuplot_terminal(image);
  const rig::GnuplotFiles files = rig::gnuplot_files_for(image);
  const fs::path& data = files.data;
  const fs::path& script = files.script;
  const std::size_t n = fit.names.size();
  const bool region = n == 2 && fit.posterior.grid;
  write_file_atomically(data, [&](std::ostream& out) {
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
  write_file_atomically(script, [&](std::ostream& out) {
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
  return files;
}

}  // namespace damprig::dem_fit
