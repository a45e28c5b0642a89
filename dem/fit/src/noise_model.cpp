#include "noise_model.hpp"

#include <boost/math/special_functions/digamma.hpp>
#include <boost/math/special_functions/trigamma.hpp>
#include <cmath>

#include "damprig/core/error.hpp"
#include "damprig/dem_fit/damping_curve.hpp"

namespace damprig::dem_fit::detail {
namespace {

// Below these a whitening sigma would be a division by (almost) zero: a bin whose points agree to
// machine precision says nothing about the noise.
constexpr double kDampingSigmaFloor = 1e-6;
constexpr double kFrequencySigmaFloor = 1e-6;

}  // namespace

NoiseModel::NoiseModel(const FitConfig& config, const std::vector<PreparedTarget>& targets)
    : damping_(config.residuals.damping_weight > 0.0),
      frequency_(config.residuals.frequency_weight > 0.0) {
  std::vector<double> measured;
  std::vector<double> variance;
  std::vector<double> weights;
  std::vector<double> releases;
  for (const PreparedTarget& t : targets) {
    offsets_.push_back(measured.size());
    targets_.push_back(&t);
    for (std::size_t b : t.used_bins) {
      if (damping_) {
        measured.push_back(t.measured.damping_ratio[b]);
        variance.push_back(t.damping_variance_factor * std::pow(t.measured.damping_scatter[b], 2) +
                           kDampingSigmaFloor * kDampingSigmaFloor);
        weights.push_back(config.residuals.damping_weight);
        releases.push_back(static_cast<double>(t.measured_decays));
      }
      if (frequency_) {
        measured.push_back(0.0);
        variance.push_back(t.frequency_variance_factor *
                               std::pow(t.measured.frequency_scatter[b], 2) +
                           kFrequencySigmaFloor * kFrequencySigmaFloor);
        weights.push_back(config.residuals.frequency_weight);
        releases.push_back(static_cast<double>(t.measured_decays));
      }
    }
    sizes_.push_back(measured.size() - offsets_.back());
  }
  const auto m = static_cast<Eigen::Index>(measured.size());
  measured_ = Eigen::Map<const Eigen::VectorXd>(measured.data(), m);
  measured_variance_ = Eigen::Map<const Eigen::VectorXd>(variance.data(), m);
  weights_ = Eigen::Map<const Eigen::VectorXd>(weights.data(), m);
  releases_ = Eigen::Map<const Eigen::VectorXd>(releases.data(), m);
  correlation_ = Eigen::MatrixXd::Identity(m, m);
  fallback_variance_ = Eigen::VectorXd::Zero(m);
}

Eigen::VectorXd NoiseModel::outputs(std::size_t t, const SimulatedDecay& run) const {
  const PreparedTarget& target = *targets_[t];
  const auto on = simulated_on_bins(
      run.amplitude_m, run.frequency_hz, run.damping_ratio, target.measured.edges_m);
  Eigen::VectorXd v(static_cast<Eigen::Index>(sizes_[t]));
  Eigen::Index i = 0;
  for (std::size_t b : target.used_bins) {
    if (damping_) v(i++) = on.damping_ratio[b];
    if (frequency_) v(i++) = on.frequency_hz[b] / target.measured.frequency_hz[b] - 1.0;
  }
  return v;
}

std::size_t NoiseModel::set_dem_scatter(const std::vector<Eigen::VectorXd>& z,
                                        const std::vector<std::vector<Eigen::VectorXd>>& groups,
                                        int threads) {
  DAMPRIG_CHECK(z.size() == groups.size(), "one point per group of runs");
  const auto m = measured_.size();
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(m, m);
  std::size_t dof = 0;
  std::vector<Eigen::VectorXd> inputs;
  std::vector<Eigen::VectorXd> variances;
  std::vector<double> degrees;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const auto& runs = groups[g];
    if (runs.size() < 2) continue;
    Eigen::VectorXd mean = Eigen::VectorXd::Zero(m);
    for (const auto& v : runs) mean += v;
    mean /= static_cast<double>(runs.size());
    Eigen::MatrixXd own = Eigen::MatrixXd::Zero(m, m);
    for (const auto& v : runs) own += (v - mean) * (v - mean).transpose();
    sum += own;
    dof += runs.size() - 1;
    inputs.push_back(z[g]);
    variances.push_back(own.diagonal() / static_cast<double>(runs.size() - 1));
    degrees.push_back(static_cast<double>(runs.size() - 1));
  }
  correlation_ = Eigen::MatrixXd::Identity(m, m);
  fallback_variance_ = Eigen::VectorXd::Zero(m);
  log_variance_.reset();
  if (dof == 0) return 0;
  const Eigen::MatrixXd pooled = sum / static_cast<double>(dof);
  fallback_variance_ = pooled.diagonal();
  for (std::size_t t = 0; t < offsets_.size(); ++t) {
    const auto o = static_cast<Eigen::Index>(offsets_[t]);
    const auto k = static_cast<Eigen::Index>(sizes_[t]);
    for (Eigen::Index i = o; i < o + k; ++i) {
      for (Eigen::Index j = o; j < o + k; ++j) {
        const double d = std::sqrt(pooled(i, i) * pooled(j, j));
        if (i != j && d > 0.0) correlation_(i, j) = pooled(i, j) / d;
      }
    }
  }
  // The variances' process wants a few points to say how the scatter changes.
  if (inputs.size() < 4) return dof;
  const auto points = static_cast<Eigen::Index>(inputs.size());
  Eigen::MatrixXd x(points, inputs.front().size());
  Eigen::MatrixXd y(points, m);
  Eigen::MatrixXd noise(points, m);
  for (Eigen::Index i = 0; i < points; ++i) {
    const auto g = static_cast<std::size_t>(i);
    x.row(i) = inputs[g].transpose();
    const double nu = degrees[g];
    const double bias = boost::math::digamma(0.5 * nu) + std::log(2.0 / nu);
    for (Eigen::Index j = 0; j < m; ++j) {
      // A sample variance of exactly zero (two seeds that agree to the bit) has no logarithm: it is
      // floored at a millionth of the pooled variance.
      const double floor = 1e-6 * fallback_variance_(j) + 1e-300;
      y(i, j) = std::log(std::max(variances[g](j), floor)) - bias;
      noise(i, j) = boost::math::trigamma(0.5 * nu);
    }
  }
  log_variance_ = Emulator::fit(x, y, noise, threads);
  return dof;
}

Eigen::VectorXd NoiseModel::dem_variance(const Eigen::VectorXd& z) const {
  if (!log_variance_) return fallback_variance_;
  Eigen::VectorXd mean;
  Eigen::VectorXd variance;
  log_variance_->predict(z, mean, variance);
  // The expected variance under the process: exp(mean + variance / 2).
  return (mean + 0.5 * variance).array().exp().matrix();
}

Eigen::MatrixXd NoiseModel::dem_covariance(const Eigen::VectorXd& z) const {
  const Eigen::VectorXd sd = dem_variance(z).cwiseSqrt();
  return sd.asDiagonal() * correlation_ * sd.asDiagonal();
}

Eigen::MatrixXd NoiseModel::measurement_covariance() const {
  Eigen::MatrixXd c = measured_variance_.asDiagonal();
  return c.cwiseQuotient(weights_ * weights_.transpose());
}

Eigen::MatrixXd NoiseModel::data_covariance(const Eigen::VectorXd& z, double scale) const {
  Eigen::MatrixXd c = dem_covariance(z);
  for (Eigen::Index i = 0; i < c.rows(); ++i) {
    for (Eigen::Index j = 0; j < c.cols(); ++j) c(i, j) /= std::sqrt(releases_(i) * releases_(j));
  }
  c.diagonal() += measured_variance_;
  c = c.cwiseQuotient(weights_ * weights_.transpose());
  return scale * c;
}

Eigen::MatrixXd NoiseModel::check_covariance(const Eigen::VectorXd& z, int seeds) const {
  DAMPRIG_CHECK(seeds >= 1, "a check runs at least one seed");
  return data_covariance(z) + (dem_covariance(z) / static_cast<double>(seeds))
                                  .cwiseQuotient(weights_ * weights_.transpose());
}

}  // namespace damprig::dem_fit::detail
