#include "search.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "damprig/core/error.hpp"
#include "damprig/core/parallel_jobs.hpp"

namespace damprig::dem_fit::detail {
namespace {

// The emulator's whitened residuals for Ceres (numeric central differences: the emulator's mean
// is smooth and cheap).
struct EmulatorResiduals {
  const EmulatedLikelihood* likelihood;
  std::size_t dimensions;
  bool operator()(double const* const* parameters, double* residuals) const {
    const Eigen::VectorXd r = likelihood->whitened_mean_residual(
        Eigen::Map<const Eigen::VectorXd>(parameters[0], static_cast<Eigen::Index>(dimensions)));
    std::copy(r.data(), r.data() + r.size(), residuals);
    return true;
  }
};

}  // namespace

std::vector<EvaluatedPoint> distinct_points(const std::vector<EvaluatedPoint>& points) {
  std::vector<EvaluatedPoint> distinct;
  for (const auto& p : points) {
    const auto same = std::find_if(distinct.begin(), distinct.end(), [&](const EvaluatedPoint& d) {
      return d.z.size() == p.z.size() && (d.z - p.z).cwiseAbs().maxCoeff() <= 1e-12;
    });
    if (same == distinct.end()) {
      distinct.push_back(p);
      continue;
    }
    for (const auto& run : p.per_seed) {
      const bool held = std::any_of(same->per_seed.begin(),
                                    same->per_seed.end(),
                                    [&](const Eigen::VectorXd& r) { return r == run; });
      if (!held) same->per_seed.push_back(run);
    }
    if (p.ok) {
      same->ok = true;
    } else if (!same->ok) {
      same->error = p.error;
    }
    if (!same->per_seed.empty()) {
      Eigen::VectorXd mean = Eigen::VectorXd::Zero(same->per_seed.front().size());
      for (const auto& r : same->per_seed) mean += r;
      same->mean = mean / static_cast<double>(same->per_seed.size());
    }
  }
  return distinct;
}

Emulator fit_emulator(const std::vector<EvaluatedPoint>& points,
                      const NoiseModel& noise,
                      int threads) {
  std::vector<const EvaluatedPoint*> ok;
  for (const auto& p : points) {
    if (p.ok) ok.push_back(&p);
  }
  DAMPRIG_CHECK(ok.size() >= 2, "an emulator needs two points that ran");
  const auto n = ok.front()->z.size();
  const auto m = static_cast<Eigen::Index>(noise.size());
  Eigen::MatrixXd z(static_cast<Eigen::Index>(ok.size()), n);
  Eigen::MatrixXd y(z.rows(), m);
  Eigen::MatrixXd variance(z.rows(), m);
  for (std::size_t i = 0; i < ok.size(); ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    z.row(r) = ok[i]->z.transpose();
    y.row(r) = ok[i]->mean.transpose();
    variance.row(r) =
        (noise.dem_variance(ok[i]->z) / static_cast<double>(ok[i]->per_seed.size())).transpose();
  }
  return Emulator::fit(z, y, variance, threads);
}

EmulatedLikelihood::EmulatedLikelihood(const Emulator& emulator,
                                       const NoiseModel& noise,
                                       double scale)
    : emulator_(emulator), noise_(noise), scale_(scale) {}

double EmulatedLikelihood::log_density(const Eigen::VectorXd& z) const {
  Eigen::VectorXd mean;
  Eigen::VectorXd variance;
  emulator_.predict(z, mean, variance);
  const Eigen::VectorXd& w = noise_.weights();
  Eigen::MatrixXd c = noise_.data_covariance(z, scale_);
  // The emulator's covariance across outputs: its variances with the correlation of its errors.
  const Eigen::VectorXd sd = variance.cwiseSqrt().cwiseQuotient(w);
  c += sd.asDiagonal() * emulator_.error_correlation() * sd.asDiagonal();
  const Eigen::LLT<Eigen::MatrixXd> llt(c);
  if (llt.info() != Eigen::Success) return -std::numeric_limits<double>::infinity();
  const Eigen::VectorXd r = llt.matrixL().solve(mean - noise_.measured());
  double log_det = 0.0;
  const Eigen::MatrixXd l = llt.matrixL();
  for (Eigen::Index i = 0; i < l.rows(); ++i) log_det += 2.0 * std::log(l(i, i));
  return -0.5 * r.squaredNorm() - 0.5 * log_det;
}

double EmulatedLikelihood::emulator_share(const Eigen::VectorXd& z) const {
  Eigen::VectorXd mean;
  Eigen::VectorXd variance;
  emulator_.predict(z, mean, variance);
  const Eigen::VectorXd& w = noise_.weights();
  return (variance.cwiseQuotient(w.cwiseProduct(w))
              .cwiseQuotient(noise_.data_covariance(z, scale_).diagonal()))
      .mean();
}

Eigen::VectorXd EmulatedLikelihood::whitened_mean_residual(const Eigen::VectorXd& z) const {
  Eigen::VectorXd mean;
  Eigen::VectorXd variance;
  emulator_.predict(z, mean, variance);
  const Eigen::LLT<Eigen::MatrixXd> llt(noise_.data_covariance(z, scale_));
  return llt.matrixL().solve(mean - noise_.measured());
}

WeightedPoints emulated_posterior(const EmulatedLikelihood& likelihood,
                                  std::size_t dimensions,
                                  int threads,
                                  double temperature) {
  const auto many = [&](const Eigen::MatrixXd& z, Eigen::VectorXd& out) {
    out.resize(z.rows());
    constexpr Eigen::Index kChunk = 256;
    const auto chunks = static_cast<std::size_t>((z.rows() + kChunk - 1) / kChunk);
    damprig::run_jobs(chunks, threads, [&](std::size_t c) {
      const Eigen::Index begin = static_cast<Eigen::Index>(c) * kChunk;
      const Eigen::Index end = std::min(z.rows(), begin + kChunk);
      for (Eigen::Index i = begin; i < end; ++i)
        out(i) = likelihood.log_density(z.row(i).transpose()) / temperature;
    });
  };
  return weighted_posterior(
      dimensions,
      [&](const Eigen::VectorXd& z) { return likelihood.log_density(z) / temperature; },
      {},
      many);
}

double posterior_emulator_share(const EmulatedLikelihood& likelihood, const WeightedPoints& p) {
  // The points carrying the posterior's mass: the largest weights up to 99 % of it (cheaper than
  // every point, and the rest adds less than 1 % of the average).
  std::vector<Eigen::Index> order(static_cast<std::size_t>(p.weight.size()));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  std::stable_sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
    return p.weight(a) > p.weight(b);
  });
  double mass = 0.0;
  double share = 0.0;
  for (Eigen::Index i : order) {
    share += p.weight(i) * likelihood.emulator_share(p.z.row(i).transpose());
    mass += p.weight(i);
    if (mass >= 0.99) break;
  }
  return share / mass;
}

std::vector<Eigen::VectorXd> next_points(const WeightedPoints& posterior,
                                         const EmulatedLikelihood& likelihood,
                                         const Emulator& emulator,
                                         const std::vector<Eigen::VectorXd>& design,
                                         std::size_t count) {
  const auto n = posterior.z.cols();
  // The median length scale of each input over the outputs: the neighbourhood a pick shades.
  Eigen::VectorXd length(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    std::vector<double> l;
    for (std::size_t j = 0; j < emulator.outputs(); ++j)
      l.push_back(emulator.process(j).hyperparameters().length_scales[static_cast<std::size_t>(k)]);
    std::nth_element(l.begin(), l.begin() + static_cast<std::ptrdiff_t>(l.size() / 2), l.end());
    // Never wider than a tenth of the posterior's box: a long length scale must not shade it all.
    const double box = posterior.box_upper(k) - posterior.box_lower(k);
    length(k) = std::min(l[l.size() / 2], 0.1 * std::max(box, 1e-6));
  }
  // Candidates: the points carrying 99.9 % of the weight, and at least `count` of them, none at a
  // point the design holds (the posterior's points lie on the same grid round after round).
  std::vector<Eigen::Index> order(static_cast<std::size_t>(posterior.weight.size()));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  std::stable_sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
    return posterior.weight(a) > posterior.weight(b);
  });
  const auto in_design = [&](Eigen::Index i) {
    return std::any_of(design.begin(), design.end(), [&](const Eigen::VectorXd& d) {
      return (posterior.z.row(i).transpose() - d).cwiseAbs().maxCoeff() <= 1e-12;
    });
  };
  std::vector<Eigen::Index> candidates;
  double mass = 0.0;
  for (Eigen::Index i : order) {
    if (in_design(i)) continue;
    candidates.push_back(i);
    mass += posterior.weight(i);
    if (mass >= 0.999 && candidates.size() >= count) break;
  }
  std::vector<double> variance_score(candidates.size());
  std::vector<double> weight_score(candidates.size());
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    const Eigen::Index i = candidates[c];
    weight_score[c] = posterior.weight(i);
    variance_score[c] =
        posterior.weight(i) * likelihood.emulator_share(posterior.z.row(i).transpose());
  }
  std::vector<Eigen::VectorXd> picked;
  const auto shade = [&](const Eigen::VectorXd& at) {
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      const Eigen::VectorXd d =
          (posterior.z.row(candidates[c]).transpose() - at).cwiseQuotient(length);
      const double keep = 1.0 - std::exp(-0.5 * d.squaredNorm());
      variance_score[c] *= keep;
      weight_score[c] *= keep;
    }
  };
  for (const Eigen::VectorXd& at : design) shade(at);
  for (std::size_t k = 0; k < std::min(count, candidates.size()); ++k) {
    std::vector<double>& score = k % 2 == 0 ? variance_score : weight_score;
    const auto best =
        static_cast<std::size_t>(std::max_element(score.begin(), score.end()) - score.begin());
    picked.push_back(posterior.z.row(candidates[best]).transpose());
    shade(picked.back());
    // Shading leaves a picked point at zero, as it may leave others: it is never picked twice.
    variance_score[best] = weight_score[best] = -1.0;
  }
  return picked;
}

Eigen::VectorXd best_fit_point(const EmulatedLikelihood& likelihood, const Eigen::VectorXd& start) {
  const auto n = static_cast<std::size_t>(start.size());
  const auto m = static_cast<int>(likelihood.whitened_mean_residual(start).size());
  Eigen::VectorXd z = start;
  ceres::Problem problem;
  auto* cost = new ceres::DynamicNumericDiffCostFunction<EmulatorResiduals, ceres::CENTRAL>(
      new EmulatorResiduals{&likelihood, n});
  cost->AddParameterBlock(static_cast<int>(n));
  cost->SetNumResiduals(m);
  problem.AddResidualBlock(cost, nullptr, z.data());
  for (std::size_t k = 0; k < n; ++k) {
    problem.SetParameterLowerBound(z.data(), static_cast<int>(k), 0.0);
    problem.SetParameterUpperBound(z.data(), static_cast<int>(k), 1.0);
  }
  ceres::Solver::Options options;
  options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 100;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  // A solver that went nowhere useful leaves the start, which is the posterior's mode.
  if (!(summary.final_cost <= summary.initial_cost)) return start;
  return z;
}

}  // namespace damprig::dem_fit::detail
