#include "damprig/dem/contact_law.hpp"

#include <cmath>
#include <numbers>

#include "damprig/core/error.hpp"

namespace damprig::dem {

double effective_youngs_modulus(const Material& a, const Material& b) {
  return 1.0 / ((1.0 - a.poisson_ratio * a.poisson_ratio) / a.youngs_modulus_pa +
                (1.0 - b.poisson_ratio * b.poisson_ratio) / b.youngs_modulus_pa);
}

double effective_shear_modulus(const Material& a, const Material& b) {
  return 1.0 / (2.0 * (2.0 - a.poisson_ratio) * (1.0 + a.poisson_ratio) / a.youngs_modulus_pa +
                2.0 * (2.0 - b.poisson_ratio) * (1.0 + b.poisson_ratio) / b.youngs_modulus_pa);
}

ContactLaw::ContactLaw(NormalModel model,
                       double effective_youngs_pa,
                       double effective_shear_pa,
                       const ContactProperties& properties,
                       double reference_speed_m_s,
                       RollingModel rolling)
    : model_(model),
      e_star_(effective_youngs_pa),
      g_star_(effective_shear_pa),
      properties_(properties),
      reference_speed_(reference_speed_m_s),
      rolling_(rolling) {
  DAMPRIG_CHECK(properties.restitution > 0.0 && properties.restitution <= 1.0, "restitution ", properties.restitution,
                " must lie in (0, 1]");
  DAMPRIG_CHECK(properties.friction >= 0.0, "friction ", properties.friction, " must not be negative");
  DAMPRIG_CHECK(e_star_ > 0.0 && g_star_ > 0.0, "effective moduli must be positive");
  const double log_e = std::log(properties.restitution);
  beta_ = log_e / std::sqrt(log_e * log_e + std::numbers::pi * std::numbers::pi);
  DAMPRIG_CHECK(properties.rolling_friction >= 0.0, "rolling friction ", properties.rolling_friction,
                " must not be negative");
  // S_n = 2 E* sqrt(R* delta), S_t = 8 G* sqrt(R* delta); gamma = -2 sqrt(5/6) beta sqrt(S m*).
  const double damping = -2.0 * std::sqrt(5.0 / 6.0) * beta_;
  normal_stiffness_factor_ = 4.0 / 3.0 * e_star_;
  normal_damping_factor_ = damping * std::sqrt(2.0 * e_star_);
  tangential_stiffness_factor_ = 8.0 * g_star_;
  tangential_damping_factor_ = damping * std::sqrt(8.0 * g_star_);
}

double ContactLaw::linear_stiffness(double r, double m) const {
  const double sqrt_r = std::sqrt(r);
  return 16.0 / 15.0 * sqrt_r * e_star_ *
         std::pow(15.0 * m * reference_speed_ * reference_speed_ / (16.0 * sqrt_r * e_star_), 0.2);
}

double ContactLaw::normal_elastic_energy(double overlap, double r, double m) const {
  if (overlap <= 0.0) return 0.0;
  if (model_ == NormalModel::kHertzMindlin) return 8.0 / 15.0 * e_star_ * std::sqrt(r) * std::pow(overlap, 2.5);
  return 0.5 * linear_stiffness(r, m) * overlap * overlap;
}

double ContactLaw::hertz_contact_time_s(double r, double m, double v) const {
  return 2.87 * std::pow(m * m / (r * e_star_ * e_star_ * v), 0.2);
}

double rayleigh_time_step_s(double radius_m, const Material& material) {
  const double shear = material.youngs_modulus_pa / (2.0 * (1.0 + material.poisson_ratio));
  return std::numbers::pi * radius_m * std::sqrt(material.density_kg_m3 / shear) /
         (0.1631 * material.poisson_ratio + 0.8766);
}

}  // namespace damprig::dem
