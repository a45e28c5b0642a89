#include "damprig/rig/beam_model.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace damprig::rig {
namespace {

constexpr double kPi = std::numbers::pi;

// A uniform beam with EI = m = L = 1, so that omega is already the non-dimensional frequency
// omega L^2 sqrt(m / EI) and Omega [rad/s] the rotation parameter lambda.
BeamDescription unit_beam() {
  BeamDescription b;
  b.length_m = 1.0;
  b.bending_stiffness_n_m2 = 1.0;
  b.mass_per_length_kg_m = 1.0;
  b.gauge_position_m = 0.0;
  b.ritz_terms = 8;
  return b;
}

double nondimensional_frequency(const BeamModel& model, double lambda) {
  return 2.0 * kPi * model.at(lambda / (2.0 * kPi)).natural_frequency_hz;
}

TEST(BeamModel, RotatingUniformCantileverMatchesPublishedFrequencies) {
  // First flapwise frequency against the rotation parameter, no hub radius (Wright, Smith, Thompson
  // & Worley 1982, J. Appl. Mech. 49:197; Hodges & Rutkowski 1981, AIAA J. 19:1459).
  const BeamModel model(unit_beam());
  const std::vector<std::pair<double, double>> published{{0, 3.5160},
                                                         {1, 3.6816},
                                                         {2, 4.1373},
                                                         {3, 4.7973},
                                                         {4, 5.5850},
                                                         {6, 7.3604},
                                                         {8, 9.2568},
                                                         {10, 11.2023},
                                                         {12, 13.1702}};
  for (const auto& [lambda, omega] : published) {
    // Tables give five significant figures; 10 Ritz polynomials converge well past that.
    EXPECT_NEAR(nondimensional_frequency(model, lambda), omega, 2e-4 * omega)
        << "lambda = " << lambda;
  }
}

// Root of 1 + cos b cosh b + mu b (cos b sinh b - sin b cosh b) = 0 (cantilever with tip mass ratio
// mu = M / (m L), no rotary inertia), by bisection on the first bracket.
double tip_mass_root(double mu) {
  const auto f = [mu](double b) {
    return 1.0 + std::cos(b) * std::cosh(b) +
           mu * b * (std::cos(b) * std::sinh(b) - std::sin(b) * std::cosh(b));
  };
  double lo = 0.1, hi = 1.8751;  // the root falls below the no-mass 1.8751 as mu grows
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(lo) * f(mid) <= 0.0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

TEST(BeamModel, TipMassAtRestMatchesTheExactFrequencyEquation) {
  for (double mu : {0.1, 0.5, 1.0, 3.0}) {
    BeamDescription b = unit_beam();
    b.tip_mass_kg = mu;
    const BeamModel model(b);
    const double beta = tip_mass_root(mu);
    EXPECT_NEAR(nondimensional_frequency(model, 0.0), beta * beta, 1e-4 * beta * beta)
        << "mu = " << mu;
  }
}

// The other end of the mass ratio: a tip mass on a nearly massless beam is the spring-mass
// oscillator of the cantilever's tip stiffness, omega^2 = 3 EI / (L^3 m_tip), and its mode is the
// static tip-load shape (strain-to-tip ratio 1). The beam's own mass adds (33/140) m L to the
// modal mass (Rayleigh). (The mass matrix is then nearly singular; the eigenproblem
// solved the other way round gave 0.11 Hz for this 10 Hz beam and a NaN ratio at m = 1e-6 kg/m.)
TEST(BeamModel, ATipMassOnANearlyMasslessBeamIsTheSpringMassOscillator) {
  BeamDescription b;
  b.length_m = 0.4;
  b.bending_stiffness_n_m2 = 3.5;
  b.tip_mass_kg = 0.04;
  b.gauge_position_m = 0.02;
  const double exact_hz = std::sqrt(3.0 * 3.5 / (std::pow(0.4, 3) * 0.04)) / (2.0 * kPi);
  for (double m : {1e-6, 1e-9, 1e-15, 1e-300}) {
    SCOPED_TRACE(m);
    b.mass_per_length_kg_m = m;
    const BeamState s = BeamModel(b).at(0.0);
    // Rayleigh's quotient on the static shape, exact to first order in the beam's mass.
    const double modal_mass = 0.04 + 33.0 / 140.0 * m * 0.4;
    EXPECT_NEAR(s.natural_frequency_hz, exact_hz * std::sqrt(0.04 / modal_mass), 1e-9 * exact_hz);
    EXPECT_NEAR(s.strain_to_tip_ratio, 1.0, 1e-6);
    EXPECT_NEAR(s.modal_mass_kg, modal_mass, 1e-9 * modal_mass);
  }
}

TEST(BeamModel, SouthwellCoefficientOfTheUniformBeamIsAbout1_19AndGrowsWithHubRadius) {
  // equations.md: S ~ 1.19 for a uniform cantilever with no hub radius and no tip mass.
  const BeamModel plain(unit_beam());
  EXPECT_NEAR(plain.southwell_coefficient(0.5), 1.19, 0.01);
  BeamDescription hub = unit_beam();
  hub.hub_radius_m = 1.0;
  EXPECT_GT(BeamModel(hub).southwell_coefficient(0.5), 1.19 + 0.5);
}

TEST(BeamModel, StrainRatioAtRestAndSagAreTheClassicalValues) {
  // Root curvature over tip displacement: beta1^2 / L^2 = 3.5160 in the first mode (mode normalised
  // with phi''(0) = 2 beta^2, phi(L) = 2), 3 / L^2 for a tip load; so the ratio at the root is
  // 3.5160 / 3. Gravity sag of a uniform cantilever: m g L^4 / (8 EI).
  const BeamState rest = BeamModel(unit_beam()).at(0.0);
  EXPECT_NEAR(rest.strain_to_tip_ratio, 3.5160 / 3.0, 2e-4);
  EXPECT_NEAR(rest.static_tip_offset_m, -9.81 / 8.0, 1e-6);
  // Centrifugal stiffening lowers the sag and brings the mode towards the loaded shape.
  EXPECT_GT(BeamModel(unit_beam()).at(1.0).static_tip_offset_m, rest.static_tip_offset_m);
}

TEST(BeamModel, ModalMassOfAUniformCantileverIsAQuarterOfItsMass) {
  // First mode normalised to a unit tip: m_e = 0.2500 m L (exact modal mass of the clamped-free
  // mode).
  const BeamState rest = BeamModel(unit_beam()).at(0.0);
  EXPECT_NEAR(rest.modal_mass_kg, 0.25, 1e-3);
}

TEST(BeamModel, InvalidDescriptionSaysWhy) {
  BeamDescription b = unit_beam();
  b.gauge_position_m = 2.0;
  std::string why;
  EXPECT_FALSE(b.is_valid(&why));
  EXPECT_NE(why.find("gauge_position_m"), std::string::npos);
}

}  // namespace
}  // namespace damprig::rig
