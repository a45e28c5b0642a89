// A rig recording: raw channels with units and sample rate, start time and the PD configuration, as
// stored in the damprig recording format (HDF5, docs/recording-format.md).
//
// Raw recordings are opened read-only and never modified; writing goes to a temporary file renamed
// over the target when complete.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace damprig::rig {

using MetadataValue = std::variant<double, std::string>;
using Metadata = std::map<std::string, MetadataValue>;

struct Channel {
  std::string name;      // e.g. "strain", "tacho"
  std::string quantity;  // "bridge_voltage", "tacho_voltage", "rotation_speed", "acceleration", ...
  std::string unit;      // "V", "rev/s", "m/s^2", ...
  std::vector<double> samples;
};

// An array stored beside the channels (the DEM's particle snapshots and energy series): a dataset
// `name` in the group `group` ("dem/particles"), row-major with `shape`, with its unit. Readers of
// recordings ignore them.
struct ExtraArray {
  std::string group;
  std::string name;
  std::string unit;
  std::vector<std::size_t> shape;
  std::vector<double> values;
};

struct Recording {
  double sample_rate_hz = 0.0;  // [Hz], common to all channels
  std::string start_time;       // ISO 8601, e.g. "2026-12-13T10:00:00Z"
  std::vector<Channel> channels;
  Metadata metadata;               // rig_id, container_id, ball_diameter_m, radius_m, ...
  Metadata truth;                  // true parameters of a synthetic recording (empty for real ones)
  Metadata provenance;             // tool, version, commit, source checksums
  std::vector<ExtraArray> arrays;  // written only; read_recording leaves this empty
  std::filesystem::path source;    // the file it was read from (for messages)

  // The channel called `name`; throws damprig::Error naming the file and the channels present.
  const Channel& channel(std::string_view name) const;
  bool has_channel(std::string_view name) const;
  // A numeric metadata value; throws damprig::Error naming the file and key when missing or text.
  double number(std::string_view key) const;
  // A text metadata value, or `fallback`.
  std::string text(std::string_view key, const std::string& fallback = "") const;
};

// Reads and checks a recording: format tag, positive sample rate, channels of equal length with a
// unit each, finite samples. Throws damprig::Error naming the file and what is wrong.
Recording read_recording(const std::filesystem::path& path);

// Writes a recording atomically (temporary file, then rename).
void write_recording(const std::filesystem::path& path, const Recording& recording);

}  // namespace damprig::rig
