// The virtual rig: synthetic recordings of the rotating-beam particle-damper rig with known truth,
// for the sample campaign in data/ and for the tests (`damprig synth`).
//
// An SDOF tip oscillator whose natural frequency, strain-to-tip ratio and gravity sag at each
// rotation speed come from the beam model (beam_model.hpp). The particle damper adds two-zone,
// amplitude-dependent damping set by Gamma / Gamma_R (Els 2009):
//   zeta = zeta_s + zeta_low(Gamma_R) + (zeta_high - zeta_low(Gamma_R)) s(x),
//   s(x) = 1 / (1 + exp(-x)), x = ln((Gamma/Gamma_R) / tau) / width,
//   zeta_low(Gamma_R) = zeta_low0 / (1 + (Gamma_R / Gamma_R_lock)^2)   (balls pinned by the field),
// and in the high zone the particles decouple from the container, so the frequency rises by
// high_zone_frequency_shift s(x). A cam holds the tip at a displacement, releases it, and catches
// it again after decay_s; once- and twice-per-revolution lines, sensor noise, a bridge offset and
// one tacho pulse per revolution complete the recording. Integration is RK4 with 8 steps per
// sample; the noise generator is seeded, so the same parameters give the same file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "damprig/rig/beam_model.hpp"
#include "damprig/rig/recording.hpp"

namespace damprig::rig {

struct ParticleDamperConfiguration {
  std::string container_id = "B";
  double cavity_diameter_m = 0.012;
  double cavity_depth_m = 0.016;
  double ball_diameter_m = 0.003;  // 0: empty container (reference run)
  double fill_mass_kg = 0.010;
  double radius_m = 0.45;  // R, axis to the PD [m]
  // Two-zone damping law (see above).
  double structural_damping_ratio = 0.004;  // zeta_s, beam and empty container
  double low_zone_damping_ratio = 0.006;    // zeta_low0 added by the PD
  double high_zone_damping_ratio = 0.035;   // zeta_high added by the PD
  double transition_gamma_ratio = 1.0;      // tau: Gamma / Gamma_R at the transition
  double transition_width = 0.15;           // width in ln(Gamma / Gamma_R)
  double locking_gamma_r = 8.0;             // Gamma_R at which zeta_low has halved
  double high_zone_frequency_shift = 0.03;  // fractional frequency rise in the high zone
  bool empty() const { return ball_diameter_m <= 0.0; }
};

struct VirtualTest {
  double rotation_speed_rev_s = 0.0;
  double sample_rate_hz = 5000.0;
  double duration_s = 8.0;
  int releases = 2;
  double first_release_s = 0.6;
  double decay_s = 3.0;                      // cam catches the tip this long after a release
  double release_displacement_m = 8e-3;      // cam displacement from the static position
  double calibration_gain_m_per_v = 2.5e-3;  // true static gain K [m/V]
  double bridge_offset_v = 0.08;
  double strain_noise_v = 2e-4;
  double once_per_rev_m = 30e-6;
  double twice_per_rev_m = 12e-6;
  std::uint64_t seed = 1;
};

// One recording (channels "strain" [V], "tacho" [V] when rotating) with metadata and truth.
Recording synthesize_recording(const BeamDescription& beam,
                               const ParticleDamperConfiguration& pd,
                               const VirtualTest& test);

// The virtual rig's instruments on a given tip displacement (from the static position, sampled at
// test.sample_rate_hz; a DEM run's, for a campaign with a known contact law): the root gauge's
// bridge voltage through the beam's strain-to-tip ratio and gravity sag at the test's speed, the
// once- and twice-per-revolution lines, the calibration gain, the bridge offset and the noise, and
// the tacho when rotating. synthesize_recording uses it on its own oscillator. Returns the channels
// "strain" [V] and, when rotating, "tacho" [V].
std::vector<Channel> instrument_tip_displacement(const BeamDescription& beam,
                                                 const std::vector<double>& tip_m,
                                                 const VirtualTest& test);

// A static calibration at rest: displacements 0 -> max -> 0 in `steps` steps each way, with a small
// loading/unloading hysteresis. Returns (tip_displacement_m, bridge_voltage_v) rows in order.
std::vector<std::pair<double, double>> synthesize_static_calibration(double gain_m_per_v,
                                                                     double bridge_offset_v,
                                                                     double max_displacement_m,
                                                                     int steps,
                                                                     double hysteresis_v,
                                                                     double noise_v,
                                                                     std::uint64_t seed);

// The law above: total damping ratio and frequency factor at a Gamma/Gamma_R and Gamma_R.
double virtual_damping_ratio(const ParticleDamperConfiguration& pd,
                             double gamma_ratio,
                             double gamma_r);
double virtual_frequency_factor(const ParticleDamperConfiguration& pd, double gamma_ratio);

}  // namespace damprig::rig

namespace damprig::rig {

// The sample campaign shipped in data/campaign/: one beam, container B empty and with 2 mm and 4 mm
// steel balls, seven rotation speeds and a run at rest each, and a static calibration.
struct VirtualCampaign {
  BeamDescription beam;  // tip mass = the empty container
  struct Run {
    std::string file;  // recordings/<configuration>_<speed>.h5
    ParticleDamperConfiguration pd;
    VirtualTest test;
  };
  std::vector<Run> runs;
  double calibration_gain_m_per_v = 2.5e-3;
  double bridge_offset_v = 0.08;
};

VirtualCampaign sample_campaign(std::uint64_t seed);

// A static calibration (synthesize_static_calibration: 10 steps to 5 mm, 4 mV of hysteresis,
// 0.3 mV of noise) written as the CSV that `damprig calibrate static` reads.
void write_static_calibration_csv(const std::filesystem::path& path,
                                  double gain_m_per_v,
                                  double bridge_offset_v,
                                  std::uint64_t seed);

// The sample campaign written into `folder`: beam.toml, calibration.csv, the recordings and
// campaign.toml; `progress(done, total)` after each recording.
void write_sample_campaign(const std::filesystem::path& folder,
                           std::uint64_t seed,
                           const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace damprig::rig
