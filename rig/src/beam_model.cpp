#include "damprig/rig/beam_model.hpp"

#include <toml++/toml.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <string>

#include "damprig/core/config_keys.hpp"
#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"
#include "damprig/reduce/dimensionless_groups.hpp"

namespace damprig::rig {
namespace {

using damprig::detail::message;

// 24-point Gauss-Legendre rule on [0, 1] (nodes and weights computed once by Newton on P_n).
struct Quadrature {
  std::vector<double> x, w;
};

const Quadrature& quadrature() {
  static const Quadrature rule = [] {
    constexpr int n = 24;
    Quadrature q;
    for (int i = 1; i <= n; ++i) {
      double z = std::cos(std::numbers::pi * (i - 0.25) / (n + 0.5));
      double derivative = 0.0;
      for (int iteration = 0; iteration < 100; ++iteration) {
        double p0 = 1.0, p1 = z;
        for (int k = 2; k <= n; ++k) {
          const double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        derivative = n * (z * p1 - p0) / (z * z - 1.0);
        const double step = p1 / derivative;
        z -= step;
        if (std::abs(step) < 1e-15) break;
      }
      q.x.push_back(0.5 * (1.0 - z));
      q.w.push_back(1.0 / ((1.0 - z * z) * derivative * derivative));
    }
    return q;
  }();
  return rule;
}

// Basis phi_j = (x/L)^{j+1} for j = 1..n and its derivatives.
double phi(int j, double xi) { return std::pow(xi, j + 1); }
double dphi(int j, double xi, double length) { return (j + 1) * std::pow(xi, j) / length; }
double ddphi(int j, double xi, double length) {
  return (j + 1) * j * std::pow(xi, j - 1) / (length * length);
}

struct Matrices {
  Eigen::MatrixXd mass, bending, tension;  // K(Omega) = bending + Omega^2 tension
  Eigen::VectorXd gravity_load;  // generalised force of g0 along the vibration axis (per unit g0)
};

Matrices assemble(const BeamDescription& b) {
  const int n = b.ritz_terms;
  const double length = b.length_m, m = b.mass_per_length_kg_m, ei = b.bending_stiffness_n_m2;
  const double tip_force_per_omega2 =
      b.tip_mass_kg * (b.hub_radius_m + length + b.tip_mass_offset_m);
  Matrices out{Eigen::MatrixXd::Zero(n, n),
               Eigen::MatrixXd::Zero(n, n),
               Eigen::MatrixXd::Zero(n, n),
               Eigen::VectorXd::Zero(n)};
  const auto& q = quadrature();
  for (std::size_t p = 0; p < q.x.size(); ++p) {
    const double xi = q.x[p], x = xi * length, w = q.w[p] * length;
    const double tension = m * (b.hub_radius_m * (length - x) + 0.5 * (length * length - x * x)) +
                           tip_force_per_omega2;
    for (int i = 0; i < n; ++i) {
      out.gravity_load(i) += w * m * phi(i + 1, xi);
      for (int j = 0; j < n; ++j) {
        out.mass(i, j) += w * m * phi(i + 1, xi) * phi(j + 1, xi);
        out.bending(i, j) += w * ei * ddphi(i + 1, xi, length) * ddphi(j + 1, xi, length);
        out.tension(i, j) += w * tension * dphi(i + 1, xi, length) * dphi(j + 1, xi, length);
      }
    }
  }
  for (int i = 0; i < n; ++i) {
    const double pi_tip = phi(i + 1, 1.0) + b.tip_mass_offset_m * dphi(i + 1, 1.0, length);
    out.gravity_load(i) += b.tip_mass_kg * pi_tip;
    for (int j = 0; j < n; ++j) {
      const double pj_tip = phi(j + 1, 1.0) + b.tip_mass_offset_m * dphi(j + 1, 1.0, length);
      out.mass(i, j) += b.tip_mass_kg * pi_tip * pj_tip;
      out.tension(i, j) += tip_force_per_omega2 * b.tip_mass_offset_m * dphi(i + 1, 1.0, length) *
                           dphi(j + 1, 1.0, length);
    }
  }
  return out;
}

double shape_at(const Eigen::VectorXd& a, double xi) {
  double v = 0.0;
  for (int j = 0; j < a.size(); ++j) v += a(j) * phi(j + 1, xi);
  return v;
}

double curvature_at(const Eigen::VectorXd& a, double xi, double length) {
  double v = 0.0;
  for (int j = 0; j < a.size(); ++j) v += a(j) * ddphi(j + 1, xi, length);
  return v;
}

}  // namespace

bool BeamDescription::is_valid(std::string* why) const {
  const auto bad = [why](const std::string& text) {
    if (why != nullptr) *why = text;
    return false;
  };
  // Beyond 10 km the Ritz matrices' powers of the length leave the range of a double.
  if (!(length_m > 0.0 && length_m <= 1e4))
    return bad(message("length_m = ", length_m, " m must lie in (0, 10000] m"));
  if (!(hub_radius_m >= 0.0))
    return bad(message("hub_radius_m = ", hub_radius_m, " m must not be negative"));
  if (!(bending_stiffness_n_m2 > 0.0))
    return bad(
        message("bending_stiffness_n_m2 = ", bending_stiffness_n_m2, " N m^2 must be positive"));
  if (!(mass_per_length_kg_m > 0.0))
    return bad(message("mass_per_length_kg_m = ", mass_per_length_kg_m, " kg/m must be positive"));
  if (!(tip_mass_kg >= 0.0))
    return bad(message("tip_mass_kg = ", tip_mass_kg, " kg must not be negative"));
  if (!(tip_mass_offset_m >= 0.0))
    return bad(message("tip_mass_offset_m = ", tip_mass_offset_m, " m must not be negative"));
  if (!(gauge_position_m >= 0.0 && gauge_position_m < length_m)) {
    return bad(message("gauge_position_m = ",
                       gauge_position_m,
                       " m must lie on the beam (0 .. ",
                       length_m,
                       " m)"));
  }
  // The monomial basis grows ill-conditioned beyond ~9 terms (its mass matrix is Hilbert-like).
  if (ritz_terms < 2 || ritz_terms > 9)
    return bad(message("ritz_terms = ", ritz_terms, " must be in 2..9"));
  return true;
}

BeamModel::BeamModel(const BeamDescription& beam) : beam_(beam) {
  std::string why;
  DAMPRIG_CHECK(beam.is_valid(&why), why);
}

BeamState BeamModel::at(double rotation_speed_rev_s) const {
  const Matrices mats = assemble(beam_);
  const double omega_rad = 2.0 * std::numbers::pi * rotation_speed_rev_s;
  const Eigen::MatrixXd stiffness = mats.bending + omega_rad * omega_rad * mats.tension;
  // Solved as M a = mu K a, mu = 1 / omega^2, whose largest mu is the first mode: K (bending plus
  // centrifugal tension) is positive definite for every beam, while M is nearly singular when the
  // tip mass outweighs the beam by 1e5 or more (a light beam carrying the container), and K a =
  // lambda M a then gave 0.11 Hz for a 10 Hz beam and a NaN strain ratio.
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> solver(mats.mass, stiffness);
  if (solver.info() != Eigen::Success ||
      !(solver.eigenvalues()(solver.eigenvalues().size() - 1) > 0.0)) {
    throw Error(message("the beam's eigenproblem has no solution in double precision (length_m = ",
                        beam_.length_m,
                        " m, bending_stiffness_n_m2 = ",
                        beam_.bending_stiffness_n_m2,
                        " N m^2, mass_per_length_kg_m = ",
                        beam_.mass_per_length_kg_m,
                        " kg/m, tip_mass_kg = ",
                        beam_.tip_mass_kg,
                        " kg, at ",
                        rotation_speed_rev_s,
                        " rev/s): check the units"));
  }
  const Eigen::Index first = solver.eigenvalues().size() - 1;
  const double lambda = 1.0 / solver.eigenvalues()(first);
  Eigen::VectorXd mode = solver.eigenvectors().col(first);
  const double tip = shape_at(mode, 1.0);
  mode /= tip;  // unit tip displacement

  BeamState s;
  s.rotation_speed_rev_s = rotation_speed_rev_s;
  s.natural_frequency_hz = std::sqrt(lambda) / (2.0 * std::numbers::pi);
  s.modal_mass_kg = mode.dot(mats.mass * mode);
  s.modal_stiffness_n_m = mode.dot(stiffness * mode);

  // Static calibration shape: unit tip load at rest.
  Eigen::VectorXd tip_load(beam_.ritz_terms);
  for (int j = 0; j < beam_.ritz_terms; ++j) tip_load(j) = phi(j + 1, 1.0);
  const Eigen::VectorXd calibration_shape = mats.bending.ldlt().solve(tip_load);
  const double xi_g = beam_.gauge_position_m / beam_.length_m;
  const double ratio_mode = curvature_at(mode, xi_g, beam_.length_m) / shape_at(mode, 1.0);
  const double ratio_static =
      curvature_at(calibration_shape, xi_g, beam_.length_m) / shape_at(calibration_shape, 1.0);
  s.strain_to_tip_ratio = ratio_mode / ratio_static;

  // Gravity along the vibration axis, pointing to negative w.
  const Eigen::VectorXd sag = stiffness.ldlt().solve(-reduce::kStandardGravity * mats.gravity_load);
  s.static_tip_offset_m = shape_at(sag, 1.0);
  return s;
}

double BeamModel::southwell_coefficient(double max_rotation_speed_rev_s) const {
  DAMPRIG_CHECK(max_rotation_speed_rev_s > 0.0,
                "maximum rotation speed ",
                max_rotation_speed_rev_s,
                " rev/s");
  const double f0 = at(0.0).natural_frequency_hz;
  // Least squares through the origin of (f^2 - f0^2) against Omega^2.
  double numerator = 0.0, denominator = 0.0;
  for (int i = 1; i <= 20; ++i) {
    const double omega = max_rotation_speed_rev_s * i / 20.0;
    const double f = at(omega).natural_frequency_hz;
    numerator += (f * f - f0 * f0) * omega * omega;
    denominator += omega * omega * omega * omega;
  }
  return numerator / denominator;
}

BeamDescription read_beam_description(const std::filesystem::path& path) {
  require_config_file(path);
  toml::table table;
  try {
    table = toml::parse_file(path.string());
  } catch (const toml::parse_error& e) {
    if (!std::filesystem::exists(path)) throw Error(message(path.string(), ": no such file"));
    throw Error(message(path.string(), ":", e.source().begin.line, ": ", e.description()));
  }
  static constexpr std::string_view kKeys[] = {"length_m",
                                               "hub_radius_m",
                                               "bending_stiffness_n_m2",
                                               "mass_per_length_kg_m",
                                               "tip_mass_kg",
                                               "tip_mass_offset_m",
                                               "gauge_position_m"};
  refuse_unknown_keys(table, path.string(), "", kKeys);
  const auto number = [&](const char* key, bool required, double fallback) {
    const auto node = table[key];
    if (!node) {
      if (required) throw Error(message(path.string(), ": key '", key, "' is missing"));
      return fallback;
    }
    const auto value = node.value<double>();
    if (!value)
      throw Error(message(path.string(), ": key '", key, "' must be a number (SI units)"));
    return *value;
  };
  BeamDescription b;
  b.length_m = number("length_m", true, 0.0);
  b.hub_radius_m = number("hub_radius_m", true, 0.0);
  b.bending_stiffness_n_m2 = number("bending_stiffness_n_m2", true, 0.0);
  b.mass_per_length_kg_m = number("mass_per_length_kg_m", true, 0.0);
  b.tip_mass_kg = number("tip_mass_kg", true, 0.0);
  b.tip_mass_offset_m = number("tip_mass_offset_m", false, 0.0);
  b.gauge_position_m = number("gauge_position_m", true, 0.0);
  std::string why;
  if (!b.is_valid(&why)) throw Error(message(path.string(), ": ", why));
  return b;
}

void write_beam_description(const std::filesystem::path& path, const BeamDescription& b) {
  write_file_atomically(path, [&](std::ostream& out) {
    out << "# Beam description (all SI units), written by damprig synth\n";
    out << "length_m = " << format_number(b.length_m) << "\n";
    out << "hub_radius_m = " << format_number(b.hub_radius_m) << "\n";
    out << "bending_stiffness_n_m2 = " << format_number(b.bending_stiffness_n_m2) << "\n";
    out << "mass_per_length_kg_m = " << format_number(b.mass_per_length_kg_m) << "\n";
    out << "tip_mass_kg = " << format_number(b.tip_mass_kg) << "\n";
    out << "tip_mass_offset_m = " << format_number(b.tip_mass_offset_m) << "\n";
    out << "gauge_position_m = " << format_number(b.gauge_position_m) << "\n";
  });
}

}  // namespace damprig::rig
