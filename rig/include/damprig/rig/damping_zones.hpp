// Damping zones of one PD configuration (method documented in docs/damping-zones.md).
//
// Every analysed cycle of every decay gives a point (Gamma/Gamma_R, zeta). The transition tau is
// the step in ln(Gamma/Gamma_R) that best splits the points into a high level common to all decays
// and a low level of each decay's own (the low zone's damping depends on Gamma_R, as the field pins
// the balls): least absolute deviations from those medians, scanned over a geometric grid; at least
// five points per side, high-zone points from two decays or more, the high level above the low one.
// Decays at rest (Gamma_R = 0) are left out. low_zone_damping_ratio is the median of all low
// points.
//   - The high zone occurs in a decay only if its release Gamma exceeds tau Gamma_R: it no longer
//     occurs beyond Gamma_R,high = Gamma_release / tau (median release Gamma of the configuration).
//   - The low zone stops working when the damping it adds over the reference (empty container or
//     structure) falls below half of its largest value (per decay: the median zeta of its cycles
//     well inside the low zone, Gamma/Gamma_R < tau/3): Gamma_R,low is that crossing, interpolated
//     in ln Gamma_R between the decays that bracket it (NaN without a reference or a crossing).
#pragma once

#include <string>
#include <vector>

#include "damprig/rig/reduction.hpp"

namespace damprig::rig {

struct DampingZones {
  std::string configuration;
  std::string status = "ok";  // "ok", or why no transition was found
  std::size_t points = 0;
  double transition_gamma_ratio = 0.0;   // tau [-]
  double low_zone_damping_ratio = 0.0;   // median zeta below tau
  double high_zone_damping_ratio = 0.0;  // median zeta above tau
  double release_gamma = 0.0;            // median Gamma at release
  double high_zone_limit_gamma_r = 0.0;  // Gamma_R,high
  double low_zone_limit_gamma_r = 0.0;   // Gamma_R,low (NaN when not found)
  double reference_damping_ratio = 0.0;  // zeta of the reference runs (NaN when none)
};

// Zones of the accepted decays of one configuration; `reference_damping_ratio` NaN when unknown.
DampingZones classify_damping_zones(const std::string& configuration,
                                    const std::vector<const DecayResult*>& decays,
                                    double reference_damping_ratio);

// Zones of every configuration with balls; the reference is the median zeta of the "-empty"
// decays of the campaign.
std::vector<DampingZones> classify_campaign(const std::vector<RecordingReduction>& recordings);

}  // namespace damprig::rig
