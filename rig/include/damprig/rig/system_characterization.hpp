// Characterisation of the beam plus empty container from the reference runs of a campaign.
//
// The empty-container decays ("<container>-empty") are grouped by rotation speed (within 2 %); each
// group gives the median f_n(Omega) and zeta(Omega). The Southwell relation f^2 = f0^2 + S Omega^2
// (Hz, rev/s) is fitted by linear least squares (Eigen) with standard errors from the residual
// variance. The equivalent SDOF m_e(Omega) is the beam model's modal mass with the mode scaled to a
// unit tip displacement (the beam-model method, not added masses), and
//   k_e = m_e (2 pi f_n)^2,   c_e = 2 zeta m_e (2 pi f_n)
// use the measured f_n and zeta.
#pragma once

#include <filesystem>
#include <vector>

#include "damprig/rig/beam_model.hpp"
#include "damprig/rig/recording.hpp"
#include "damprig/rig/reduction.hpp"

namespace damprig::rig {

struct SystemPoint {
  double rotation_speed_rev_s = 0.0;
  double natural_frequency_hz = 0.0;
  double damping_ratio = 0.0;
  double equivalent_mass_kg = 0.0;
  double equivalent_stiffness_n_m = 0.0;
  double equivalent_damping_n_s_m = 0.0;
  std::size_t decays = 0;
};

struct SystemCharacterization {
  std::vector<SystemPoint> points;            // by increasing rotation speed
  double natural_frequency_at_rest_hz = 0.0;  // f0 from the Southwell fit
  double southwell_coefficient = 0.0;         // S
  double southwell_standard_error = 0.0;
  double model_southwell_coefficient = 0.0;  // the beam model's, over the same speeds
  std::string status = "ok";
};

SystemCharacterization characterize_system(const std::vector<RecordingReduction>& recordings,
                                           const BeamModel& beam);

void write_system(const std::filesystem::path& path,
                  const SystemCharacterization& system,
                  Metadata provenance);

// Reads SYSTEM.h5 back; throws damprig::Error naming the file and problem.
SystemCharacterization read_system(const std::filesystem::path& path);

}  // namespace damprig::rig
