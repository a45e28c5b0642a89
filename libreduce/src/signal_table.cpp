#include "damprig/reduce/signal_table.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string_view>

#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"

namespace damprig::reduce {
namespace {

using detail::message;

// Fields are views into the file's text: a table of 10^6 rows is parsed without a string per
// field.
std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r");
  return s.substr(first, last - first + 1);
}

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f' || c == '\n';
}

// The fields of a line into `fields` (cleared first): runs of white space separate them when the
// separator is ' ', else each separator does (an empty field between two, and after a last one).
void split(std::string_view line, char separator, std::vector<std::string_view>& fields) {
  fields.clear();
  if (separator == ' ') {
    std::size_t k = 0;
    while (k < line.size()) {
      while (k < line.size() && is_space(line[k])) ++k;
      const std::size_t from = k;
      while (k < line.size() && !is_space(line[k])) ++k;
      if (k > from) fields.push_back(line.substr(from, k - from));
    }
    return;
  }
  for (std::size_t from = 0;;) {
    const std::size_t at = line.find(separator, from);
    fields.push_back(trim(line.substr(from, at == std::string_view::npos ? at : at - from)));
    if (at == std::string_view::npos) break;
    from = at + 1;
  }
}

// Parses a whole field as a number; nullopt when it is not one. NaN and Inf parse (and are then
// rejected with a clear message).
std::optional<double> parse_number(std::string_view field, bool decimal_comma) {
  std::string with_point;
  if (decimal_comma && field.find(',') != std::string_view::npos) {
    with_point.assign(field);
    std::replace(with_point.begin(), with_point.end(), ',', '.');
    field = with_point;
  }
  if (field.empty()) return std::nullopt;
  const char* begin = field.data();
  const char* end = begin + field.size();
  if (*begin == '+') ++begin;
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec == std::errc::result_out_of_range) return std::numeric_limits<double>::infinity();
  if (ec != std::errc() || ptr != end) return std::nullopt;
  return value;
}

char detect_separator(std::string_view line) {
  if (line.find(',') != std::string::npos && line.find(';') == std::string::npos) return ',';
  if (line.find(';') != std::string::npos) return ';';
  if (line.find('\t') != std::string::npos) return '\t';
  return ' ';
}

// A file that is not text at all (a recording, a MATLAB export) is named for what it is, from its
// first bytes: the text parser would report its second line as "a field is not a number".
void refuse_binary(const std::filesystem::path& path, std::ifstream& in) {
  char head[512];
  in.read(head, sizeof head);
  const std::string start(head, static_cast<std::size_t>(in.gcount()));
  in.clear();
  in.seekg(0);
  const std::string file = path.string();
  // The HDF5 superblock signature (at offset 0 in the files we and h5py write).
  if (start.rfind("\x89HDF\r\n\x1a\n", 0) == 0) {
    throw Error(
        message(file,
                ": an HDF5 file, not a text signal (a recording is reduced with 'damprig reduce'; "
                "these commands read columns of numbers: docs/signal-files.md)"));
  }
  if (start.rfind("MATLAB", 0) == 0) {
    throw Error(
        message(file,
                ": a MATLAB file, not a text signal ('damprig import' turns it into a recording; "
                "these commands read columns of numbers: docs/signal-files.md)"));
  }
  if (start.find('\0') != std::string::npos) {
    throw Error(message(file,
                        ": a binary file, not a text signal (or text in UTF-16: save it as plain "
                        "or UTF-8 text; columns of numbers: docs/signal-files.md)"));
  }
}

}  // namespace

SignalTable read_signal_table(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw Error(message(path.string(),
                        ": cannot open the file (",
                        std::filesystem::exists(path) ? "not readable" : "no such file",
                        ")"));
  }
  require_file(path);  // (a folder opens, as an empty stream)
  refuse_binary(path, in);
  SignalTable table;
  table.path = path;
  // The whole file at once, then its lines as views.
  in.seekg(0, std::ios::end);
  std::string text(static_cast<std::size_t>(std::max<std::streamoff>(0, in.tellg())), '\0');
  in.seekg(0);
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(std::max<std::streamsize>(0, in.gcount())));
  std::size_t line_number = 0;
  char separator = 0;
  bool decimal_comma = false;
  bool header_seen = false;
  std::vector<std::string_view> fields;
  std::vector<double> values;
  for (std::size_t from = 0; from < text.size();) {
    const std::size_t newline = text.find('\n', from);
    std::string_view raw(text.data() + from,
                         (newline == std::string::npos ? text.size() : newline) - from);
    from = newline == std::string::npos ? text.size() : newline + 1;
    ++line_number;
    // A UTF-8 byte-order mark (some Windows exports begin with one) is not part of the first field.
    if (line_number == 1 && raw.starts_with("\xEF\xBB\xBF")) raw.remove_prefix(3);
    const std::string_view line = trim(raw);
    if (line.empty() || line[0] == '#') continue;
    if (separator == 0) {
      separator = detect_separator(line);
      decimal_comma = separator == ';';
    }
    split(line, separator, fields);
    values.clear();
    bool numeric = true;
    for (const auto& field : fields) {
      const auto value = parse_number(field, decimal_comma);
      if (!value) {
        numeric = false;
        break;
      }
      values.push_back(*value);
    }
    if (!header_seen && table.columns.empty()) {
      header_seen = true;
      if (!numeric) {
        table.column_names.assign(fields.begin(), fields.end());
        table.columns.resize(fields.size());
        continue;
      }
      for (std::size_t j = 0; j < fields.size(); ++j)
        table.column_names.push_back(std::to_string(j + 1));
      table.columns.resize(fields.size());
    }
    if (fields.size() != table.columns.size()) {
      throw Error(message(path.string(),
                          ":",
                          line_number,
                          ": ",
                          fields.size(),
                          " fields where ",
                          table.columns.size(),
                          " were expected"));
    }
    if (!numeric) {
      throw Error(message(
          path.string(), ":", line_number, ": a field is not a number: '", std::string(line), "'"));
    }
    for (std::size_t j = 0; j < values.size(); ++j) {
      if (!std::isfinite(values[j])) {
        throw Error(message(path.string(),
                            ":",
                            line_number,
                            ": column '",
                            table.column_names[j],
                            "' holds a non-finite value (",
                            std::string(fields[j]),
                            ")"));
      }
      table.columns[j].push_back(values[j]);
    }
    table.line_numbers.push_back(line_number);
  }
  if (table.columns.empty() || table.columns.front().empty()) {
    throw Error(message(path.string(), ": no data rows"));
  }
  return table;
}

SampledSignal select_signal(const SignalTable& table,
                            const std::string& column,
                            std::optional<double> sample_rate_hz,
                            double time_unit_s) {
  const std::string file = table.path.string();
  const std::size_t columns = table.columns.size();
  const std::size_t rows = columns > 0 ? table.columns.front().size() : 0;
  if (sample_rate_hz && !(*sample_rate_hz > 0.0 && std::isfinite(*sample_rate_hz))) {
    throw Error(message(file, ": sample rate ", *sample_rate_hz, " Hz must be positive"));
  }
  const bool has_time = columns >= 2;
  if (!has_time && !sample_rate_hz) {
    throw Error(
        message(file, ": one column and no time column; give the sample rate (--sample-rate-hz)"));
  }

  std::size_t index = has_time ? 1 : 0;
  if (!column.empty()) {
    const auto found = std::find(table.column_names.begin(), table.column_names.end(), column);
    if (found != table.column_names.end()) {
      index = static_cast<std::size_t>(found - table.column_names.begin());
    } else {
      std::size_t parsed = 0;
      const auto [ptr, ec] = std::from_chars(column.data(), column.data() + column.size(), parsed);
      if (ec != std::errc() || ptr != column.data() + column.size() || parsed < 1 ||
          parsed > columns) {
        std::string names;
        for (const auto& name : table.column_names) names += (names.empty() ? "" : ", ") + name;
        throw Error(message(file, ": no column '", column, "' (columns: ", names, ")"));
      }
      index = parsed - 1;
    }
  }
  if (has_time && index == 0) {
    throw Error(
        message(file, ": column '", table.column_names[0], "' is the time column, not a signal"));
  }
  if (rows < kMinimumSamples) {
    throw Error(message(file, ": ", rows, " samples; at least ", kMinimumSamples, " are needed"));
  }

  SampledSignal signal;
  signal.name = table.column_names[index];
  signal.samples = table.columns[index];
  if (!has_time) {
    signal.sample_rate_hz = *sample_rate_hz;
    return signal;
  }
  std::vector<double> t = table.columns[0];
  for (double& v : t) v *= time_unit_s;
  for (std::size_t i = 1; i < rows; ++i) {
    if (!(t[i] > t[i - 1])) {
      throw Error(message(file,
                          ":",
                          table.line_numbers[i],
                          ": time ",
                          t[i],
                          " s does not increase (previous ",
                          t[i - 1],
                          " s)"));
    }
  }
  signal.start_time_s = t[0];
  // A given rate overrides the time column.
  if (sample_rate_hz) {
    signal.sample_rate_hz = *sample_rate_hz;
    return signal;
  }
  const double mean_step = (t[rows - 1] - t[0]) / static_cast<double>(rows - 1);
  // The largest deviation, and the first step beyond what is resampled (the line a message names).
  std::size_t worst = 1;
  for (std::size_t i = 1; i < rows; ++i) {
    const double off = std::abs(t[i] - t[i - 1] - mean_step) / mean_step;
    signal.timing_jitter = std::max(signal.timing_jitter, off);
    if (off > kResampledJitter) {
      worst = i;
      break;
    }
  }
  if (signal.timing_jitter > kResampledJitter) {
    throw Error(message(file,
                        ":",
                        table.line_numbers[worst],
                        ": uneven sampling: time step ",
                        t[worst] - t[worst - 1],
                        " s against a mean step of ",
                        mean_step,
                        " s, ",
                        100.0 * signal.timing_jitter,
                        " % off; up to ",
                        100.0 * kResampledJitter,
                        " % is resampled (is the time column in seconds? --time-unit)"));
  }
  signal.sample_rate_hz = 1.0 / mean_step;
  // No vibration record samples slower than a sample a second: a time column in ms or us read as
  // seconds.
  if (signal.sample_rate_hz < 1.0) {
    throw Error(message(file,
                        ": the time column gives a sample rate of ",
                        signal.sample_rate_hz,
                        " Hz; is it in ms or us (--time-unit)?"));
  }
  if (signal.timing_jitter > kEvenJitter) {
    // Linear interpolation onto t0 + k * mean_step.
    std::vector<double> even(rows);
    std::size_t j = 1;
    for (std::size_t k = 0; k < rows; ++k) {
      const double at = t[0] + static_cast<double>(k) * mean_step;
      while (j + 1 < rows && t[j] < at) ++j;
      const double w = std::clamp((at - t[j - 1]) / (t[j] - t[j - 1]), 0.0, 1.0);
      even[k] = signal.samples[j - 1] + w * (signal.samples[j] - signal.samples[j - 1]);
    }
    signal.samples = std::move(even);
    signal.resampled = true;
  }
  return signal;
}

}  // namespace damprig::reduce
