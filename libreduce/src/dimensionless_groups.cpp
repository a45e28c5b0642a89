#include "damprig/reduce/dimensionless_groups.hpp"

#include <numbers>

#include "damprig/core/error.hpp"

namespace damprig::reduce {

double peak_acceleration_factor(double amplitude_m, double frequency_hz) {
  const double omega = 2.0 * std::numbers::pi * frequency_hz;
  return amplitude_m * omega * omega / kStandardGravity;
}

double centrifugal_acceleration_factor(double radius_m, double rotation_speed_rev_s) {
  const double omega = 2.0 * std::numbers::pi * rotation_speed_rev_s;
  return radius_m * omega * omega / kStandardGravity;
}

double equivalent_layers(double bed_depth_m, double ball_diameter_m) {
  DAMPRIG_CHECK(ball_diameter_m > 0.0, "ball diameter ", ball_diameter_m, " m must be positive");
  return bed_depth_m / ball_diameter_m;
}

std::vector<double> peak_acceleration_factor(std::span<const double> amplitude_m,
                                             std::span<const double> frequency_hz) {
  DAMPRIG_CHECK(amplitude_m.size() == frequency_hz.size(),
                "curves of ",
                amplitude_m.size(),
                " and ",
                frequency_hz.size(),
                " samples");
  std::vector<double> gamma(amplitude_m.size());
  for (std::size_t k = 0; k < gamma.size(); ++k) {
    gamma[k] = peak_acceleration_factor(amplitude_m[k], frequency_hz[k]);
  }
  return gamma;
}

}  // namespace damprig::reduce
