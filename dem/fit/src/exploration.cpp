#include "exploration.hpp"

#include <algorithm>
#include <boost/random/sobol.hpp>
#include <cmath>
#include <limits>

namespace damprig::dem_fit::detail {

std::vector<Eigen::VectorXd> sobol_design(std::size_t dimensions, std::size_t count) {
  boost::random::sobol engine(dimensions);
  const double scale =
      1.0 / (static_cast<double>(engine.max()) - static_cast<double>(engine.min()) + 1.0);
  std::vector<Eigen::VectorXd> points;
  for (std::size_t i = 0; i < count; ++i) {
    Eigen::VectorXd z(static_cast<Eigen::Index>(dimensions));
    for (Eigen::Index k = 0; k < z.size(); ++k)
      z(k) = 0.01 + 0.98 * (static_cast<double>(engine() - engine.min()) * scale);
    points.push_back(std::move(z));
  }
  return points;
}

std::vector<double> sensitivity(const std::vector<Eigen::VectorXd>& z,
                                const std::vector<double>& cost) {
  std::vector<std::size_t> finite;
  for (std::size_t i = 0; i < cost.size(); ++i) {
    if (std::isfinite(cost[i])) finite.push_back(i);
  }
  const std::size_t n = z.empty() ? 0 : static_cast<std::size_t>(z.front().size());
  std::vector<double> out(n, std::numeric_limits<double>::quiet_NaN());
  if (finite.size() < 4) return out;
  Eigen::VectorXd y(static_cast<Eigen::Index>(finite.size()));
  for (std::size_t i = 0; i < finite.size(); ++i)
    y(static_cast<Eigen::Index>(i)) = std::log1p(cost[finite[i]]);
  const double total = (y.array() - y.mean()).square().sum();
  for (std::size_t k = 0; k < n; ++k) {
    Eigen::MatrixXd a(y.size(), 3);
    for (std::size_t i = 0; i < finite.size(); ++i) {
      const double x = z[finite[i]](static_cast<Eigen::Index>(k));
      a.row(static_cast<Eigen::Index>(i)) << 1.0, x, x * x;
    }
    const Eigen::VectorXd c = a.colPivHouseholderQr().solve(y);
    const double left = (y - a * c).squaredNorm();
    out[k] = total > 0.0 ? std::clamp(1.0 - left / total, 0.0, 1.0) : 0.0;
  }
  return out;
}

}  // namespace damprig::dem_fit::detail
