#include "damprig/rig/reduction.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"
#include "damprig/core/parallel_jobs.hpp"
#include "damprig/reduce/dimensionless_groups.hpp"
#include "damprig/rig/segmentation.hpp"
#include "damprig/rig/tacho.hpp"

namespace damprig::rig {
namespace {

// 12 000 rpm: beyond the rotors of beam rigs (fan and turbine blade rigs run below 200 rev/s).
constexpr double kMaxRotationSpeedRevS = 200.0;
// Samples a period of the beam's first mode that a recording needs at least (its band reaches 1.5
// f, below 0.45 of the sample rate).
constexpr double kSamplesPerPeriodAtLeast = 4.0;
// Plausibility limits of the analysed channel: a strain bridge reads volts, a beam tip moves mm.
constexpr double kMaxBridgeVoltageV = 1e3;
constexpr double kMaxTipDisplacementM = 10.0;
// A tip's velocity [m/s] or acceleration [m/s^2] beyond this is a unit mistake.
constexpr double kMaxTipMotion = 1e6;

}  // namespace

bool is_empty_container(std::string_view configuration) {
  return configuration.ends_with("-empty");
}

std::string configuration_name(const Recording& recording) {
  const std::string container = recording.text("container_id", "unknown");
  const auto found = recording.metadata.find("ball_diameter_m");
  const double d =
      (found != recording.metadata.end() && std::holds_alternative<double>(found->second))
          ? std::get<double>(found->second)
          : 0.0;
  if (d <= 0.0) return container + "-empty";
  std::ostringstream name;
  name << container << "-" << std::round(d * 1e4) / 10.0 << "mm";
  return name.str();
}

RecordingReduction reduce_recording(const Recording& recording,
                                    const ReductionSettings& settings,
                                    const std::string& configuration) {
  RecordingReduction out;
  out.recording = recording.source.filename().string();
  out.path = recording.source;
  const std::string source = recording.source.string();
  // A rig's recording holds the bridge voltage; a simulated one (damprig dem run) the tip
  // displacement itself, and an imported one may hold the tip's displacement, velocity or
  // acceleration (an accelerometer at the tip): these need neither calibration nor rotation
  // correction, and a velocity or acceleration is analysed as such (its amplitudes turned into
  // displacements by the mode's frequency).
  const Channel* motion = nullptr;
  if (!recording.has_channel("strain")) {
    if (recording.has_channel("tip_displacement")) {
      motion = &recording.channel("tip_displacement");
    } else {
      for (const Channel& c : recording.channels) {
        if (c.quantity == "displacement" || c.quantity == "velocity" ||
            c.quantity == "acceleration") {
          motion = &c;
          break;
        }
      }
    }
  }
  const bool direct = motion != nullptr;
  const Channel& strain = direct ? *motion : recording.channel("strain");
  const reduce::SignalQuantity quantity =
      strain.quantity == "acceleration" ? reduce::SignalQuantity::kAcceleration
      : strain.quantity == "velocity"   ? reduce::SignalQuantity::kVelocity
                                        : reduce::SignalQuantity::kDisplacement;
  const char* expected_unit = quantity == reduce::SignalQuantity::kAcceleration ? "m/s^2"
                              : quantity == reduce::SignalQuantity::kVelocity   ? "m/s"
                                                                                : "m";
  if (direct && strain.unit != expected_unit) {
    throw Error(damprig::detail::message(source,
                                         ": channel '",
                                         strain.name,
                                         "' (",
                                         strain.quantity,
                                         ") has unit '",
                                         strain.unit,
                                         "'; ",
                                         expected_unit,
                                         " is expected"));
  }
  if (!direct && strain.unit != "V") {
    throw Error(damprig::detail::message(source,
                                         ": channel 'strain' has unit '",
                                         strain.unit,
                                         "'; a bridge voltage in V is expected"));
  }
  if (!direct && !std::isfinite(settings.gain_m_per_v)) {
    throw Error(damprig::detail::message(
        source, ": no static calibration for the strain channel (give --calibration)"));
  }
  const double fs = recording.sample_rate_hz;
  // Values no bridge or tip can give (a unit or export mistake) are refused, not analysed: the
  // segmentation's filters and noise estimates lose every digit on them.
  {
    const double limit = !direct                                             ? kMaxBridgeVoltageV
                         : quantity == reduce::SignalQuantity::kDisplacement ? kMaxTipDisplacementM
                                                                             : kMaxTipMotion;
    double largest = 0.0;
    for (double v : strain.samples) largest = std::max(largest, std::abs(v));
    if (!(largest <= limit)) {
      throw Error(damprig::detail::message(source,
                                           ": channel '",
                                           strain.name,
                                           "' reaches ",
                                           largest,
                                           " ",
                                           strain.unit,
                                           "; more than ",
                                           limit,
                                           " ",
                                           strain.unit,
                                           " is not a plausible ",
                                           direct ? "tip motion" : "bridge voltage"));
    }
  }
  const double radius = recording.number("radius_m");
  {
    if (!(radius >= 0.0) || !std::isfinite(radius)) {
      throw Error(
          damprig::detail::message(source,
                                   ": metadata radius_m = ",
                                   radius,
                                   " m; the radius of the PD from the rotation axis must be >= 0"));
    }
    if (recording.metadata.count("ball_diameter_m") &&
        std::holds_alternative<double>(recording.metadata.at("ball_diameter_m"))) {
      const double d = recording.number("ball_diameter_m");
      if (!(d >= 0.0) || !std::isfinite(d)) {
        throw Error(damprig::detail::message(
            source, ": metadata ball_diameter_m = ", d, " m must be >= 0 (0: an empty container)"));
      }
    }
  }

  // Rotation speed: tacho pulses, or a recording at rest without a tacho.
  std::optional<TachoPulses> pulses;
  if (recording.has_channel("tacho")) {
    const Channel& tacho = recording.channel("tacho");
    if (tacho.unit != "V") {
      throw Error(damprig::detail::message(
          source, ": channel 'tacho' has unit '", tacho.unit, "'; V is expected"));
    }
    pulses = tacho_pulses(tacho.samples, fs, source + " (channel 'tacho')");
    const double nominal = recording.metadata.count("nominal_rotation_speed_rev_s")
                               ? recording.number("nominal_rotation_speed_rev_s")
                               : 0.0;
    if (pulses->standstill && nominal > 0.0) {
      throw Error(damprig::detail::message(source,
                                           ": the tacho channel holds no pulses above its noise (",
                                           pulses->noise_v,
                                           " V), but the nominal rotation speed is ",
                                           nominal,
                                           " rev/s"));
    }
  }
  // A speed channel [rev/s] is the alternative to a tacho: its mean over the window.
  const Channel* speed_channel = nullptr;
  if (!pulses && recording.has_channel("speed")) {
    speed_channel = &recording.channel("speed");
    if (speed_channel->unit != "rev/s") {
      throw Error(damprig::detail::message(
          source, ": channel 'speed' has unit '", speed_channel->unit, "'; rev/s is expected"));
    }
  }
  if (!pulses && speed_channel == nullptr &&
      recording.metadata.count("nominal_rotation_speed_rev_s") &&
      recording.number("nominal_rotation_speed_rev_s") > 0.0) {
    throw Error(damprig::detail::message(
        source,
        ": no 'tacho' or 'speed' channel, but the nominal rotation speed is ",
        recording.number("nominal_rotation_speed_rev_s"),
        " rev/s"));
  }
  const auto speed_between = [&](double from_s, double to_s) {
    if (pulses) return rotation_speed_rev_s(*pulses, from_s, to_s);
    if (speed_channel == nullptr) return 0.0;
    const auto& v = speed_channel->samples;
    const auto first =
        static_cast<std::size_t>(std::clamp(from_s * fs, 0.0, static_cast<double>(v.size() - 1)));
    const auto last = static_cast<std::size_t>(
        std::clamp(to_s * fs, static_cast<double>(first), static_cast<double>(v.size() - 1)));
    double sum = 0.0;
    for (std::size_t k = first; k <= last; ++k) sum += v[k];
    return sum / static_cast<double>(last - first + 1);
  };
  const double whole_speed = speed_between(0.0, 1e300);
  // A tacho read from noise or glitches gives hundreds of rev/s: no rotor of a beam rig turns that
  // fast, and fewer than 8 samples per revolution cannot resolve a once-per-revolution pulse.
  if (!std::isfinite(whole_speed) || whole_speed < 0.0 || whole_speed > kMaxRotationSpeedRevS ||
      whole_speed * 8.0 > fs) {
    throw Error(damprig::detail::message(source,
                                         ": rotation speed ",
                                         whole_speed,
                                         " rev/s is not plausible for a beam rig (at most ",
                                         std::min(kMaxRotationSpeedRevS, fs / 8.0),
                                         " rev/s at ",
                                         fs,
                                         " Hz sampling); check the tacho or speed channel"));
  }

  SegmentationOptions segmentation;
  if (settings.beam) {
    segmentation.expected_frequency_hz = settings.beam->at(whole_speed).natural_frequency_hz;
    // The decays are found in a band up to 1.5 f: it must lie below the Nyquist frequency.
    if (!(fs > kSamplesPerPeriodAtLeast * segmentation.expected_frequency_hz)) {
      throw Error(
          damprig::detail::message(source,
                                   ": sample rate ",
                                   fs,
                                   " Hz is too low for the beam's first mode at ",
                                   segmentation.expected_frequency_hz,
                                   " Hz (the beam model at ",
                                   whole_speed,
                                   " rev/s): at least ",
                                   kSamplesPerPeriodAtLeast * segmentation.expected_frequency_hz,
                                   " Hz is needed"));
    }
  }
  const auto segments = segment_decays(strain.samples, fs, segmentation);

  const std::string config = configuration.empty() ? configuration_name(recording) : configuration;
  std::size_t index = 0;
  for (const DecaySegment& segment : segments) {
    DecayResult d;
    d.recording = out.recording;
    d.index = ++index;
    d.configuration = config;
    d.container_id = recording.text("container_id", "unknown");
    d.ball_diameter_m =
        recording.metadata.count("ball_diameter_m") ? recording.number("ball_diameter_m") : 0.0;
    d.radius_m = radius;
    d.accepted = segment.accepted;
    d.reason = segment.reason;
    const double t0 = static_cast<double>(segment.first) / fs;
    const double t1 = static_cast<double>(segment.last) / fs;
    d.rotation_speed_rev_s = speed_between(t0, t1);
    d.gamma_r = reduce::centrifugal_acceleration_factor(radius, d.rotation_speed_rev_s);
    d.strain_to_tip_ratio = (settings.beam && !direct)
                                ? settings.beam->at(d.rotation_speed_rev_s).strain_to_tip_ratio
                                : 1.0;
    d.analysis.start_time_s = t0;
    d.analysis.end_time_s = t1;
    if (!d.accepted) {
      out.decays.push_back(std::move(d));
      continue;
    }
    std::vector<double> tip(segment.last - segment.first + 1);
    for (std::size_t k = 0; k < tip.size(); ++k) {
      tip[k] = direct ? strain.samples[segment.first + k]
                      : settings.gain_m_per_v * strain.samples[segment.first + k] /
                            d.strain_to_tip_ratio;
    }
    reduce::FreeDecayOptions options;
    options.rotation_speed_rev_s = d.rotation_speed_rev_s;
    options.rotation_orders = settings.rotation_orders;
    options.noise_floor_factor = settings.noise_floor_factor;
    // The high-damping zone lives in the first cycles after the release: the per-cycle curves come
    // from the local fit, which starts at the release; FREEVIB (its scalars) keeps all but one.
    options.trim_cycles = 1;
    options.quantity = quantity;
    d.analysis = reduce::analyze_free_decay(tip, fs, t0, options);
    // A velocity's or an acceleration's amplitudes as the tip's displacement: over omega or
    // omega^2 of each cycle (one mode); the segment likewise at the decay's frequency.
    if (quantity != reduce::SignalQuantity::kDisplacement) {
      const double power = quantity == reduce::SignalQuantity::kVelocity ? 1.0 : 2.0;
      const auto to_displacement = [power](double a, double f) {
        return a / std::pow(2.0 * std::numbers::pi * f, power);
      };
      for (reduce::DecayCycle& c : d.analysis.per_cycle)
        c.amplitude = to_displacement(c.amplitude, c.natural_frequency_hz);
      const double f = d.analysis.natural_frequency_hz;
      if (f > 0.0) {
        // The record's first crest holds every mode (an accelerometer favours the higher ones):
        // the first cycle's amplitude of the analysed mode stands for the release's.
        d.analysis.initial_amplitude = d.analysis.per_cycle.empty()
                                           ? to_displacement(d.analysis.initial_amplitude, f)
                                           : d.analysis.per_cycle.front().amplitude;
        const double scale = (quantity == reduce::SignalQuantity::kAcceleration ? -1.0 : 1.0) *
                             to_displacement(1.0, f);
        for (double& v : tip) v *= scale;
      }
    }
    d.segment_start_s = t0;
    d.sample_rate_hz = fs;
    if (d.analysis.status != reduce::DecayStatus::kOk &&
        d.analysis.status != reduce::DecayStatus::kFitNotConverged) {
      d.accepted = false;
      d.reason = std::string(reduce::to_string(d.analysis.status)) + ": " + d.analysis.message;
    }
    for (const reduce::DecayCycle& c : d.analysis.per_cycle) {
      DecayCurvePoint p;
      p.time_s = c.time_s;
      p.cycle = c.cycle;
      p.amplitude_m = c.amplitude;
      p.natural_frequency_hz = c.natural_frequency_hz;
      p.damping_ratio = c.damping_ratio;
      p.natural_frequency_std_error_hz = c.natural_frequency_std_error_hz;
      p.damping_ratio_std_error = c.damping_ratio_std_error;
      p.gamma = reduce::peak_acceleration_factor(c.amplitude, c.natural_frequency_hz);
      p.gamma_ratio =
          d.gamma_r > 0.0 ? p.gamma / d.gamma_r : std::numeric_limits<double>::infinity();
      d.curve.push_back(p);
    }
    d.tip_displacement_m = std::move(tip);
    // Release Gamma from the amplitude at the release and the first cycle's frequency (the
    // whole-decay fit's frequency is an average over both zones).
    const double release_frequency = d.analysis.per_cycle.empty()
                                         ? d.analysis.natural_frequency_hz
                                         : d.analysis.per_cycle.front().natural_frequency_hz;
    d.release_gamma =
        reduce::peak_acceleration_factor(d.analysis.initial_amplitude, release_frequency);
    out.decays.push_back(std::move(d));
  }
  return out;
}

std::vector<RecordingReduction> reduce_campaign(
    const Campaign& campaign,
    const ReductionSettings& settings,
    int threads,
    const std::function<void(std::size_t, std::size_t)>& progress) {
  const std::size_t total = campaign.recordings.size();
  std::vector<RecordingReduction> results(total);
  // Each job keeps its own error: one bad recording does not stop the others.
  damprig::run_jobs(
      total,
      threads,
      [&](std::size_t i) {
        const CampaignEntry& entry = campaign.recordings[i];
        RecordingReduction& r = results[i];
        r.recording = entry.file.filename().string();
        r.path = entry.file;
        try {
          r.sha256 = damprig::sha256_file(entry.file);
          const Recording recording = read_recording(entry.file);
          const std::string sha = r.sha256;
          r = reduce_recording(recording, settings, entry.configuration);
          r.sha256 = sha;
        } catch (const Error& e) {
          r.error = e.what();
        }
      },
      progress);
  return results;
}

}  // namespace damprig::rig
