// Damping curve zeta(A) and backbone f(A) of a decay on an amplitude grid: the per-cycle points of
// the reduction (rig::DecayCurvePoint) averaged in logarithmically spaced amplitude bins, with the
// scatter of each bin's mean estimated from its points. A measured decay and a simulated one are
// put on the same bins, which fixes the residuals' count whatever the simulation does.
#pragma once

#include <cstddef>
#include <vector>

#include "damprig/rig/reduction.hpp"

namespace damprig::dem_fit {

// Bin edges: `bins` + 1 amplitudes, logarithmically spaced from `lower` to `upper` [m] (0 < lower <
// upper).
std::vector<double> amplitude_bin_edges(double lower, double upper, int bins);

// A curve on bins. Bins without enough points hold NaN.
struct BinnedCurve {
  std::vector<double> edges_m;        // bins + 1
  std::vector<double> amplitude_m;    // geometric centre of each bin
  std::vector<double> damping_ratio;  // mean of the points in the bin
  std::vector<double> frequency_hz;
  std::vector<double> damping_scatter;    // standard error of the mean: s / sqrt(n)
  std::vector<double> frequency_scatter;  // relative: s_f / sqrt(n) / mean f
  std::vector<std::size_t> points;
};

// The measured curve: the points of every decay given, each bin's mean and standard error from at
// least `min_points` points (NaN below that).
BinnedCurve bin_measured_curve(const std::vector<rig::DecayCurvePoint>& points,
                               const std::vector<double>& edges,
                               int min_points);

// A simulated curve on the same bins: the mean of its points in a bin; a bin it has no point in
// takes the value interpolated linearly in ln A between its nearest points, or the nearest point's
// where the bin lies beyond them (`extrapolated` counts those bins). Needs at least one point.
struct SimulatedOnBins {
  std::vector<double> damping_ratio;
  std::vector<double> frequency_hz;
  std::size_t extrapolated = 0;
};
SimulatedOnBins simulated_on_bins(const std::vector<double>& amplitude_m,
                                  const std::vector<double>& frequency_hz,
                                  const std::vector<double>& damping_ratio,
                                  const std::vector<double>& edges);

}  // namespace damprig::dem_fit
