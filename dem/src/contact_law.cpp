#include "damprig/dem/contact_law.hpp"

#include <cmath>
#include <numbers>

#include "damprig/core/error.hpp"
#include "simd_clones.hpp"

namespace damprig::dem {

double ball_mass_kg(double radius_m, const Material& material) {
  return material.density_kg_m3 * 4.0 / 3.0 * std::numbers::pi * std::pow(radius_m, 3);
}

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
  DAMPRIG_CHECK(properties.restitution > 0.0 && properties.restitution <= 1.0,
                "restitution ",
                properties.restitution,
                " must lie in (0, 1]");
  DAMPRIG_CHECK(
      properties.friction >= 0.0, "friction ", properties.friction, " must not be negative");
  DAMPRIG_CHECK(e_star_ > 0.0 && g_star_ > 0.0, "effective moduli must be positive");
  const double log_e = std::log(properties.restitution);
  beta_ = log_e / std::sqrt(log_e * log_e + std::numbers::pi * std::numbers::pi);
  DAMPRIG_CHECK(properties.rolling_friction >= 0.0,
                "rolling friction ",
                properties.rolling_friction,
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
  if (model_ == NormalModel::kHertzMindlin)
    return 8.0 / 15.0 * e_star_ * std::sqrt(r) * std::pow(overlap, 2.5);
  return 0.5 * linear_stiffness(r, m) * overlap * overlap;
}

double ContactLaw::hertz_contact_time_s(double r, double m, double v) const {
  return 2.87 * std::pow(m * m / (r * e_star_ * e_star_ * v), 0.2);
}

// Each line follows update() operation for operation (Eigen evaluates a 3-vector's dot product as
// (x + y) + z, scalar times vector per component); the branches become selects, and the divisions
// and roots of the branch not taken get a harmless operand. tests/dem/contact_law_test.cpp checks
// the bits.
template <bool kBooks>
[[gnu::always_inline]] inline void ContactLaw::update_block_of(ContactBlock& b, double dt) const {
  const int n = b.size;
  double kn[ContactBlock::kCapacity], gn[ContactBlock::kCapacity], kt[ContactBlock::kCapacity],
      gt[ContactBlock::kCapacity];
  if (model_ == NormalModel::kHertzMindlin) {
    const double kn_factor = normal_stiffness_factor_, gn_factor = normal_damping_factor_;
    const double kt_factor = tangential_stiffness_factor_, gt_factor = tangential_damping_factor_;
#pragma omp simd
    for (int c = 0; c < n; ++c) {
      // Without an overlap (a pair whose distance rounds to its reach) the root is 0 and the
      // coefficients are zero, as at() gives them (the damping ones -0 where e = 1 makes their
      // factor -0, against at()'s +0: the only difference, in the sign of a zero).
      const double product = b.effective_radius_m[c] * b.overlap_m[c];
      const double root = std::sqrt(product > 0.0 ? product : 0.0);
      const double damping_root = std::sqrt(root * b.effective_mass_kg[c]);
      kn[c] = kn_factor * root;
      gn[c] = gn_factor * damping_root;
      kt[c] = kt_factor * root;
      gt[c] = gt_factor * damping_root;
    }
  } else {
    for (int c = 0; c < n; ++c) {
      const ContactCoefficients k =
          at(b.overlap_m[c], b.effective_radius_m[c], b.effective_mass_kg[c]);
      kn[c] = k.normal_stiffness;
      gn[c] = k.normal_damping;
      kt[c] = k.tangential_stiffness;
      gt[c] = k.tangential_damping;
    }
  }
  // Three vector passes; between them the rare branches (a spring turned by more than the series
  // covers, a sliding contact) are done one contact at a time, so that the common case pays no
  // square root or division for them.
  constexpr int kCap = ContactBlock::kCapacity;
  double vt[3][kCap], projected[3][kCap], length2[kCap], factor[kCap], normal_force[kCap],
      tangential_before[kCap], limit[kCap], tangential2[kCap];
  double exact[kCap];  // 1 where the spring needs the exact rotation
  const double mu = properties_.friction;
  // How many contacts need each rare branch: a block with none skips its scalar pass (a count of
  // 0 and 1 is exact in any order, so that the reductions stay vector).
  double exacts = 0.0, slides = 0.0;
#pragma omp simd reduction(+ : exacts)
  for (int c = 0; c < n; ++c) {
    const double nx = b.normal[0][c], ny = b.normal[1][c], nz = b.normal[2][c];
    const double vx = b.velocity_m_s[0][c], vy = b.velocity_m_s[1][c], vz = b.velocity_m_s[2][c];
    const double sx = b.spring_m[0][c], sy = b.spring_m[1][c], sz = b.spring_m[2][c];
    const double l2 = sx * sx + sy * sy + sz * sz;
    length2[c] = l2;
    const double v_n = vx * nx + vy * ny + vz * nz;
    normal_force[c] = kn[c] * b.overlap_m[c] - gn[c] * v_n;
    if constexpr (kBooks) {
      tangential_before[c] = 0.5 * b.tangential_stiffness_n_m[c] * l2;
      b.normal_damping_j[c] = gn[c] * v_n * v_n * dt;
    }
    vt[0][c] = vx - v_n * nx;
    vt[1][c] = vy - v_n * ny;
    vt[2][c] = vz - v_n * nz;
    // keep_in_tangent_plane (only for a spring of some length): the projection here, the length
    // restored by `factor` in the next pass.
    const double along = sx * nx + sy * ny + sz * nz;
    const double removed = along * along;
    const double px = sx - along * nx, py = sy - along * ny, pz = sz - along * nz;
    const bool rotate = l2 > 0.0;
    const bool series = removed < 1e-6 * l2;
    const double x = removed / (rotate ? l2 : 1.0);
    const double series_factor = 1.0 + x * (0.5 + 0.375 * x);
    // (Into a copy: a select into the array it was read from becomes a conditional store, which
    // GCC 12 does not vectorise.)
    projected[0][c] = rotate ? px : sx;
    projected[1][c] = rotate ? py : sy;
    projected[2][c] = rotate ? pz : sz;
    factor[c] = (rotate & series) ? series_factor : 1.0;
    exact[c] = (rotate & !series) ? 1.0 : 0.0;
    exacts += exact[c];
  }
  for (int c = 0; c < n && exacts > 0.0; ++c) {
    if (exact[c] == 0.0) continue;
    const double projected2 = projected[0][c] * projected[0][c] +
                              projected[1][c] * projected[1][c] + projected[2][c] * projected[2][c];
    if (projected2 > 0.0) factor[c] = std::sqrt(length2[c] / projected2);
  }
#pragma omp simd reduction(+ : slides)
  for (int c = 0; c < n; ++c) {
    // (A factor of 1 leaves the spring's bits as they are.)
    const double sx = projected[0][c] * factor[c] + vt[0][c] * dt;
    const double sy = projected[1][c] * factor[c] + vt[1][c] * dt;
    const double sz = projected[2][c] * factor[c] + vt[2][c] * dt;
    b.spring_m[0][c] = sx;
    b.spring_m[1][c] = sy;
    b.spring_m[2][c] = sz;
    const double fx = -kt[c] * sx - gt[c] * vt[0][c];
    const double fy = -kt[c] * sy - gt[c] * vt[1][c];
    const double fz = -kt[c] * sz - gt[c] * vt[2][c];
    b.tangential_force_n[0][c] = fx;
    b.tangential_force_n[1][c] = fy;
    b.tangential_force_n[2][c] = fz;
    limit[c] = mu * std::abs(normal_force[c]);
    tangential2[c] = fx * fx + fy * fy + fz * fz;
    slides += tangential2[c] > limit[c] * limit[c] ? 1.0 : 0.0;
  }
  for (int c = 0; c < n && slides > 0.0; ++c) {
    if (!(tangential2[c] > limit[c] * limit[c])) continue;
    // Coulomb: the force capped, the spring set to follow it.
    const double cap = limit[c] / std::sqrt(tangential2[c]);
    for (int x = 0; x < 3; ++x) b.tangential_force_n[x][c] *= cap;
    const bool stiff = kt[c] > 0.0;
    const double compliance = stiff ? -1.0 / kt[c] : 0.0;  // one division, not one a component
    for (int x = 0; x < 3; ++x) {
      b.spring_m[x][c] = stiff ? compliance * (b.tangential_force_n[x][c] + gt[c] * vt[x][c]) : 0.0;
    }
  }
#pragma omp simd
  for (int c = 0; c < n; ++c) {
    const double fx = b.tangential_force_n[0][c], fy = b.tangential_force_n[1][c],
                 fz = b.tangential_force_n[2][c];
    if constexpr (kBooks) {
      const double sx = b.spring_m[0][c], sy = b.spring_m[1][c], sz = b.spring_m[2][c];
      const bool sliding = tangential2[c] > limit[c] * limit[c];
      // The work of the tangential force not stored by the spring: the dashpot's while sticking,
      // Coulomb friction's while sliding.
      const double tangential_after = 0.5 * kt[c] * (sx * sx + sy * sy + sz * sz);
      const double lost = -(fx * vt[0][c] + fy * vt[1][c] + fz * vt[2][c]) * dt -
                          (tangential_after - tangential_before[c]);
      b.tangential_damping_j[c] = sliding ? 0.0 : lost;
      b.friction_j[c] = sliding ? lost : 0.0;
    }
    b.tangential_stiffness_n_m[c] = kt[c];
    const double nx = b.normal[0][c], ny = b.normal[1][c], nz = b.normal[2][c];
    b.force_n[0][c] = normal_force[c] * nx + fx;
    b.force_n[1][c] = normal_force[c] * ny + fy;
    b.force_n[2][c] = normal_force[c] * nz + fz;
  }
}

DAMPRIG_SIMD_CLONES void ContactLaw::update_block(ContactBlock& b, double dt) const {
  update_block_of<true>(b, dt);
}

// The books take about 7 % of a B_3mm step (the contacts' and the balls' bookkeeping together); a
// calibration, which reads only the motion, runs without them.
DAMPRIG_SIMD_CLONES void ContactLaw::update_block_without_books(ContactBlock& b, double dt) const {
  update_block_of<false>(b, dt);
}

double rayleigh_time_step_s(double radius_m, const Material& material) {
  const double shear = material.youngs_modulus_pa / (2.0 * (1.0 + material.poisson_ratio));
  return std::numbers::pi * radius_m * std::sqrt(material.density_kg_m3 / shear) /
         (0.1631 * material.poisson_ratio + 0.8766);
}

}  // namespace damprig::dem
