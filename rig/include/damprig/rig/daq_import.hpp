// Import of a DAQ text/CSV export into the recording format (the CSV rules of signal_table.hpp).
//
// Each channel is a column chosen by name or 1-based index; all share the file's time base (or the
// given sample rate). Units come from the channel name (strain, tacho: V; speed: rev/s;
// acceleration: m/s^2) unless given. Metadata values that parse as numbers are stored as numbers.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "damprig/rig/recording.hpp"

namespace damprig::rig {

struct ChannelSpec {
  std::string name;    // channel name in the recording, e.g. "strain"
  std::string column;  // column name or 1-based index in the CSV
  std::string unit;    // empty: from the name
};

// Builds a recording from a CSV; throws damprig::Error naming the file (and line) for bad input, an
// unknown unit, or a metadata entry that is not key=value.
// The time column is in units of `time_unit_s` seconds; a jittered one is resampled, a given sample
// rate overrides it (reduce::select_signal).
Recording import_daq_table(const std::filesystem::path& csv,
                           const std::vector<ChannelSpec>& channels,
                           std::optional<double> sample_rate_hz,
                           const std::vector<std::string>& metadata_assignments,
                           double time_unit_s = 1.0);

// Builds a recording from a MATLAB file, v5 or v7.3 (HDF5), through matio. A channel's `column`
// names its variable: `name`, a field path into structs `Fe.Out.Acc`, for a matrix the row (or
// column, along its shorter side) `Fe.Out.Acc(2)`, an element of a struct array `s(2).acc` and a
// cell `xData{3,2}` or `xData{7}` (column-major), all 1-based. The sample rate is given, or comes
// from a time variable (`time_variable`, same syntax) whose step is constant within 1 %. Real
// double, single or integer data only. Throws damprig::Error naming the file and the variable.
// Scalar variables of a MATLAB file that give what a recording needs besides its channels.
struct MatScalarVariables {
  std::string sample_rate;  // a variable holding the sample rate [Hz] (`fs`)
  std::string speed;  // a variable holding the rotation speed, NAME[:rpm] ([rev/s] unless rpm)
};

Recording import_mat_file(const std::filesystem::path& mat,
                          const std::vector<ChannelSpec>& channels,
                          std::optional<double> sample_rate_hz,
                          const std::string& time_variable,
                          const std::vector<std::string>& metadata_assignments,
                          const MatScalarVariables& scalars = {});

// What a MATLAB file holds, one line per variable ("name  class rows x columns") and per field
// of a struct, indented; for `damprig import --list`. Throws damprig::Error naming the file.
std::vector<std::string> list_mat_variables(const std::filesystem::path& mat);

}  // namespace damprig::rig
