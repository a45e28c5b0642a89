// Private: the Ceres cost of the viscous decay fit, one residual block per run of samples.
//
// Parameter block: [sigma, omega_d, a, b, c, p_1, q_1, ..., p_L, q_L]. Residual r_k = model(t_k) -
// y_k.
#pragma once

#include <ceres/ceres.h>

#include <span>
#include <vector>

namespace damprig::reduce::detail {

class ViscousDecayCost final : public ceres::CostFunction {
 public:
  // Samples y[first .. first + count) of a record sampled with step dt [s]; line_basis holds, per
  // sample of the block, cos and sin of each line (2 L values per sample).
  ViscousDecayCost(std::span<const double> y,
                   std::size_t first,
                   std::size_t count,
                   double dt,
                   std::vector<double> line_basis,
                   int lines);

  bool Evaluate(double const* const* parameters,
                double* residuals,
                double** jacobians) const override;

 private:
  std::span<const double> y_;
  std::size_t first_;
  std::size_t count_;
  double dt_;
  std::vector<double> line_basis_;
  int lines_;
};

}  // namespace damprig::reduce::detail
