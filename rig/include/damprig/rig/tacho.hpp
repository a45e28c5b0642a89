// Rotation speed from a once-per-revolution tacho.
//
// Pulses are told from noise by their height: a channel that does not rise 20 noise standard
// deviations (median absolute second difference) above its 5th percentile is a rig at rest.
// Pulses are rising crossings of the mid level between the signal's 5th and 95th percentiles, with
// hysteresis (a quarter of the swing) and linear interpolation of the crossing time. A missing
// pulse shows as an interval near twice the median and counts as two revolutions; a doubled pulse
// shows as an interval below 0.7 of the median and is merged. The speed over a window is the number
// of revolutions between its first and last pulse over the time between them.
#pragma once

#include <span>
#include <string>
#include <vector>

namespace damprig::rig {

struct TachoPulses {
  std::vector<double> time_s;    // pulse times [s] after cleaning (doubled pulses merged)
  std::vector<int> revolutions;  // revolutions since the first pulse, missing pulses counted
  int missing = 0;               // pulses inferred as missing
  int doubled = 0;               // extra pulses merged
  bool standstill = false;       // no pulse above the noise: the rig is at rest (no times)
  double noise_v = 0.0;          // noise standard deviation of the channel [V]
};

// Pulses of a tacho channel sampled at fs. A channel whose swing is less than 20 noise standard
// deviations (or flat) holds no pulses: standstill. Throws damprig::Error naming `source` when it
// holds non-finite samples or one pulse only.
TachoPulses tacho_pulses(std::span<const double> tacho_v,
                         double sample_rate_hz,
                         const std::string& source);

// Mean speed [rev/s] between from_s and to_s (pulses inside the window, at least two); falls back
// to the whole record when the window holds fewer; 0 at standstill.
double rotation_speed_rev_s(const TachoPulses& pulses, double from_s, double to_s);

}  // namespace damprig::rig
