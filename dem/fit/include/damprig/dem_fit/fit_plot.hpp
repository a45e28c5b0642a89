// The calibration's plot as a gnuplot script and data file beside the image (rig/gnuplot_plots.hpp
// for the others): per target the measured zeta(A) and f_n(A) with their noise beside the
// calibrated model's; per parameter its posterior marginal with the 95 % interval; for two
// parameters the 68 % and 95 % highest-density regions over the points the fit ran.
#pragma once

#include <filesystem>

#include "damprig/dem_fit/calibration.hpp"
#include "damprig/rig/gnuplot_plots.hpp"

namespace damprig::dem_fit {

rig::GnuplotFiles write_fit_plot(const FitSummary& fit, const std::filesystem::path& image);

}  // namespace damprig::dem_fit
