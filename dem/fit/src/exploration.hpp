// Private to dem_fit: the fit's first design, a Sobol sequence (Boost.Random) over the unit cube
// kept 1 % inside its faces, and how much of the explored cost each parameter explains alone.
#pragma once

#include <Eigen/Dense>
#include <vector>

namespace damprig::dem_fit::detail {

// `count` points of the Sobol sequence in [0.01, 0.99]^n.
std::vector<Eigen::VectorXd> sobol_design(std::size_t dimensions, std::size_t count);

// Per coordinate, the share of the variance of ln(1 + cost) over the finite-cost points that a
// quadratic in that coordinate alone explains (NaN with fewer than four such points).
std::vector<double> sensitivity(const std::vector<Eigen::VectorXd>& z,
                                const std::vector<double>& cost);

}  // namespace damprig::dem_fit::detail
