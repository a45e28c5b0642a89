#include "damprig/rig/recording.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "damprig/core/error.hpp"
#include "hdf5_file.hpp"

namespace damprig::rig {
namespace {

using damprig::detail::message;
constexpr const char* kFormat = "damprig-recording";
constexpr double kFormatVersion = 1.0;

std::string names_of(const std::vector<Channel>& channels) {
  std::string names;
  for (const auto& c : channels) names += (names.empty() ? "" : ", ") + c.name;
  return names.empty() ? "none" : names;
}

}  // namespace

const Channel& Recording::channel(std::string_view name) const {
  const auto found = std::find_if(
      channels.begin(), channels.end(), [&](const Channel& c) { return c.name == name; });
  if (found == channels.end()) {
    throw Error(
        message(source.string(), ": no channel '", name, "' (channels: ", names_of(channels), ")"));
  }
  return *found;
}

bool Recording::has_channel(std::string_view name) const {
  return std::any_of(
      channels.begin(), channels.end(), [&](const Channel& c) { return c.name == name; });
}

double Recording::number(std::string_view key) const {
  const auto found = metadata.find(std::string(key));
  if (found == metadata.end())
    throw Error(message(source.string(), ": metadata '", key, "' is missing"));
  if (const double* value = std::get_if<double>(&found->second)) return *value;
  throw Error(message(source.string(),
                      ": metadata '",
                      key,
                      "' is text ('",
                      std::get<std::string>(found->second),
                      "'), a number was expected"));
}

std::string Recording::text(std::string_view key, const std::string& fallback) const {
  const auto found = metadata.find(std::string(key));
  if (found == metadata.end()) return fallback;
  if (const std::string* value = std::get_if<std::string>(&found->second)) return *value;
  return message(std::get<double>(found->second));
}

Recording read_recording(const std::filesystem::path& path) {
  const auto file = hdf5::File::open_read_only(path);
  const std::string name = path.string();
  Recording r;
  r.source = path;
  auto root = hdf5::read_attributes(file, file.root(), "the root group");
  const auto format = root.find("format");
  if (format == root.end() || !std::holds_alternative<std::string>(format->second) ||
      std::get<std::string>(format->second) != kFormat) {
    throw Error(
        message(name, ": not a damprig recording (root attribute format != '", kFormat, "')"));
  }
  // A version this build does not write may mean other channels or units: refused, not guessed.
  // (A file without the attribute, as a script may write it, is read as version 1.)
  if (const auto version = root.find("format_version"); version != root.end()) {
    const double v = std::holds_alternative<double>(version->second)
                         ? std::get<double>(version->second)
                         : std::numeric_limits<double>::quiet_NaN();
    if (v != kFormatVersion) {
      throw Error(message(
          name, ": recording format_version ", v, "; this build reads version ", kFormatVersion));
    }
  }
  const auto rate = root.find("sample_rate_hz");
  if (rate == root.end()) {
    throw Error(message(name, ": root attribute sample_rate_hz [Hz] is missing"));
  }
  if (!std::holds_alternative<double>(rate->second)) {
    throw Error(message(name,
                        ": root attribute sample_rate_hz is the text '",
                        std::get<std::string>(rate->second),
                        "'; a number [Hz] is expected"));
  }
  r.sample_rate_hz = std::get<double>(rate->second);
  if (!(r.sample_rate_hz > 0.0) || !std::isfinite(r.sample_rate_hz)) {
    throw Error(message(name, ": sample rate ", r.sample_rate_hz, " Hz must be positive"));
  }
  // No strain-gauge DAQ samples at a GHz, nor below a sample a second (a beam rig's modes are of
  // hertz and more); a rate outside that is a unit or a format mistake (kHz for Hz, a period).
  if (r.sample_rate_hz > 1e9 || r.sample_rate_hz < 1.0) {
    throw Error(
        message(name, ": sample rate ", r.sample_rate_hz, " Hz is not plausible (1 Hz to 1e9 Hz)"));
  }
  if (const auto start = root.find("start_time");
      start != root.end() && std::holds_alternative<std::string>(start->second)) {
    r.start_time = std::get<std::string>(start->second);
  }
  if (hdf5::has_link(file.root(), "metadata")) {
    const auto group = hdf5::open_group(file, file.root(), "metadata");
    r.metadata = hdf5::read_attributes(file, group.get(), "/metadata");
  }
  if (hdf5::has_link(file.root(), "truth")) {
    const auto group = hdf5::open_group(file, file.root(), "truth");
    r.truth = hdf5::read_attributes(file, group.get(), "/truth");
  }
  if (hdf5::has_link(file.root(), "provenance")) {
    const auto group = hdf5::open_group(file, file.root(), "provenance");
    r.provenance = hdf5::read_attributes(file, group.get(), "/provenance");
  }
  const auto channels = hdf5::open_group(file, file.root(), "channels");
  for (const auto& channel_name : hdf5::link_names(file, channels.get(), "/channels")) {
    Channel c;
    c.name = channel_name;
    c.samples = hdf5::read_vector(file, channels.get(), channel_name);
    hdf5::Handle dataset(H5Dopen2(channels.get(), channel_name.c_str(), H5P_DEFAULT), H5Dclose);
    const auto attributes = hdf5::read_attributes(file, dataset.get(), "/channels/" + channel_name);
    const auto unit = attributes.find("unit");
    if (unit == attributes.end() || !std::holds_alternative<std::string>(unit->second)) {
      throw Error(message(name, ": channel '", channel_name, "' has no unit attribute"));
    }
    c.unit = std::get<std::string>(unit->second);
    if (const auto q = attributes.find("quantity");
        q != attributes.end() && std::holds_alternative<std::string>(q->second)) {
      c.quantity = std::get<std::string>(q->second);
    }
    const auto bad = std::find_if(
        c.samples.begin(), c.samples.end(), [](double v) { return !std::isfinite(v); });
    if (bad != c.samples.end()) {
      throw Error(message(name,
                          ": channel '",
                          channel_name,
                          "' sample ",
                          bad - c.samples.begin(),
                          " is not finite"));
    }
    if (!r.channels.empty() && c.samples.size() != r.channels.front().samples.size()) {
      throw Error(message(name,
                          ": channel '",
                          channel_name,
                          "' has ",
                          c.samples.size(),
                          " samples but '",
                          r.channels.front().name,
                          "' has ",
                          r.channels.front().samples.size()));
    }
    r.channels.push_back(std::move(c));
  }
  if (r.channels.empty()) throw Error(message(name, ": the recording has no channels"));
  return r;
}

void write_recording(const std::filesystem::path& path, const Recording& recording) {
  DAMPRIG_CHECK(recording.sample_rate_hz > 0.0, "sample rate ", recording.sample_rate_hz, " Hz");
  hdf5::write_file_atomically(path, [&](hdf5::File& file) {
    hdf5::write_attribute(file, file.root(), "format", std::string(kFormat));
    hdf5::write_attribute(file, file.root(), "format_version", kFormatVersion);
    hdf5::write_attribute(file, file.root(), "sample_rate_hz", recording.sample_rate_hz);
    hdf5::write_attribute(file, file.root(), "start_time", recording.start_time);
    const auto channels = hdf5::create_group(file, file.root(), "channels");
    for (const Channel& c : recording.channels) {
      hdf5::write_vector(file, channels.get(), c.name, c.samples);
      hdf5::Handle dataset(H5Dopen2(channels.get(), c.name.c_str(), H5P_DEFAULT), H5Dclose);
      hdf5::write_attribute(file, dataset.get(), "unit", c.unit);
      hdf5::write_attribute(file, dataset.get(), "quantity", c.quantity);
    }
    for (const ExtraArray& a : recording.arrays) {
      // Nested groups, created once each.
      hid_t at = file.root();
      std::vector<hdf5::Handle> groups;
      std::size_t from = 0;
      while (from < a.group.size()) {
        const std::size_t to = std::min(a.group.find('/', from), a.group.size());
        const std::string part = a.group.substr(from, to - from);
        groups.push_back(hdf5::has_link(at, part) ? hdf5::open_group(file, at, part)
                                                  : hdf5::create_group(file, at, part));
        at = groups.back().get();
        from = to + 1;
      }
      hdf5::write_array(file, at, a.name, a.shape, a.values);
      hdf5::Handle dataset(H5Dopen2(at, a.name.c_str(), H5P_DEFAULT), H5Dclose);
      hdf5::write_attribute(file, dataset.get(), "unit", a.unit);
    }
    hdf5::write_attribute_group(file, file.root(), "metadata", recording.metadata);
    if (!recording.truth.empty())
      hdf5::write_attribute_group(file, file.root(), "truth", recording.truth);
    hdf5::write_attribute_group(file, file.root(), "provenance", recording.provenance);
  });
}

}  // namespace damprig::rig
