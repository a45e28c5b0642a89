// A Gaussian-process emulator of an expensive, noisy simulator (Rasmussen and Williams 2006,
// chapters 2 and 5; Kennedy and O'Hagan 2001 for its use in calibration).
//
// Each output of the simulator is modelled on its own as y(z) = beta + f(z) + e, with z in the unit
// cube [0, 1]^n, f a zero-mean Gaussian process with the Matern 5/2 kernel
//
//   k(z, z') = s2 (1 + sqrt(5) r + 5 r^2 / 3) exp(-sqrt(5) r),  r^2 = sum_k ((z_k - z'_k) / l_k)^2,
//
// one length scale l_k per input (ARD), the constant mean beta estimated by generalised least
// squares, and e the run's noise: a known variance per training point (the DEM's seed-to-seed
// scatter over the seeds a point averages) plus a fitted nugget t2 for what the kernel cannot
// follow. The hyperparameters (l, s2, t2) maximise the log marginal likelihood (Ceres' L-BFGS on
// their logarithms, several starts, bounded by a penalty). The prediction at a new z is the latent
// f's posterior mean and variance, the latter including the mean's uncertainty: far from the data
// the variance grows to s2, which is what lets a calibration see where the emulator cannot be
// trusted. The stated variance is checked by leave-one-out cross-validation (Bastos and O'Hagan
// 2009): where the training points' standardised leave-one-out errors are larger than the process
// says (their mean square above 1), the predictive variance is scaled up by that mean square, so
// that a kernel too smooth for the simulator does not make the emulator overconfident.
//
// Limits: stationary (one length scale per input over the whole cube); O(N^3) in the training
// points (a calibration has hundreds at most).
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <vector>

namespace damprig::dem_fit {

struct GaussianProcessHyperparameters {
  std::vector<double> length_scales;  // per input, in units of the unit cube
  double signal_variance = 1.0;       // s2 [output unit^2]
  double nugget_variance = 0.0;       // t2 [output unit^2], added to every point's known noise
};

struct GaussianProcessPrediction {
  double mean = 0.0;
  double variance = 0.0;  // of the latent function (not of a new noisy run)
};

class GaussianProcess {
 public:
  // The process with given hyperparameters on training inputs `z` (N x n, rows in the unit cube),
  // outputs `y` (N) and each point's known noise variance (N, >= 0).
  GaussianProcess(Eigen::MatrixXd z,
                  Eigen::VectorXd y,
                  Eigen::VectorXd noise_variance,
                  GaussianProcessHyperparameters hyperparameters);

  // The hyperparameters by maximum marginal likelihood, then the process with them. Length scales
  // are kept within [0.02, 20], the nugget at least 1e-10 of the outputs' variance.
  static GaussianProcess fit(Eigen::MatrixXd z, Eigen::VectorXd y, Eigen::VectorXd noise_variance);

  GaussianProcessPrediction predict(const Eigen::VectorXd& z) const;
  double log_marginal_likelihood() const { return log_marginal_likelihood_; }
  // The mean square of the standardised leave-one-out errors, and the factor (at least 1) the
  // predictive variance carries.
  double leave_one_out_mean_square() const { return leave_one_out_mean_square_; }
  double variance_scale() const { return std::max(1.0, leave_one_out_mean_square_); }
  // Each training point's leave-one-out error over its standard deviation.
  const Eigen::VectorXd& standardised_leave_one_out_errors() const { return leave_one_out_; }
  double mean_constant() const { return beta_; }
  const GaussianProcessHyperparameters& hyperparameters() const { return hyperparameters_; }
  Eigen::Index training_points() const { return z_.rows(); }

 private:
  Eigen::MatrixXd z_;
  Eigen::VectorXd y_;
  Eigen::VectorXd noise_variance_;
  GaussianProcessHyperparameters hyperparameters_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::VectorXd alpha_;      // K^-1 (y - beta)
  Eigen::VectorXd k_inv_one_;  // K^-1 1
  double one_k_inv_one_ = 0.0;
  double beta_ = 0.0;
  double log_marginal_likelihood_ = 0.0;
  double leave_one_out_mean_square_ = 1.0;
  Eigen::VectorXd leave_one_out_;
};

// The Matern 5/2 covariance of two inputs.
double matern52(const Eigen::VectorXd& a,
                const Eigen::VectorXd& b,
                const GaussianProcessHyperparameters& h);

// The log marginal likelihood of the training data under the hyperparameters (beta at its
// generalised-least-squares value), and, when `gradient` is given, its derivatives with respect to
// ln l_1 ... ln l_n, ln s2 and ln t2 (n + 2 values). -infinity where the covariance is not positive
// definite.
double gaussian_process_log_likelihood(const Eigen::MatrixXd& z,
                                       const Eigen::VectorXd& y,
                                       const Eigen::VectorXd& noise_variance,
                                       const GaussianProcessHyperparameters& h,
                                       std::vector<double>* gradient = nullptr);

// One process per simulator output, all on the same training inputs. The processes' errors are not
// independent (a kernel too smooth for the simulator errs alike at neighbouring amplitude bins), so
// the emulator also carries their correlation, estimated from the standardised leave-one-out errors
// and shrunk towards the identity by N / (N + m) (N points, m outputs), which a likelihood adds as
// the emulator's covariance across outputs.
class Emulator {
 public:
  Emulator() = default;
  // y: N x m (a row per training point), noise_variance: N x m; the m processes are fitted
  // `threads` at a time.
  static Emulator fit(const Eigen::MatrixXd& z,
                      const Eigen::MatrixXd& y,
                      const Eigen::MatrixXd& noise_variance,
                      int threads = 1);
  // Means and latent variances of the m outputs at z.
  void predict(const Eigen::VectorXd& z, Eigen::VectorXd& mean, Eigen::VectorXd& variance) const;
  std::size_t outputs() const { return processes_.size(); }
  // The correlation of the processes' errors (m x m, the identity with fewer than 3 points).
  const Eigen::MatrixXd& error_correlation() const { return error_correlation_; }
  const GaussianProcess& process(std::size_t j) const { return processes_[j]; }

 private:
  std::vector<GaussianProcess> processes_;
  Eigen::MatrixXd error_correlation_;
};

}  // namespace damprig::dem_fit
