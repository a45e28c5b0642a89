// Dimensionless groups of particle-damper testing (Els 2009, eqs. 2.1-2.5).
//
//   Gamma   = A omega^2 / g0          peak vibration acceleration factor, omega = 2 pi f
//   Gamma_R = R (2 pi Omega)^2 / g0   centrifugal acceleration factor, Omega in rev/s
//   n_d     = h0 / d                  equivalent layers of balls
// with g0 = 9.81 m/s^2 as in the dissertation.
#pragma once

#include <span>
#include <vector>

namespace damprig::reduce {

inline constexpr double kStandardGravity = 9.81;  // g0 [m/s^2]

// Gamma for a displacement amplitude [m] at a frequency [Hz].
double peak_acceleration_factor(double amplitude_m, double frequency_hz);

// Gamma_R for a radius from the rotation axis [m] at a rotation speed [rev/s].
double centrifugal_acceleration_factor(double radius_m, double rotation_speed_rev_s);

// Equivalent layers n_d for a bed depth [m] and ball diameter [m].
double equivalent_layers(double bed_depth_m, double ball_diameter_m);

// Gamma along a decay from amplitude [m] and frequency [Hz] curves of equal length.
std::vector<double> peak_acceleration_factor(std::span<const double> amplitude_m,
                                             std::span<const double> frequency_hz);

}  // namespace damprig::reduce
