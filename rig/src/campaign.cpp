#include "damprig/rig/campaign.hpp"

#include <toml++/toml.h>

#include "damprig/core/config_keys.hpp"
#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"

namespace damprig::rig {

Campaign read_campaign(const std::filesystem::path& manifest) {
  using damprig::detail::message;
  require_config_file(manifest);
  toml::table table;
  try {
    table = toml::parse_file(manifest.string());
  } catch (const toml::parse_error& e) {
    throw Error(message(manifest.string(), ":", e.source().begin.line, ": ", e.description()));
  }
  const auto folder = manifest.parent_path();
  const auto resolve = [&](const std::string& p) {
    const std::filesystem::path path(p);
    return path.is_absolute() ? path : folder / path;
  };
  static constexpr std::string_view kKeys[] = {"name", "calibration", "beam", "recording"};
  static constexpr std::string_view kRecordingKeys[] = {"file", "configuration"};
  refuse_unknown_keys(table, manifest.string(), "", kKeys);
  Campaign c;
  c.manifest = manifest;
  c.name = table["name"].value_or(manifest.stem().string());
  if (const auto cal = table["calibration"].value<std::string>()) c.calibration = resolve(*cal);
  if (const auto beam = table["beam"].value<std::string>()) c.beam = resolve(*beam);
  const auto* recordings = table["recording"].as_array();
  if (recordings == nullptr || recordings->empty()) {
    throw Error(message(manifest.string(), ": no [[recording]] entries"));
  }
  for (const auto& node : *recordings) {
    const auto* entry = node.as_table();
    const auto file = entry != nullptr ? (*entry)["file"].value<std::string>() : std::nullopt;
    if (!file) {
      throw Error(message(
          manifest.string(), ":", node.source().begin.line, ": a [[recording]] has no 'file'"));
    }
    refuse_unknown_keys(*entry, manifest.string(), "[recording]", kRecordingKeys);
    const auto resolved = resolve(*file);
    // Results are kept by recording name: two entries of one name would overwrite each other.
    for (const auto& other : c.recordings) {
      if (other.file.filename() == resolved.filename()) {
        throw Error(message(manifest.string(),
                            ":",
                            node.source().begin.line,
                            ": recording ",
                            resolved.filename().string(),
                            " is listed twice (entries must have distinct file names)"));
      }
    }
    c.recordings.push_back({resolved, (*entry)["configuration"].value_or(std::string())});
  }
  return c;
}

}  // namespace damprig::rig
