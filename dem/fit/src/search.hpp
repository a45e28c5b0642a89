// Private to dem_fit: the search on the emulator. The emulator is fitted to the points that ran
// (their seed means, each output's noise the DEM's variance over the point's seeds); the
// likelihood of the measured outputs at z is Gaussian with the data's covariance (NoiseModel) plus
// the emulator's variance at z; the posterior under a uniform prior on the unit cube is put on
// points (posterior.hpp); a round adds the points where the posterior lies and the emulator is
// least sure; the best point is the emulator's least-squares fit (Ceres) from the posterior's mode.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "damprig/dem_fit/emulator.hpp"
#include "damprig/dem_fit/posterior.hpp"
#include "noise_model.hpp"
#include "trial_runs.hpp"

namespace damprig::dem_fit::detail {

// The design as distinct points: the points at the same z (a noise repeat at an explored point, a
// pick that lands on a run point) are one, with the per-seed outputs of both, a run that both hold
// (the same seed at the same values: a bit-identical output) counted once. The emulator and the
// DEM's scatter see each run once, so that a repeated point does not count as new evidence.
std::vector<EvaluatedPoint> distinct_points(const std::vector<EvaluatedPoint>& points);

// The emulator of the points that ran (at least two), fitted on `threads` threads.
Emulator fit_emulator(const std::vector<EvaluatedPoint>& points,
                      const NoiseModel& noise,
                      int threads);

class EmulatedLikelihood {
 public:
  // `scale` multiplies the data's covariance (the model-discrepancy factor).
  EmulatedLikelihood(const Emulator& emulator, const NoiseModel& noise, double scale);
  // ln N(measured; emulator mean, data covariance + emulator variance) at z.
  double log_density(const Eigen::VectorXd& z) const;
  // The emulator's variance over the data's, averaged over the outputs, at z.
  double emulator_share(const Eigen::VectorXd& z) const;
  // The emulator's mean at z against the measurement, whitened by the data's covariance at z:
  // L^-1 (mean - y).
  Eigen::VectorXd whitened_mean_residual(const Eigen::VectorXd& z) const;

 private:
  const Emulator& emulator_;
  const NoiseModel& noise_;
  double scale_;
};

// The posterior on the emulator, its points evaluated on `threads` threads; with a `temperature`
// above 1 the likelihood's logarithm is divided by it (a wider density, for placing new points
// along the whole of a valley rather than where the posterior already is).
WeightedPoints emulated_posterior(const EmulatedLikelihood& likelihood,
                                  std::size_t dimensions,
                                  int threads,
                                  double temperature = 1.0);

// The posterior average of the emulator's share (the stopping measure).
double posterior_emulator_share(const EmulatedLikelihood& likelihood, const WeightedPoints& p);

// `count` new points for a round (fewer only where the posterior has fewer outside the design)
// from a (tempered) posterior: half where its weight times the emulator's share is largest, half
// where the weight alone is, each pick shading its neighbourhood (within the emulator's median
// length scales) so that a batch spreads out. The points already in the `design` shade theirs
// before the first pick, and none is picked: a round never runs a point again.
std::vector<Eigen::VectorXd> next_points(const WeightedPoints& posterior,
                                         const EmulatedLikelihood& likelihood,
                                         const Emulator& emulator,
                                         const std::vector<Eigen::VectorXd>& design,
                                         std::size_t count);

// The emulator's least-squares fit to the measurement (whitened by the data's covariance), by
// Ceres' Levenberg-Marquardt within the unit cube from `start`.
Eigen::VectorXd best_fit_point(const EmulatedLikelihood& likelihood, const Eigen::VectorXd& start);

}  // namespace damprig::dem_fit::detail
