// Rotation-synchronous lines: least-squares fit and removal of constant-amplitude sinusoids at
// known frequencies (orders 1..k of the rotation speed), together with a constant offset.
//
// Once-per-revolution forcing (imbalance, drive ripple, slip rings) puts stationary lines at n
// Omega beside the decaying mode. Their frequencies are known from the tacho, so their amplitudes
// and phases follow from a linear least-squares fit (Eigen, QR).
//
// Known limits: a decaying mode projects onto a line at a nearby frequency; the bias is small when
// the record spans many beat periods, |f_n - n Omega| T >> 1. The viscous decay fit
// (viscous_decay_fit.hpp) estimates the lines jointly with the decay and is preferred inside a
// decay.
#pragma once

#include <span>
#include <vector>

namespace damprig::reduce {

struct LineFit {
  std::vector<double> frequency_hz;  // line frequencies [Hz]
  std::vector<double> cosine;        // coefficient of cos(2 pi f t) [unit]
  std::vector<double> sine;          // coefficient of sin(2 pi f t) [unit]
  double offset = 0.0;               // constant [unit]
};

// Frequencies [Hz] of orders 1..orders of a rotation speed [rev/s] that lie below max_hz.
std::vector<double> rotation_orders_hz(double rotation_speed_rev_s, int orders, double max_hz);

// Fits offset + sum_j (c_j cos 2 pi f_j t + s_j sin 2 pi f_j t) to x sampled at t_k = k / fs.
LineFit fit_lines(std::span<const double> x,
                  double sample_rate_hz,
                  std::span<const double> frequency_hz);

// x minus the fitted lines (and the offset when remove_offset), on the same time base t_k = k / fs.
std::vector<double> subtract_lines(std::span<const double> x,
                                   double sample_rate_hz,
                                   const LineFit& lines,
                                   bool remove_offset);

}  // namespace damprig::reduce
