// Soft-sphere contact laws of the bundled DEM, set from observables (moduli, restitution, friction).
//
// Effective properties of a contact between bodies i and j (a wall has R = infinity, m = infinity):
//   1/E* = (1 - nu_i^2)/E_i + (1 - nu_j^2)/E_j,  1/G* = 2(2 - nu_i)(1 + nu_i)/E_i + 2(2 - nu_j)(1 + nu_j)/E_j,
//   R* = R_i R_j / (R_i + R_j),  m* = m_i m_j / (m_i + m_j),  beta = ln e / sqrt(ln^2 e + pi^2).
// Hertz-Mindlin as LIGGGHTS defines it (src/normal_model_hertz.h, tangential_model_history.h):
//   F_n = k_n delta + gamma_n delta_dot,  k_n = 4/3 E* sqrt(R* delta),  S_n = 2 E* sqrt(R* delta),
//   gamma_n = -2 sqrt(5/6) beta sqrt(S_n m*);  k_t = S_t = 8 G* sqrt(R* delta),
//   gamma_t = -2 sqrt(5/6) beta sqrt(S_t m*); the tangential spring is incremental, kept per contact
//   and capped at mu F_n (Coulomb). Its restitution is independent of the impact speed (the
//   delta^{1/4} dashpot) and, in the tests, equal to e within 0.05 % for e = 0.5..0.95.
// Linear spring-dashpot: k_n from the linearised Hertz law at a reference impact speed V,
//   k_n = 16/15 sqrt(R*) E* (15 m* V^2 / (16 sqrt(R*) E*))^{1/5},  c_n = 2 |beta| sqrt(m* k_n),
//   which gives exactly e; k_t = 2/7 k_n (the common choice that matches the normal and tangential
//   periods of a solid sphere), c_t = 2 |beta| sqrt(m* k_t).
// Rolling resistance (optional, ContactProperties::rolling_friction = mu_r, rolling radius R*), on the
// relative rolling velocity w_r = (w_i - w_j) less its twist about the normal:
//   constant directional torque (LIGGGHTS `cdt`): M_r = -mu_r R* |F_n| w_r / |w_r|;
//   elastic-plastic spring (LIGGGHTS `epsd2`, no damping): incremental M_r -= k_r w_r dt with
//   k_r = 2.25 k_n mu_r^2 R*^2, capped at mu_r R* |F_n| (the torque of the `cdt` law). As in
//   LIGGGHTS the torque itself is the history, so when k_r falls with the overlap the stored
//   M^2 / 2 k_r grows without work: the bookkeeping shows it as negative rolling dissipation.
// Neither law clips the normal force at zero (as LIGGGHTS by default): the dashpot may pull briefly
// before separation, which is what makes the linear law's restitution exact.
#pragma once

#include <cmath>

namespace damprig::dem {

struct Material {
  double youngs_modulus_pa = 200e9;  // E [Pa]
  double poisson_ratio = 0.3;        // nu [-]
  double density_kg_m3 = 7850.0;     // rho [kg/m^3]
};

enum class NormalModel {
  kHertzMindlin,
  kLinearSpringDashpot,
};

enum class RollingModel {
  kNone,
  kConstantTorque,  // cdt
  kElasticPlastic,  // epsd2
};

struct ContactProperties {
  double restitution = 0.8;       // e [-], 0 < e <= 1
  double friction = 0.3;          // mu [-]
  double rolling_friction = 0.0;  // mu_r [-] (dimensionless: the lever is mu_r R*)
};

// Effective moduli of two materials.
double effective_youngs_modulus(const Material& a, const Material& b);
double effective_shear_modulus(const Material& a, const Material& b);

// The coefficients of one contact at an overlap.
struct ContactCoefficients {
  double normal_stiffness = 0.0;       // k_n [N/m]: F_n = k_n delta + gamma_n delta_dot
  double normal_damping = 0.0;         // gamma_n [N s/m]
  double tangential_stiffness = 0.0;   // k_t [N/m]
  double tangential_damping = 0.0;     // gamma_t [N s/m]
};

class ContactLaw {
 public:
  // reference_speed_m_s sets the linear law's stiffness (ignored by Hertz-Mindlin).
  ContactLaw(NormalModel model,
             double effective_youngs_pa,
             double effective_shear_pa,
             const ContactProperties& properties,
             double reference_speed_m_s = 1.0);

  // Coefficients at overlap delta [m] for R* [m] and m* [kg] (inline: it runs for every contact).
  ContactCoefficients at(double overlap_m, double effective_radius_m, double effective_mass_kg) const {
    ContactCoefficients c;
    if (overlap_m <= 0.0) return c;
    if (model_ == NormalModel::kHertzMindlin) {
      const double root = std::sqrt(effective_radius_m * overlap_m);
      const double damping_root = std::sqrt(root * effective_mass_kg);
      c.normal_stiffness = normal_stiffness_factor_ * root;
      c.normal_damping = normal_damping_factor_ * damping_root;
      c.tangential_stiffness = tangential_stiffness_factor_ * root;
      c.tangential_damping = tangential_damping_factor_ * damping_root;
    } else {
      c.normal_stiffness = linear_stiffness(effective_radius_m, effective_mass_kg);
      c.normal_damping = 2.0 * std::abs(beta_) * std::sqrt(effective_mass_kg * c.normal_stiffness);
      c.tangential_stiffness = 2.0 / 7.0 * c.normal_stiffness;
      c.tangential_damping = 2.0 * std::abs(beta_) * std::sqrt(effective_mass_kg * c.tangential_stiffness);
    }
    return c;
  }

  // Elastic energy stored at overlap delta: 8/15 E* sqrt(R*) delta^{5/2} (Hertz) or 1/2 k_n delta^2.
  double normal_elastic_energy(double overlap_m, double effective_radius_m, double effective_mass_kg) const;

  // beta of the restitution coefficient.
  double beta() const { return beta_; }
  double friction() const { return properties_.friction; }
  double rolling_friction() const { return properties_.rolling_friction; }
  NormalModel model() const { return model_; }

  // Hertz contact duration of an elastic impact at speed v: 2.87 (m*^2 / (R* E*^2 v))^{1/5} [s].
  double hertz_contact_time_s(double effective_radius_m, double effective_mass_kg, double speed_m_s) const;

 private:
  double linear_stiffness(double effective_radius_m, double effective_mass_kg) const;

  NormalModel model_;
  double e_star_;
  double g_star_;
  ContactProperties properties_;
  double reference_speed_;
  double beta_;
  // Hertz-Mindlin: k_n, gamma_n, k_t, gamma_t per sqrt(R* delta) or sqrt(m* sqrt(R* delta)).
  double normal_stiffness_factor_ = 0.0, normal_damping_factor_ = 0.0;
  double tangential_stiffness_factor_ = 0.0, tangential_damping_factor_ = 0.0;
};

// Rayleigh time step pi R sqrt(rho / G) / (0.1631 nu + 0.8766) of a sphere [s].
double rayleigh_time_step_s(double radius_m, const Material& material);

}  // namespace damprig::dem
