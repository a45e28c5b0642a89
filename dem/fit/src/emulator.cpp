#include "damprig/dem_fit/emulator.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include "damprig/core/error.hpp"
#include "damprig/core/parallel_jobs.hpp"

namespace damprig::dem_fit {
namespace {

constexpr double kSqrt5 = 2.23606797749978969640917;
constexpr double kMinLengthScale = 0.02;
constexpr double kMaxLengthScale = 20.0;
constexpr double kMinusInfinity = -std::numeric_limits<double>::infinity();

double scaled_distance(const Eigen::VectorXd& a,
                       const Eigen::VectorXd& b,
                       const std::vector<double>& length_scales) {
  double r2 = 0.0;
  for (Eigen::Index k = 0; k < a.size(); ++k) {
    const double d = (a(k) - b(k)) / length_scales[static_cast<std::size_t>(k)];
    r2 += d * d;
  }
  return std::sqrt(r2);
}

double matern52_of_distance(double r, double signal_variance) {
  return signal_variance * (1.0 + kSqrt5 * r + 5.0 * r * r / 3.0) * std::exp(-kSqrt5 * r);
}

Eigen::MatrixXd covariance(const Eigen::MatrixXd& z,
                           const Eigen::VectorXd& noise_variance,
                           const GaussianProcessHyperparameters& h) {
  const Eigen::Index n = z.rows();
  Eigen::MatrixXd k(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    k(i, i) = h.signal_variance + noise_variance(i) + h.nugget_variance;
    for (Eigen::Index j = 0; j < i; ++j) {
      const double r = scaled_distance(z.row(i).transpose(), z.row(j).transpose(), h.length_scales);
      k(i, j) = k(j, i) = matern52_of_distance(r, h.signal_variance);
    }
  }
  return k;
}

// The negative log marginal likelihood of standardised outputs in ln l, ln s2, ln t2, with a
// quadratic penalty outside the bounds, for Ceres' L-BFGS.
class NegativeLogLikelihood final : public ceres::FirstOrderFunction {
 public:
  NegativeLogLikelihood(const Eigen::MatrixXd& z,
                        const Eigen::VectorXd& y,
                        const Eigen::VectorXd& noise_variance,
                        std::vector<double> lower,
                        std::vector<double> upper)
      : z_(z), y_(y), noise_(noise_variance), lower_(std::move(lower)), upper_(std::move(upper)) {}

  bool Evaluate(const double* p, double* cost, double* gradient) const override {
    const std::size_t count = lower_.size();
    const GaussianProcessHyperparameters h = from_parameters(p);
    std::vector<double> g;
    const double log_likelihood =
        gaussian_process_log_likelihood(z_, y_, noise_, h, gradient ? &g : nullptr);
    if (!std::isfinite(log_likelihood)) return false;
    double value = -log_likelihood;
    for (std::size_t k = 0; k < count; ++k) {
      const double below = std::max(0.0, lower_[k] - p[k]);
      const double above = std::max(0.0, p[k] - upper_[k]);
      value += kPenalty * (below * below + above * above);
      if (gradient) gradient[k] = -g[k] + 2.0 * kPenalty * (above - below);
    }
    *cost = value;
    return true;
  }
  int NumParameters() const override { return static_cast<int>(lower_.size()); }

  GaussianProcessHyperparameters from_parameters(const double* p) const {
    GaussianProcessHyperparameters h;
    const std::size_t n = lower_.size() - 2;
    for (std::size_t k = 0; k < n; ++k) h.length_scales.push_back(std::exp(p[k]));
    h.signal_variance = std::exp(p[n]);
    h.nugget_variance = std::exp(p[n + 1]);
    return h;
  }

 private:
  static constexpr double kPenalty = 100.0;
  const Eigen::MatrixXd& z_;
  const Eigen::VectorXd& y_;
  const Eigen::VectorXd& noise_;
  std::vector<double> lower_;
  std::vector<double> upper_;
};

}  // namespace

double matern52(const Eigen::VectorXd& a,
                const Eigen::VectorXd& b,
                const GaussianProcessHyperparameters& h) {
  return matern52_of_distance(scaled_distance(a, b, h.length_scales), h.signal_variance);
}

double gaussian_process_log_likelihood(const Eigen::MatrixXd& z,
                                       const Eigen::VectorXd& y,
                                       const Eigen::VectorXd& noise_variance,
                                       const GaussianProcessHyperparameters& h,
                                       std::vector<double>* gradient) {
  const Eigen::Index n = z.rows();
  const Eigen::MatrixXd k = covariance(z, noise_variance, h);
  const Eigen::LLT<Eigen::MatrixXd> llt(k);
  if (llt.info() != Eigen::Success) return kMinusInfinity;
  const Eigen::VectorXd one = Eigen::VectorXd::Ones(n);
  const Eigen::VectorXd k_inv_one = llt.solve(one);
  const double beta = k_inv_one.dot(y) / one.dot(k_inv_one);
  const Eigen::VectorXd centred = y.array() - beta;
  const Eigen::VectorXd alpha = llt.solve(centred);
  const Eigen::MatrixXd l = llt.matrixL();
  double log_det = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) log_det += 2.0 * std::log(l(i, i));
  const double value = -0.5 * centred.dot(alpha) - 0.5 * log_det -
                       0.5 * static_cast<double>(n) * std::log(2.0 * std::numbers::pi);
  if (!std::isfinite(value)) return kMinusInfinity;
  if (gradient) {
    // d/dp = 0.5 tr((alpha alpha^T - K^-1) dK/dp); beta sits at its optimum, so its own change
    // with p adds nothing.
    const std::size_t inputs = h.length_scales.size();
    gradient->assign(inputs + 2, 0.0);
    const Eigen::MatrixXd w =
        alpha * alpha.transpose() - llt.solve(Eigen::MatrixXd::Identity(n, n));
    for (Eigen::Index i = 0; i < n; ++i) {
      (*gradient)[inputs] += 0.5 * w(i, i) * h.signal_variance;
      (*gradient)[inputs + 1] += 0.5 * w(i, i) * h.nugget_variance;
      for (Eigen::Index j = 0; j < i; ++j) {
        const double r =
            scaled_distance(z.row(i).transpose(), z.row(j).transpose(), h.length_scales);
        const double e = std::exp(-kSqrt5 * r);
        // d k / d ln l_k = s2 (5/3) (1 + sqrt(5) r) exp(-sqrt(5) r) d_k^2 / l_k^2
        const double common = h.signal_variance * (5.0 / 3.0) * (1.0 + kSqrt5 * r) * e;
        const double kij = h.signal_variance * (1.0 + kSqrt5 * r + 5.0 * r * r / 3.0) * e;
        (*gradient)[inputs] += w(i, j) * kij;  // twice the off-diagonal half
        for (std::size_t c = 0; c < inputs; ++c) {
          const double d =
              (z(i, static_cast<Eigen::Index>(c)) - z(j, static_cast<Eigen::Index>(c))) /
              h.length_scales[c];
          (*gradient)[c] += w(i, j) * common * d * d;
        }
      }
    }
  }
  return value;
}

GaussianProcess::GaussianProcess(Eigen::MatrixXd z,
                                 Eigen::VectorXd y,
                                 Eigen::VectorXd noise_variance,
                                 GaussianProcessHyperparameters hyperparameters)
    : z_(std::move(z)),
      y_(std::move(y)),
      noise_variance_(std::move(noise_variance)),
      hyperparameters_(std::move(hyperparameters)) {
  DAMPRIG_CHECK(z_.rows() == y_.size() && y_.size() == noise_variance_.size() && z_.rows() > 0,
                "a Gaussian process needs as many outputs and noise variances as inputs");
  DAMPRIG_CHECK(hyperparameters_.length_scales.size() == static_cast<std::size_t>(z_.cols()),
                "a Gaussian process needs one length scale per input");
  const Eigen::Index n = z_.rows();
  llt_.compute(covariance(z_, noise_variance_, hyperparameters_));
  DAMPRIG_CHECK(llt_.info() == Eigen::Success,
                "the Gaussian process's covariance is not positive definite");
  const Eigen::VectorXd one = Eigen::VectorXd::Ones(n);
  k_inv_one_ = llt_.solve(one);
  one_k_inv_one_ = one.dot(k_inv_one_);
  beta_ = k_inv_one_.dot(y_) / one_k_inv_one_;
  alpha_ = llt_.solve((y_.array() - beta_).matrix());
  log_marginal_likelihood_ =
      gaussian_process_log_likelihood(z_, y_, noise_variance_, hyperparameters_);
  // Leave-one-out: the error at point i without it is alpha_i / [K^-1]_ii, its variance
  // 1 / [K^-1]_ii (Rasmussen and Williams, eq. 5.12), so the standardised square is
  // alpha_i^2 / [K^-1]_ii.
  if (n >= 3) {
    const Eigen::VectorXd inverse_diagonal = llt_.solve(Eigen::MatrixXd::Identity(n, n)).diagonal();
    leave_one_out_ = alpha_.cwiseQuotient(inverse_diagonal.cwiseSqrt());
    leave_one_out_mean_square_ = leave_one_out_.squaredNorm() / static_cast<double>(n);
  }
}

GaussianProcess GaussianProcess::fit(Eigen::MatrixXd z,
                                     Eigen::VectorXd y,
                                     Eigen::VectorXd noise_variance) {
  const Eigen::Index n = z.rows();
  const std::size_t inputs = static_cast<std::size_t>(z.cols());
  // Standardised outputs: the optimiser's starts and bounds then mean the same on any scale.
  const double mean = y.mean();
  double scale = std::sqrt((y.array() - mean).square().sum() /
                           static_cast<double>(std::max<Eigen::Index>(1, n - 1)));
  if (!(scale > 0.0) || !std::isfinite(scale)) scale = std::max(1e-300, std::abs(mean));
  if (!(scale > 0.0)) scale = 1.0;
  const Eigen::VectorXd ys = (y.array() - mean) / scale;
  const Eigen::VectorXd noise_s = noise_variance / (scale * scale);

  std::vector<double> lower(inputs + 2);
  std::vector<double> upper(inputs + 2);
  for (std::size_t k = 0; k < inputs; ++k) {
    lower[k] = std::log(kMinLengthScale);
    upper[k] = std::log(kMaxLengthScale);
  }
  lower[inputs] = std::log(1e-4);
  upper[inputs] = std::log(1e2);
  lower[inputs + 1] = std::log(1e-10);
  upper[inputs + 1] = std::log(10.0);

  GaussianProcessHyperparameters best;
  double best_value = kMinusInfinity;
  for (double start_length : {0.15, 0.5, 2.0}) {
    std::vector<double> p(inputs + 2, std::log(start_length));
    p[inputs] = 0.0;
    p[inputs + 1] = std::log(1e-2);
    auto* function = new NegativeLogLikelihood(z, ys, noise_s, lower, upper);
    const ceres::GradientProblem problem(function);  // takes ownership
    ceres::GradientProblemSolver::Options options;
    options.line_search_direction_type = ceres::LBFGS;
    options.max_num_iterations = 200;
    options.logging_type = ceres::SILENT;
    ceres::GradientProblemSolver::Summary summary;
    ceres::Solve(options, problem, p.data(), &summary);
    // Inside the bounds (the penalty lets a point stray a little past them).
    for (std::size_t k = 0; k < p.size(); ++k) p[k] = std::clamp(p[k], lower[k], upper[k]);
    const NegativeLogLikelihood clamped(z, ys, noise_s, lower, upper);
    const GaussianProcessHyperparameters h = clamped.from_parameters(p.data());
    const double value = gaussian_process_log_likelihood(z, ys, noise_s, h);
    if (value > best_value) {
      best_value = value;
      best = h;
    }
  }
  DAMPRIG_CHECK(std::isfinite(best_value), "no Gaussian process fits the emulator's training data");
  best.signal_variance *= scale * scale;
  best.nugget_variance *= scale * scale;
  return GaussianProcess(std::move(z), std::move(y), std::move(noise_variance), best);
}

GaussianProcessPrediction GaussianProcess::predict(const Eigen::VectorXd& z) const {
  const Eigen::Index n = z_.rows();
  Eigen::VectorXd k(n);
  for (Eigen::Index i = 0; i < n; ++i) k(i) = matern52(z_.row(i).transpose(), z, hyperparameters_);
  GaussianProcessPrediction p;
  p.mean = beta_ + k.dot(alpha_);
  const Eigen::VectorXd v = llt_.matrixL().solve(k);
  const double mean_part = 1.0 - k_inv_one_.dot(k);
  p.variance = variance_scale() * std::max(0.0,
                                           hyperparameters_.signal_variance - v.squaredNorm() +
                                               mean_part * mean_part / one_k_inv_one_);
  return p;
}

Emulator Emulator::fit(const Eigen::MatrixXd& z,
                       const Eigen::MatrixXd& y,
                       const Eigen::MatrixXd& noise_variance,
                       int threads) {
  DAMPRIG_CHECK(y.rows() == z.rows() && noise_variance.rows() == z.rows() &&
                    noise_variance.cols() == y.cols(),
                "an emulator needs one row of outputs and noise per training point");
  std::vector<std::optional<GaussianProcess>> fitted(static_cast<std::size_t>(y.cols()));
  damprig::run_jobs(fitted.size(), threads, [&](std::size_t j) {
    const auto c = static_cast<Eigen::Index>(j);
    fitted[j] = GaussianProcess::fit(z, y.col(c), noise_variance.col(c));
  });
  Emulator e;
  for (auto& p : fitted) e.processes_.push_back(std::move(*p));
  const Eigen::Index m = y.cols();
  const Eigen::Index n = z.rows();
  e.error_correlation_ = Eigen::MatrixXd::Identity(m, m);
  if (n >= 3) {
    Eigen::MatrixXd errors(n, m);
    for (Eigen::Index j = 0; j < m; ++j)
      errors.col(j) = e.processes_[static_cast<std::size_t>(j)].standardised_leave_one_out_errors();
    const Eigen::MatrixXd centred = errors.rowwise() - errors.colwise().mean();
    const Eigen::MatrixXd cov = centred.transpose() * centred;
    const double shrink = static_cast<double>(n) / static_cast<double>(n + m);
    for (Eigen::Index a = 0; a < m; ++a) {
      for (Eigen::Index b = 0; b < m; ++b) {
        const double d = std::sqrt(cov(a, a) * cov(b, b));
        if (a != b && d > 0.0) e.error_correlation_(a, b) = shrink * cov(a, b) / d;
      }
    }
  }
  return e;
}

void Emulator::predict(const Eigen::VectorXd& z,
                       Eigen::VectorXd& mean,
                       Eigen::VectorXd& variance) const {
  const auto m = static_cast<Eigen::Index>(processes_.size());
  mean.resize(m);
  variance.resize(m);
  for (Eigen::Index j = 0; j < m; ++j) {
    const GaussianProcessPrediction p = processes_[static_cast<std::size_t>(j)].predict(z);
    mean(j) = p.mean;
    variance(j) = p.variance;
  }
}

}  // namespace damprig::dem_fit
