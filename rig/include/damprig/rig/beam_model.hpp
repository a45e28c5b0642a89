// Rotating Euler-Bernoulli cantilever with hub radius and tip mass: first flapwise mode, rotation
// correction of the strain-gauge tip displacement, and gravity sag (Rayleigh-Ritz).
//
// The beam is clamped at hub radius r_h, spins at Omega about an axis parallel to its vibration,
// and carries a tip mass M_t whose centre lies tip_mass_offset e beyond the tip. With w(x) = sum
// a_j (x/L)^{j+1}, j = 1..n (clamped: w(0) = w'(0) = 0):
//   mass         M_ij = int m phi_i phi_j dx + M_t P_i P_j,  P = phi(L) + e phi'(L)
//   stiffness    K_ij = int EI phi_i'' phi_j'' dx + Omega^2 [ int N(x) phi_i' phi_j' dx + F_t e
//   phi_i'(L) phi_j'(L) ]
// with the centrifugal tension N(x) = m (r_h (L - x) + (L^2 - x^2)/2) + F_t, F_t = M_t (r_h + L +
// e). Flapwise bending has no centrifugal softening term (that belongs to in-plane bending).
// Integrals by Gauss-Legendre quadrature, exact for these polynomials; K a = omega^2 M a by Eigen's
// generalised self-adjoint solver.
//
// Rotation correction: a root gauge reads curvature, w''(x_g). The static calibration relates it to
// the tip displacement in the shape of a tip load at rest; in vibration at Omega the shape is the
// first mode. strain_to_tip_ratio = [phi1''(x_g)/phi1(L)] / [w_s''(x_g)/w_s(L)], so the true tip
// amplitude is (calibrated displacement) / strain_to_tip_ratio.
//
// Validated against Wright et al. (1982) / Hodges & Rutkowski (1981) for the uniform rotating
// cantilever and the exact tip-mass frequency equation at rest (tests/rig/beam_model_test.cpp).
// Known limits: no rotary inertia of the tip mass, no shear (slender beam), first mode only.
#pragma once

#include <filesystem>
#include <string>

namespace damprig::rig {

struct BeamDescription {
  double length_m = 0.0;                // L [m]
  double hub_radius_m = 0.0;            // r_h [m], axis to clamp
  double bending_stiffness_n_m2 = 0.0;  // EI [N m^2]
  double mass_per_length_kg_m = 0.0;    // m [kg/m]
  double tip_mass_kg = 0.0;             // M_t [kg] (container, PD)
  double tip_mass_offset_m = 0.0;       // e [m], tip-mass centre beyond the tip
  double gauge_position_m = 0.0;        // x_g [m] from the clamp
  int ritz_terms = 8;                   // n

  // Checks every value; returns false and says why otherwise.
  bool is_valid(std::string* why) const;
};

struct BeamState {
  double rotation_speed_rev_s = 0.0;  // Omega [rev/s]
  double natural_frequency_hz = 0.0;  // first flapwise [Hz]
  double strain_to_tip_ratio = 1.0;   // rotation correction [-]
  double static_tip_offset_m =
      0.0;  // gravity sag of the tip, along the vibration axis (negative: down) [m]
  double modal_mass_kg = 0.0;        // m_e with the mode scaled to 1 at the tip [kg]
  double modal_stiffness_n_m = 0.0;  // k_e = m_e omega^2 [N/m]
};

class BeamModel {
 public:
  explicit BeamModel(const BeamDescription& beam);
  // The first flapwise mode and the static quantities at a rotation speed [rev/s].
  BeamState at(double rotation_speed_rev_s) const;
  // Southwell coefficient S of f^2 = f0^2 + S Omega^2 (f in Hz, Omega in rev/s), least squares over
  // 0..max_rotation_speed_rev_s.
  double southwell_coefficient(double max_rotation_speed_rev_s) const;
  const BeamDescription& description() const { return beam_; }

 private:
  BeamDescription beam_;
};

// Reads BEAM.toml (keys as in BeamDescription, all SI); throws damprig::Error naming the file and
// key.
BeamDescription read_beam_description(const std::filesystem::path& path);
// Writes BEAM.toml (atomically) so that read_beam_description gives `beam` back exactly.
void write_beam_description(const std::filesystem::path& path, const BeamDescription& beam);

}  // namespace damprig::rig
