#include "damprig/rig/campaign.hpp"

#include <toml++/toml.h>

#include "damprig/core/error.hpp"

namespace damprig::rig {

Campaign read_campaign(const std::filesystem::path& manifest) {
  using damprig::detail::message;
  if (!std::filesystem::exists(manifest)) throw Error(message(manifest.string(), ": no such file"));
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
      throw Error(message(manifest.string(), ":", node.source().begin.line, ": a [[recording]] has no 'file'"));
    }
    c.recordings.push_back({resolve(*file), (*entry)["configuration"].value_or(std::string())});
  }
  return c;
}

}  // namespace damprig::rig
