// How the container (all walls together) moves along the vibration axis: a closed set of laws,
// each with its own time origin.
//   HeldMotion:     the walls stay where they are put (y and y' set from outside: fixed, or the cam
//                   holding and ramping the tip);
//   HarmonicMotion: y = A sin 2 pi f (t - t0), its phase 0 at its own start t0 (the release), not
//   at
//                   the start of the run;
//   SdofMotion:     the equivalent beam, m_e y'' + c_e y' + k_e y = F_walls . axis, driven by the
//                   balls' forces on the walls.
// ContainerSetup (simulation.hpp) is the description a caller fills in; motion_law() turns it into
// one of these.
#pragma once

#include <cmath>
#include <numbers>
#include <variant>

namespace damprig::dem {

struct ContainerSetup;

struct HeldMotion {};

struct HarmonicMotion {
  double amplitude_m = 0.0;
  double frequency_hz = 0.0;
  double start_time_s = 0.0;  // t0: phase 0
  double displacement_m(double t) const {
    return amplitude_m * std::sin(omega() * (t - start_time_s));
  }
  double velocity_m_s(double t) const {
    return amplitude_m * omega() * std::cos(omega() * (t - start_time_s));
  }
  double omega() const { return 2.0 * std::numbers::pi * frequency_hz; }
};

struct SdofMotion {
  double mass_kg = 0.0;
  double stiffness_n_m = 0.0;
  double damping_n_s_m = 0.0;
  // y'' under the walls' force along the axis [N] at displacement y [m] and velocity y' [m/s].
  double acceleration_m_s2(double wall_force_n, double y, double y_dot) const {
    return (wall_force_n - damping_n_s_m * y_dot - stiffness_n_m * y) / mass_kg;
  }
  // The beam's own velocity-Verlet halves, beside the balls' in a step: a half-kick under the
  // walls' force and a drift before the balls' forces are evaluated...
  void initial_integrate(double dt, double wall_force_n, double& y, double& y_dot) const {
    y_dot += 0.5 * dt * acceleration_m_s2(wall_force_n, y, y_dot);
    y += dt * y_dot;
  }
  // ...and the second half-kick under the new walls' force after it. Returns what the damper
  // dissipated over the step [J], c y'^2 dt at the mid-step velocity.
  double final_integrate(double dt, double wall_force_n, double y, double& y_dot) const {
    const double half = y_dot;
    y_dot += 0.5 * dt * acceleration_m_s2(wall_force_n, y, y_dot);
    return damping_n_s_m * half * half * dt;
  }
};

using ContainerMotionLaw = std::variant<HeldMotion, HarmonicMotion, SdofMotion>;

ContainerMotionLaw motion_law(const ContainerSetup& setup);

}  // namespace damprig::dem
