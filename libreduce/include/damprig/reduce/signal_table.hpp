// Reading signals from text/CSV exports of a data acquisition system.
//
// Rules: lines starting with '#' are comments; the first non-comment line is a header when any of
// its fields is not a number; the separator is detected on the first data line (comma, else
// semicolon, else tab, else runs of spaces); with a semicolon separator a decimal comma is
// accepted. Every row must have the header's number of fields, every value must be a finite number.
//
// With two or more columns the first is time [s]: it must increase with a constant step (within 1 %
// of the mean step, to allow for printed rounding), and the sample rate is (N - 1) / (t_N - t_1).
// With a sample rate given, a file may hold samples only (one column); if it also holds a time
// column, the two must agree within 1 %.
//
// Every problem throws damprig::Error naming the file and, where it applies, the line.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace damprig::reduce {

struct SignalTable {
  std::filesystem::path path;
  std::vector<std::string> column_names;     // from the header, or "1", "2", ... without one
  std::vector<std::vector<double>> columns;  // columns[j][i]: row i of column j
  std::vector<std::size_t> line_numbers;     // file line of each row (1-based), for messages
};

// A uniformly sampled signal taken from a table.
struct SampledSignal {
  std::vector<double> samples;  // [unit of the column]
  double sample_rate_hz = 0.0;  // [Hz]
  double start_time_s = 0.0;    // time of the first sample [s]
  std::string name;             // column name
  // The time column's largest step deviation over its mean step, and whether the samples were
  // resampled to the mean rate because of it (select_signal).
  double timing_jitter = 0.0;
  bool resampled = false;
};

// Reads and checks a table. Throws damprig::Error for a missing file, a malformed line or a
// non-finite value.
SignalTable read_signal_table(const std::filesystem::path& path);

// Minimum record length accepted by select_signal().
inline constexpr std::size_t kMinimumSamples = 16;

// Time steps that deviate from their mean by up to kEvenJitter are taken as even; up to
// kResampledJitter the samples are resampled to the mean rate (linear interpolation, which a
// logger's timestamp jitter calls for); more is refused.
inline constexpr double kEvenJitter = 0.01;
inline constexpr double kResampledJitter = 0.05;

// Picks a signal column by name or 1-based index (empty: the second column, or the only one) and
// checks the time base, whose column is in units of `time_unit_s` seconds (1e-6: microseconds).
// A given sample rate overrides the time column (whose first value stays the start time). Throws
// damprig::Error for a missing column, fewer than kMinimumSamples samples, a non-increasing time
// column or one more uneven than kResampledJitter (naming the jitter), a missing sample rate.
SampledSignal select_signal(const SignalTable& table,
                            const std::string& column,
                            std::optional<double> sample_rate_hz,
                            double time_unit_s = 1.0);

}  // namespace damprig::reduce
