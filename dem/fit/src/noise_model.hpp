// Private to dem_fit: the fit's output vector and its noise. Per target and used amplitude bin the
// outputs are zeta (when its weight is not 0), then f / f_meas - 1 (likewise), all targets
// concatenated. The measurement's side is the binned measured curve with the standard error of
// each bin's mean. The DEM's seed-to-seed scatter changes across the box (a restitution of 0.9
// scatters more than one of 0.5), so each output's variance is a function of z: a Gaussian process
// on the logarithms of the points' sample variances (stochastic kriging, Ankenman et al. 2010; the
// log of a sample variance of nu degrees of freedom has the known bias psi(nu/2) + ln(2/nu) and
// variance psi'(nu/2), which the process takes out and takes as noise), the correlations between
// outputs pooled over every point (block-diagonal: targets are separate runs). The weights divide
// the noise.
#pragma once

#include <Eigen/Dense>
#include <optional>
#include <vector>

#include "damprig/dem_fit/calibration.hpp"
#include "damprig/dem_fit/emulator.hpp"

namespace damprig::dem_fit::detail {

class NoiseModel {
 public:
  NoiseModel(const FitConfig& config, const std::vector<PreparedTarget>& targets);

  std::size_t size() const { return static_cast<std::size_t>(measured_.size()); }
  std::size_t targets() const { return offsets_.size(); }
  std::size_t offset(std::size_t t) const { return offsets_[t]; }
  std::size_t target_size(std::size_t t) const { return sizes_[t]; }
  bool damping_used() const { return damping_; }
  bool frequency_used() const { return frequency_; }

  // A run's outputs of target t in the layout (its points put on the measured bins).
  Eigen::VectorXd outputs(std::size_t t, const SimulatedDecay& run) const;
  const Eigen::VectorXd& measured() const { return measured_; }
  // The measurement's variance of each output (the bin mean's standard error squared, floored).
  const Eigen::VectorXd& measured_variance() const { return measured_variance_; }
  const Eigen::VectorXd& weights() const { return weights_; }

  // The DEM's scatter of one run's outputs from groups of runs at one point (each group the
  // per-seed output vectors of the point at z[g]; groups of one add nothing): the variances'
  // process and the pooled correlations. Returns the degrees of freedom it rests on; with none the
  // DEM's scatter is taken as zero. `threads` fit the processes.
  std::size_t set_dem_scatter(const std::vector<Eigen::VectorXd>& z,
                              const std::vector<std::vector<Eigen::VectorXd>>& groups,
                              int threads);
  // The DEM's variance of each output of one run at z, and its covariance (block-diagonal).
  Eigen::VectorXd dem_variance(const Eigen::VectorXd& z) const;
  Eigen::MatrixXd dem_covariance(const Eigen::VectorXd& z) const;

  // The likelihood's covariance of the measured outputs about the DEM's seed mean at z: the
  // measurement's variance plus the DEM's scatter over the target's measured decays (each measured
  // release is one realisation of the chaos), over the weights, times `scale`.
  Eigen::MatrixXd data_covariance(const Eigen::VectorXd& z, double scale = 1.0) const;
  // The measurement's part alone (before the DEM's scatter is known).
  Eigen::MatrixXd measurement_covariance() const;
  // The same as data_covariance for a simulated mean of `seeds` seeds set against the measurement.
  Eigen::MatrixXd check_covariance(const Eigen::VectorXd& z, int seeds) const;

 private:
  bool damping_ = true;
  bool frequency_ = true;
  std::vector<std::size_t> offsets_;
  std::vector<std::size_t> sizes_;
  std::vector<const PreparedTarget*> targets_;
  Eigen::VectorXd measured_;
  Eigen::VectorXd measured_variance_;
  Eigen::VectorXd weights_;
  Eigen::VectorXd releases_;              // the measured decays of each output's target
  Eigen::MatrixXd correlation_;           // pooled, block-diagonal
  std::optional<Emulator> log_variance_;  // of one run's outputs, bias taken out
  Eigen::VectorXd fallback_variance_;     // pooled, where no process could be fitted
};

}  // namespace damprig::dem_fit::detail
