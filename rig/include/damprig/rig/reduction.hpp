// Reduction of rig recordings into decays with damping curves against Gamma and Gamma / Gamma_R.
//
// Per recording: the rotation speed from the tacho (or the mean of a 'speed' channel [rev/s]; 0 for
// a recording at rest without either), the
// beam model's strain-to-tip ratio at that speed, the strain turned into tip displacement
// y = K V / ratio (static gain K; offsets are fitted away; a 'tip_displacement' channel [m], as the
// DEM writes, is used as it is), segmentation into decays
// (segmentation.hpp), and per decay the free-decay analysis of libreduce with rotation orders 1..k
// removed, then per cycle Gamma = A omega_n^2 / g0 and Gamma / Gamma_R with
// Gamma_R = R (2 pi Omega)^2 / g0. One bad recording or decay never stops the others: each carries
// its status and reason.
#pragma once

#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "damprig/reduce/free_decay.hpp"
#include "damprig/rig/beam_model.hpp"
#include "damprig/rig/campaign.hpp"
#include "damprig/rig/recording.hpp"
#include "damprig/rig/strain_calibration.hpp"

namespace damprig::rig {

struct ReductionSettings {
  double gain_m_per_v =
      std::numeric_limits<double>::quiet_NaN();  // static calibration gain K [m/V]
  std::optional<BeamModel> beam;  // rotation correction and expected frequency; none: ratio 1
  int rotation_orders = 2;
  double noise_floor_factor = 3.0;
};

struct DecayCurvePoint {
  double time_s = 0.0;
  double amplitude_m = 0.0;
  double natural_frequency_hz = 0.0;
  double damping_ratio = 0.0;
  double gamma = 0.0;        // A omega^2 / g0
  double gamma_ratio = 0.0;  // Gamma / Gamma_R (infinite at rest)
  std::size_t cycle = 0;     // cycle of the decay after the release (0: the first full cycle)
  // Standard errors from the record's noise (reduce::DecayCycle); NaN where the cycle method
  // gives none.
  double natural_frequency_std_error_hz = std::numeric_limits<double>::quiet_NaN();
  double damping_ratio_std_error = std::numeric_limits<double>::quiet_NaN();
};

struct DecayResult {
  std::string recording;      // file name
  std::size_t index = 0;      // 1-based within the recording
  std::string configuration;  // e.g. "B-3mm"
  std::string container_id;
  double ball_diameter_m = 0.0;
  double radius_m = 0.0;
  bool accepted = true;  // false: rejected by segmentation or analysis (see reason)
  std::string reason;
  double rotation_speed_rev_s = 0.0;
  double gamma_r = 0.0;
  double strain_to_tip_ratio = 1.0;
  double release_gamma = 0.0;  // Gamma at the decay start (envelope peak at f_n)
  reduce::FreeDecayResult analysis;
  std::vector<DecayCurvePoint> curve;
  // The analysed segment as rotation-corrected tip displacement [m], from segment_start_s [s].
  std::vector<double> tip_displacement_m;
  double segment_start_s = 0.0;
  double sample_rate_hz = 0.0;
};

struct RecordingReduction {
  std::string recording;
  std::filesystem::path path;
  std::string sha256;
  std::string error;  // non-empty when the recording could not be reduced at all
  std::vector<DecayResult> decays;
};

// Configuration name from metadata: "<container_id>-<d in mm>mm" or "<container_id>-empty".
std::string configuration_name(const Recording& recording);
// Whether a configuration is a container without balls (its name ends in "-empty"): the reference
// runs of the system characterisation and of the damping zones.
bool is_empty_container(std::string_view configuration);

// Reduces one recording; a missing channel or a tacho without pulses throws damprig::Error.
RecordingReduction reduce_recording(const Recording& recording,
                                    const ReductionSettings& settings,
                                    const std::string& configuration = "");

// Reduces every recording of a campaign on `threads` threads (each recording on one thread; results
// in manifest order, independent of the thread count). Errors are caught per recording.
// `progress(done, total)` is called after each recording (from worker threads, serialised).
std::vector<RecordingReduction> reduce_campaign(
    const Campaign& campaign,
    const ReductionSettings& settings,
    int threads,
    const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace damprig::rig
