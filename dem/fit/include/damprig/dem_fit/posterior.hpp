// A posterior density over the unit cube [0, 1]^n (a calibration's parameters, each mapped onto
// [0, 1] so that the prior is uniform there), put on points by deterministic quadrature and
// summarised by its marginal quantiles, mean, correlation, mode and highest-density level.
//
// The density is evaluated on a regular grid of cell centres for n <= 2 and on a Sobol sequence for
// n >= 3, first over the whole cube, then again over the smallest box that holds every point within
// a factor e^-14 of the largest density, widened by one cell on each side, while that box is less
// than two thirds of the last one along some axis (at most six refinements). The last set of points
// carries the weights; the mass outside the box is below e^-14 of the peak per cell and is
// neglected. The same density gives the same points and weights.
//
// Limits: a density with two separated modes is put on one box that holds both (correct, but with
// fewer points per mode); for n >= 3 the Sobol points are coarser than a grid.
#pragma once

#include <Eigen/Dense>
#include <functional>
#include <vector>

namespace damprig::dem_fit {

// ln of the unnormalised density at z (in the unit cube); -infinity where it is zero.
using LogDensity = std::function<double(const Eigen::VectorXd& z)>;

struct PosteriorSettings {
  int grid_points_per_axis = 81;  // n <= 2
  int sobol_points = 1 << 13;     // n >= 3
  int max_refinements = 6;
};

struct WeightedPoints {
  Eigen::MatrixXd z;            // points x n
  Eigen::VectorXd log_density;  // at each point
  Eigen::VectorXd weight;       // normalised: sums to 1
  Eigen::VectorXd box_lower;    // the box the points fill
  Eigen::VectorXd box_upper;
};

// Evaluates `log_density` over the cube as above. `evaluate_many` (optional) evaluates a batch of
// points at once (on threads, say); without it the points are evaluated one by one. Throws
// damprig::Error when the density is -infinity or not finite at every point.
WeightedPoints weighted_posterior(
    std::size_t dimensions,
    const LogDensity& log_density,
    const PosteriorSettings& settings = {},
    const std::function<void(const Eigen::MatrixXd&, Eigen::VectorXd&)>& evaluate_many = {});

struct MarginalSummary {
  double mean = 0.0;
  double standard_deviation = 0.0;
  double q025 = 0.0;  // equal-tailed quantiles
  double q160 = 0.0;
  double q500 = 0.0;
  double q840 = 0.0;
  double q975 = 0.0;
};

// The marginal of coordinate k: the weighted quantiles interpolated between neighbouring values.
MarginalSummary marginal(const WeightedPoints& p, std::size_t k);

// The weighted correlation matrix of the coordinates (n x n).
Eigen::MatrixXd posterior_correlation(const WeightedPoints& p);

// The point of largest density.
Eigen::VectorXd posterior_mode(const WeightedPoints& p);

// The density level whose superlevel set holds `mass` of the weight (0 < mass < 1): the
// highest-posterior-density region's boundary, as ln density.
double highest_density_level(const WeightedPoints& p, double mass);

}  // namespace damprig::dem_fit
