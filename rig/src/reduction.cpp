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

}  // namespace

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
  // A measured recording holds the bridge voltage; a simulated one (damprig dem run) the tip
  // displacement itself, which needs neither calibration nor rotation correction.
  const bool direct = !recording.has_channel("strain") && recording.has_channel("tip_displacement");
  const Channel& strain = recording.channel(direct ? "tip_displacement" : "strain");
  if (direct && strain.unit != "m") {
    throw Error(damprig::detail::message(
        source, ": channel 'tip_displacement' has unit '", strain.unit, "'; m is expected"));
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
    const double limit = direct ? kMaxTipDisplacementM : kMaxBridgeVoltageV;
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
                                           direct ? "tip displacement" : "bridge voltage"));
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
    d.analysis = reduce::analyze_free_decay(tip, fs, t0, options);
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
