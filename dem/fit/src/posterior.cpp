#include "damprig/dem_fit/posterior.hpp"

#include <algorithm>
#include <boost/random/sobol.hpp>
#include <cmath>
#include <limits>
#include <numeric>

#include "damprig/core/error.hpp"

namespace damprig::dem_fit {
namespace {

constexpr double kNeglected = 14.0;  // ln of the density ratio below which a point is neglected
// A pass is repeated on the smaller box while that box is under this share of the last one along
// some axis.
constexpr double kZoom = 2.0 / 3.0;

// The points of one pass over the box: a grid of cell centres (n <= 2) or Sobol points.
Eigen::MatrixXd quadrature_points(const Eigen::VectorXd& lower,
                                  const Eigen::VectorXd& upper,
                                  const PosteriorSettings& s) {
  const auto n = lower.size();
  if (n <= 2) {
    const int g = s.grid_points_per_axis;
    const Eigen::Index count = n == 1 ? g : static_cast<Eigen::Index>(g) * g;
    Eigen::MatrixXd z(count, n);
    for (Eigen::Index i = 0; i < count; ++i) {
      Eigen::Index rest = i;
      for (Eigen::Index k = 0; k < n; ++k) {
        const double cell = static_cast<double>(rest % g);
        rest /= g;
        z(i, k) = lower(k) + (cell + 0.5) / g * (upper(k) - lower(k));
      }
    }
    return z;
  }
  boost::random::sobol engine(static_cast<unsigned>(n));
  const double scale =
      1.0 / (static_cast<double>(engine.max()) - static_cast<double>(engine.min()) + 1.0);
  Eigen::MatrixXd z(s.sobol_points, n);
  for (Eigen::Index i = 0; i < z.rows(); ++i) {
    for (Eigen::Index k = 0; k < n; ++k) {
      const double u = (static_cast<double>(engine() - engine.min()) + 0.5) * scale;
      z(i, k) = lower(k) + u * (upper(k) - lower(k));
    }
  }
  return z;
}

// The width of one cell of a pass along each axis.
double cell_width(double span, std::size_t n, const PosteriorSettings& s) {
  if (n <= 2) return span / s.grid_points_per_axis;
  return span / std::pow(static_cast<double>(s.sobol_points), 1.0 / static_cast<double>(n));
}

}  // namespace

WeightedPoints weighted_posterior(
    std::size_t dimensions,
    const LogDensity& log_density,
    const PosteriorSettings& settings,
    const std::function<void(const Eigen::MatrixXd&, Eigen::VectorXd&)>& evaluate_many) {
  DAMPRIG_CHECK(dimensions >= 1, "a posterior needs at least one dimension");
  const auto n = static_cast<Eigen::Index>(dimensions);
  Eigen::VectorXd lower = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd upper = Eigen::VectorXd::Ones(n);
  WeightedPoints out;
  for (int pass = 0;; ++pass) {
    const Eigen::MatrixXd z = quadrature_points(lower, upper, settings);
    Eigen::VectorXd ld(z.rows());
    if (evaluate_many) {
      evaluate_many(z, ld);
    } else {
      for (Eigen::Index i = 0; i < z.rows(); ++i) ld(i) = log_density(z.row(i).transpose());
    }
    double peak = -std::numeric_limits<double>::infinity();
    for (Eigen::Index i = 0; i < ld.size(); ++i) {
      if (std::isnan(ld(i)) || ld(i) == std::numeric_limits<double>::infinity()) {
        throw Error("the posterior density is not a number at a point of the box");
      }
      peak = std::max(peak, ld(i));
    }
    if (!std::isfinite(peak)) throw Error("the posterior density is zero over the whole box");
    out.z = z;
    out.log_density = ld;
    out.box_lower = lower;
    out.box_upper = upper;
    // The box of the points that matter, one cell wider on each side.
    Eigen::VectorXd lo = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity());
    Eigen::VectorXd hi = Eigen::VectorXd::Constant(n, -std::numeric_limits<double>::infinity());
    for (Eigen::Index i = 0; i < z.rows(); ++i) {
      if (ld(i) < peak - kNeglected) continue;
      lo = lo.cwiseMin(z.row(i).transpose());
      hi = hi.cwiseMax(z.row(i).transpose());
    }
    bool narrow = false;
    Eigen::VectorXd next_lower(n);
    Eigen::VectorXd next_upper(n);
    for (Eigen::Index k = 0; k < n; ++k) {
      const double cell = cell_width(upper(k) - lower(k), dimensions, settings);
      next_lower(k) = std::max(lower(k), lo(k) - cell);
      next_upper(k) = std::min(upper(k), hi(k) + cell);
      if (next_upper(k) - next_lower(k) < kZoom * (upper(k) - lower(k))) narrow = true;
    }
    if (!narrow || pass >= settings.max_refinements) break;
    lower = next_lower;
    upper = next_upper;
  }
  double peak = out.log_density.maxCoeff();
  out.weight = (out.log_density.array() - peak).exp();
  out.weight /= out.weight.sum();
  return out;
}

MarginalSummary marginal(const WeightedPoints& p, std::size_t k) {
  const auto c = static_cast<Eigen::Index>(k);
  std::vector<Eigen::Index> order(static_cast<std::size_t>(p.z.rows()));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  std::stable_sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
    return p.z(a, c) < p.z(b, c);
  });
  // Collapse equal values (a grid's columns) into one value with their summed weight.
  std::vector<double> value;
  std::vector<double> weight;
  for (Eigen::Index i : order) {
    if (!value.empty() && p.z(i, c) == value.back()) {
      weight.back() += p.weight(i);
    } else {
      value.push_back(p.z(i, c));
      weight.push_back(p.weight(i));
    }
  }
  MarginalSummary m;
  for (std::size_t i = 0; i < value.size(); ++i) m.mean += weight[i] * value[i];
  double var = 0.0;
  for (std::size_t i = 0; i < value.size(); ++i) var += weight[i] * std::pow(value[i] - m.mean, 2);
  m.standard_deviation = std::sqrt(var);
  // The cumulative weight at a value counts half its own weight (the midpoint rule's cell), so a
  // quantile interpolates between neighbouring cell centres.
  std::vector<double> cumulative(value.size());
  double sum = 0.0;
  for (std::size_t i = 0; i < value.size(); ++i) {
    cumulative[i] = sum + 0.5 * weight[i];
    sum += weight[i];
  }
  const auto quantile = [&](double q) {
    if (q <= cumulative.front()) return value.front();
    if (q >= cumulative.back()) return value.back();
    const auto it = std::lower_bound(cumulative.begin(), cumulative.end(), q);
    const std::size_t i = static_cast<std::size_t>(it - cumulative.begin());
    const double w = (q - cumulative[i - 1]) / (cumulative[i] - cumulative[i - 1]);
    return value[i - 1] + w * (value[i] - value[i - 1]);
  };
  m.q025 = quantile(0.025);
  m.q160 = quantile(0.16);
  m.q500 = quantile(0.5);
  m.q840 = quantile(0.84);
  m.q975 = quantile(0.975);
  return m;
}

Eigen::MatrixXd posterior_correlation(const WeightedPoints& p) {
  const Eigen::VectorXd mean = p.z.transpose() * p.weight;
  const Eigen::MatrixXd centred = p.z.rowwise() - mean.transpose();
  const Eigen::MatrixXd cov = centred.transpose() * p.weight.asDiagonal() * centred;
  Eigen::MatrixXd corr(cov.rows(), cov.cols());
  for (Eigen::Index a = 0; a < cov.rows(); ++a) {
    for (Eigen::Index b = 0; b < cov.cols(); ++b) {
      const double d = std::sqrt(cov(a, a) * cov(b, b));
      corr(a, b) = d > 0.0 ? cov(a, b) / d : (a == b ? 1.0 : 0.0);
    }
  }
  return corr;
}

Eigen::VectorXd posterior_mode(const WeightedPoints& p) {
  Eigen::Index best = 0;
  p.log_density.maxCoeff(&best);
  return p.z.row(best).transpose();
}

double highest_density_level(const WeightedPoints& p, double mass) {
  DAMPRIG_CHECK(mass > 0.0 && mass < 1.0, "a highest-density region holds a share in (0, 1)");
  std::vector<Eigen::Index> order(static_cast<std::size_t>(p.z.rows()));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  std::stable_sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
    return p.log_density(a) > p.log_density(b);
  });
  double sum = 0.0;
  for (Eigen::Index i : order) {
    sum += p.weight(i);
    if (sum >= mass) return p.log_density(i);
  }
  return p.log_density(order.back());
}

}  // namespace damprig::dem_fit
