// Soft-sphere contact laws of the bundled DEM, set from observables (moduli, restitution,
// friction).
//
// Effective properties of a contact between bodies i and j (a wall has R = infinity, m = infinity):
//   1/E* = (1 - nu_i^2)/E_i + (1 - nu_j^2)/E_j,  1/G* = 2(2 - nu_i)(1 + nu_i)/E_i + 2(2 - nu_j)(1 +
//   nu_j)/E_j, R* = R_i R_j / (R_i + R_j),  m* = m_i m_j / (m_i + m_j),  beta = ln e / sqrt(ln^2 e
//   + pi^2).
// Hertz-Mindlin as LIGGGHTS defines it (src/normal_model_hertz.h, tangential_model_history.h):
//   F_n = k_n delta + gamma_n delta_dot,  k_n = 4/3 E* sqrt(R* delta),  S_n = 2 E* sqrt(R* delta),
//   gamma_n = -2 sqrt(5/6) beta sqrt(S_n m*);  k_t = S_t = 8 G* sqrt(R* delta),
//   gamma_t = -2 sqrt(5/6) beta sqrt(S_t m*); the tangential spring is incremental, kept per
//   contact and capped at mu F_n (Coulomb). Its restitution is independent of the impact speed (the
//   delta^{1/4} dashpot) and, in the tests, equal to e within 0.05 % for e = 0.5..0.95.
// Linear spring-dashpot: k_n from the linearised Hertz law at a reference impact speed V,
//   k_n = 16/15 sqrt(R*) E* (15 m* V^2 / (16 sqrt(R*) E*))^{1/5},  c_n = 2 |beta| sqrt(m* k_n),
//   which gives exactly e; k_t = 2/7 k_n (the common choice that matches the normal and tangential
//   periods of a solid sphere), c_t = 2 |beta| sqrt(m* k_t).
// Rolling resistance (optional, ContactProperties::rolling_friction = mu_r, rolling radius R*), on
// the relative rolling velocity w_r = (w_i - w_j) less its twist about the normal:
//   constant directional torque (LIGGGHTS `cdt`): M_r = -mu_r R* |F_n| w_r / |w_r|;
//   elastic-plastic spring (LIGGGHTS `epsd2`, no damping): incremental M_r -= k_r w_r dt with
//   k_r = 2.25 k_n mu_r^2 R*^2, capped at mu_r R* |F_n| (the torque of the `cdt` law). As in
//   LIGGGHTS the torque itself is the history, so when k_r falls with the overlap the stored
//   M^2 / 2 k_r grows without work: the bookkeeping shows it as negative rolling dissipation.
// Neither law clips the normal force at zero (as LIGGGHTS by default): the dashpot may pull briefly
// before separation, which is what makes the linear law's restitution exact.
#pragma once

#include <Eigen/Core>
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
// A ball's mass (a solid sphere) [kg].
double ball_mass_kg(double radius_m, const Material& material);

double effective_youngs_modulus(const Material& a, const Material& b);
double effective_shear_modulus(const Material& a, const Material& b);

// The coefficients of one contact at an overlap.
struct ContactCoefficients {
  double normal_stiffness = 0.0;      // k_n [N/m]: F_n = k_n delta + gamma_n delta_dot
  double normal_damping = 0.0;        // gamma_n [N s/m]
  double tangential_stiffness = 0.0;  // k_t [N/m]
  double tangential_damping = 0.0;    // gamma_t [N s/m]
};

// The memory of one contact between two steps: the incremental tangential spring, the rolling
// torque (the epsd2 law's history) and the stiffnesses they were stored with (for the energy
// bookkeeping). A default one is a contact that has just begun.
struct ContactHistory {
  Eigen::Vector3d tangential_spring_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d rolling_torque_nm = Eigen::Vector3d::Zero();
  double tangential_stiffness_n_m = 0.0;
  double rolling_stiffness_nm_rad = 0.0;
  double overlap_m = 0.0;  // 0: not in contact
};

// What a contact update needs to know about the two bodies at this step: the unit normal from the
// other body to body i, the overlap, i's contact-point velocity relative to the other body, the
// relative spin w_i - w_j, R* and m*, and the time step.
struct ContactKinematics {
  Eigen::Vector3d normal;
  double overlap_m;
  Eigen::Vector3d relative_velocity_m_s;
  Eigen::Vector3d relative_spin_rad_s;
  double effective_radius_m;
  double effective_mass_kg;
  double time_step_s;
};

// What a contact update gives: the force on body i (normal plus tangential), the tangential part
// alone (its lever arm makes the torques), the rolling torque on i, and the energy this step
// dissipated by each mechanism [J].
struct ContactResult {
  Eigen::Vector3d force_n;
  Eigen::Vector3d tangential_force_n;
  Eigen::Vector3d rolling_torque_nm;
  double normal_damping_j = 0.0;
  double tangential_damping_j = 0.0;
  double friction_j = 0.0;
  double rolling_j = 0.0;
};

// Up to kCapacity contacts of one law side by side, as structure of arrays: the kinematics in,
// the tangential history in and out, the results out. update_block() does for each contact what
// update() does, in the same operations and order (so the same bits), but across the block, which
// the compiler turns into vector instructions: one contact's update is a chain of three square
// roots and three divisions that the processor cannot overlap with the next contact's when they
// come one at a time. Without rolling resistance (blockable()); the rolling laws use update().
struct ContactBlock {
  // 32: B_3mm's 88 pair and 50 wall contacts a step fill 3 and 2 blocks, few enough for the
  // per-block costs to vanish and small enough to stay in cache; which contacts share a block
  // changes no number.
  static constexpr int kCapacity = 32;
  int size = 0;
  // ContactKinematics without the spin, per contact.
  double normal[3][kCapacity];
  double overlap_m[kCapacity];
  double velocity_m_s[3][kCapacity];
  double effective_radius_m[kCapacity];
  double effective_mass_kg[kCapacity];
  // ContactHistory's tangential spring and stiffness: the previous step's in, this step's out.
  double spring_m[3][kCapacity];
  double tangential_stiffness_n_m[kCapacity];
  // ContactResult (the rolling torque and its dissipation are zero).
  double force_n[3][kCapacity];
  double tangential_force_n[3][kCapacity];
  double normal_damping_j[kCapacity];
  double tangential_damping_j[kCapacity];
  double friction_j[kCapacity];
};

class ContactLaw {
 public:
  // reference_speed_m_s sets the linear law's stiffness (ignored by Hertz-Mindlin).
  ContactLaw(NormalModel model,
             double effective_youngs_pa,
             double effective_shear_pa,
             const ContactProperties& properties,
             double reference_speed_m_s = 1.0,
             RollingModel rolling = RollingModel::kNone);

  // One whole contact update for a step: normal spring and dashpot, the tangential spring kept in
  // the current tangent plane and capped at Coulomb's mu |F_n|, the rolling resistance; `history`
  // goes from the previous step's to this step's. Inline: it runs for every contact at every step.
  void update(const ContactKinematics& in, ContactHistory& history, ContactResult& out) const;
  // update() for every contact of a block at once (no rolling resistance: see blockable()).
  void update_block(ContactBlock& block, double time_step_s) const;
  // The same without the energy books: the forces and springs to the bit, the block's dissipation
  // (normal_damping_j, tangential_damping_j, friction_j) not computed.
  void update_block_without_books(ContactBlock& block, double time_step_s) const;
  // Whether update_block() applies: no rolling law, or one with zero rolling friction.
  bool blockable() const {
    return rolling_ == RollingModel::kNone || properties_.rolling_friction <= 0.0;
  }

  // Coefficients at overlap delta [m] for R* [m] and m* [kg] (inline: it runs for every contact).
  ContactCoefficients at(double overlap_m,
                         double effective_radius_m,
                         double effective_mass_kg) const {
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
      c.tangential_damping =
          2.0 * std::abs(beta_) * std::sqrt(effective_mass_kg * c.tangential_stiffness);
    }
    return c;
  }

  // Elastic energy stored at overlap delta: 8/15 E* sqrt(R*) delta^{5/2} (Hertz) or 1/2 k_n
  // delta^2.
  double normal_elastic_energy(double overlap_m,
                               double effective_radius_m,
                               double effective_mass_kg) const;

  // beta of the restitution coefficient.
  double beta() const { return beta_; }
  double friction() const { return properties_.friction; }
  double rolling_friction() const { return properties_.rolling_friction; }
  NormalModel model() const { return model_; }
  RollingModel rolling_model() const { return rolling_; }

  // Hertz contact duration of an elastic impact at speed v: 2.87 (m*^2 / (R* E*^2 v))^{1/5} [s].
  double hertz_contact_time_s(double effective_radius_m,
                              double effective_mass_kg,
                              double speed_m_s) const;

 private:
  double linear_stiffness(double effective_radius_m, double effective_mass_kg) const;
  template <bool kBooks>
  void update_block_of(ContactBlock& block, double time_step_s) const;

  NormalModel model_;
  double e_star_;
  double g_star_;
  ContactProperties properties_;
  double reference_speed_;
  RollingModel rolling_;
  double beta_;
  // Hertz-Mindlin: k_n, gamma_n, k_t, gamma_t per sqrt(R* delta) or sqrt(m* sqrt(R* delta)).
  double normal_stiffness_factor_ = 0.0, normal_damping_factor_ = 0.0;
  double tangential_stiffness_factor_ = 0.0, tangential_damping_factor_ = 0.0;
};

// Removes v's component along the unit normal n and restores its length (|v|^2 = length2): the
// history rotates with the contact. The normal turns little in a step, so the factor
// sqrt(L / (L - (v.n)^2)) is taken from its series 1 + x/2 + 3x^2/8 (x = (v.n)^2 / L < 1e-6, error
// below 1e-18): a square root and a division fewer per contact, which were a fifth of its time.
[[gnu::always_inline]] inline void keep_in_tangent_plane(Eigen::Vector3d& v,
                                                         double length2,
                                                         const Eigen::Vector3d& n) {
  const double along = v.dot(n);
  const double removed = along * along;
  v -= along * n;
  if (removed < 1e-6 * length2) {
    const double x = removed / length2;
    v *= 1.0 + x * (0.5 + 0.375 * x);
    return;
  }
  const double projected2 = v.squaredNorm();
  if (projected2 > 0.0) v *= std::sqrt(length2 / projected2);
}

// Inlined into both callers (ball-ball, ball-wall): GCC left it a call, and with it the branches on
// the model and rolling law that inlining folds.
[[gnu::always_inline]] inline void ContactLaw::update(const ContactKinematics& in,
                                                      ContactHistory& c,
                                                      ContactResult& out) const {
  const Eigen::Vector3d& n = in.normal;
  const double dt = in.time_step_s;
  // Spring energies at the end of the previous step, with their stiffness then.
  const double length2 = c.tangential_spring_m.squaredNorm();
  const double tangential_before = 0.5 * c.tangential_stiffness_n_m * length2;
  const ContactCoefficients k = at(in.overlap_m, in.effective_radius_m, in.effective_mass_kg);
  c.overlap_m = in.overlap_m;
  c.tangential_stiffness_n_m = k.tangential_stiffness;
  const double v_n =
      in.relative_velocity_m_s.dot(n);  // separation rate (negative while approaching)
  const double normal_force = k.normal_stiffness * in.overlap_m - k.normal_damping * v_n;
  const Eigen::Vector3d v_t = in.relative_velocity_m_s - v_n * n;
  // Keep the spring in the current tangent plane (rotate it, preserving its length), then extend
  // it.
  Eigen::Vector3d& spring = c.tangential_spring_m;
  if (length2 > 0.0) keep_in_tangent_plane(spring, length2, n);
  spring += v_t * dt;
  Eigen::Vector3d& tangential = out.tangential_force_n;
  tangential = -k.tangential_stiffness * spring - k.tangential_damping * v_t;
  const double limit = properties_.friction * std::abs(normal_force);
  const double tangential2 = tangential.squaredNorm();
  const bool sliding = tangential2 > limit * limit;
  if (sliding) {
    tangential *= limit / std::sqrt(tangential2);  // the spring follows the Coulomb force
    if (k.tangential_stiffness > 0.0) {
      spring = (-1.0 / k.tangential_stiffness) * (tangential + k.tangential_damping * v_t);
    } else {
      spring.setZero();
    }
  }
  // Dissipation: the normal dashpot's power; in the tangent plane, the work of the tangential force
  // on the relative motion that the spring did not store (dashpot while sticking, Coulomb sliding).
  out.normal_damping_j = k.normal_damping * v_n * v_n * dt;
  const double tangential_after = 0.5 * k.tangential_stiffness * spring.squaredNorm();
  const double lost = -tangential.dot(v_t) * dt - (tangential_after - tangential_before);
  out.tangential_damping_j = sliding ? 0.0 : lost;
  out.friction_j = sliding ? lost : 0.0;
  out.force_n = normal_force * n + tangential;

  Eigen::Vector3d& rolling = out.rolling_torque_nm;
  rolling.setZero();
  out.rolling_j = 0.0;
  const double mu_r = properties_.rolling_friction;
  if (rolling_ == RollingModel::kNone || mu_r <= 0.0) return;
  const Eigen::Vector3d w_r =
      in.relative_spin_rad_s - in.relative_spin_rad_s.dot(n) * n;  // no twist
  const double cap = mu_r * in.effective_radius_m * std::abs(normal_force);
  if (rolling_ == RollingModel::kConstantTorque) {
    const double speed = w_r.norm();
    if (speed > 0.0) rolling = -cap / speed * w_r;
    out.rolling_j = -rolling.dot(w_r) * dt;
    return;
  }
  // Elastic-plastic spring: rotate into the tangent plane, extend, cap; work not stored is lost.
  const double rolling_before =
      c.rolling_stiffness_nm_rad > 0.0
          ? 0.5 * c.rolling_torque_nm.squaredNorm() / c.rolling_stiffness_nm_rad
          : 0.0;
  const double k_r =
      2.25 * k.normal_stiffness * mu_r * mu_r * in.effective_radius_m * in.effective_radius_m;
  Eigen::Vector3d& torque = c.rolling_torque_nm;
  const double size2 = torque.squaredNorm();
  if (size2 > 0.0) keep_in_tangent_plane(torque, size2, n);
  torque -= k_r * dt * w_r;
  const double torque2 = torque.squaredNorm();
  if (torque2 > cap * cap) torque *= cap / std::sqrt(torque2);
  c.rolling_stiffness_nm_rad = k_r;
  rolling = torque;
  const double rolling_after = k_r > 0.0 ? 0.5 * torque.squaredNorm() / k_r : 0.0;
  out.rolling_j = -rolling.dot(w_r) * dt - (rolling_after - rolling_before);
}

// Rayleigh time step pi R sqrt(rho / G) / (0.1631 nu + 0.8766) of a sphere [s].
double rayleigh_time_step_s(double radius_m, const Material& material);

}  // namespace damprig::dem
