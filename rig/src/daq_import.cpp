#include "damprig/rig/daq_import.hpp"

#include <charconv>

#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"
#include "damprig/reduce/signal_table.hpp"
#include "damprig/core/version.hpp"

namespace damprig::rig {
namespace {

using damprig::detail::message;

struct KnownChannel {
  const char* name;
  const char* quantity;
  const char* unit;
};
constexpr KnownChannel kKnown[] = {{"strain", "bridge_voltage", "V"},
                                   {"strain2", "bridge_voltage", "V"},
                                   {"tacho", "tacho_voltage", "V"},
                                   {"speed", "rotation_speed", "rev/s"},
                                   {"acceleration", "acceleration", "m/s^2"}};

}  // namespace

Recording import_daq_table(const std::filesystem::path& csv,
                           const std::vector<ChannelSpec>& channels,
                           std::optional<double> sample_rate_hz,
                           const std::vector<std::string>& metadata_assignments) {
  if (channels.empty()) throw Error(message(csv.string(), ": no channels given (--channel strain=COLUMN)"));
  const auto table = reduce::read_signal_table(csv);
  Recording r;
  r.source = csv;
  for (const ChannelSpec& spec : channels) {
    const auto signal = reduce::select_signal(table, spec.column, sample_rate_hz);
    if (r.sample_rate_hz == 0.0) {
      r.sample_rate_hz = signal.sample_rate_hz;
    }
    Channel c;
    c.name = spec.name;
    c.unit = spec.unit;
    for (const KnownChannel& known : kKnown) {
      if (spec.name == known.name) {
        c.quantity = known.quantity;
        if (c.unit.empty()) c.unit = known.unit;
      }
    }
    if (c.unit.empty()) {
      throw Error(message(csv.string(), ": the unit of channel '", spec.name, "' is unknown; give it as ", spec.name, "=",
                          spec.column, ":UNIT"));
    }
    c.samples = signal.samples;
    r.channels.push_back(std::move(c));
  }
  for (const std::string& assignment : metadata_assignments) {
    const auto equals = assignment.find('=');
    if (equals == std::string::npos || equals == 0) {
      throw Error(message(csv.string(), ": metadata '", assignment, "' is not key=value"));
    }
    const std::string key = assignment.substr(0, equals), value = assignment.substr(equals + 1);
    double number = 0.0;
    const auto [ptr, ec] = std::from_chars(value.data(), value.data() + value.size(), number);
    if (ec == std::errc() && ptr == value.data() + value.size()) {
      r.metadata[key] = number;
    } else {
      r.metadata[key] = value;
    }
  }
  r.start_time = r.text("start_time", "");
  r.metadata.erase("start_time");
  r.provenance = {{"tool", std::string("damprig import")},
                  {"version", std::string(damprig::version())},
                  {"commit", std::string(damprig::git_commit())},
                  {"source", csv.string()},
                  {"source_sha256", damprig::sha256_file(csv)}};
  return r;
}

}  // namespace damprig::rig
