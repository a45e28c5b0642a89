// A test campaign: the manifest (TOML) listing recordings with their PD configuration, the static
// calibration and the beam description.
//
//   name = "sample campaign"
//   calibration = "calibration.json"     # CAL.json from `damprig calibrate static`, or the CAL.csv
//   beam = "beam.toml"                    # BEAM.toml (beam_model.hpp)
//   [[recording]]
//   file = "recordings/B-3mm_04.0rps.h5"  # paths relative to the manifest
//   configuration = "B-3mm"               # optional: default "<container_id>-<ball diameter in
//   mm>mm",
//                                         # "<container_id>-empty" without balls
//
// Documented in docs/recording-format.md.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace damprig::rig {

struct CampaignEntry {
  std::filesystem::path file;
  std::string configuration;  // empty: from the recording's metadata
};

struct Campaign {
  std::filesystem::path manifest;
  std::string name;
  std::filesystem::path calibration;  // empty when not given
  std::filesystem::path beam;         // empty when not given
  std::vector<CampaignEntry> recordings;
};

// Reads a manifest; relative paths are resolved against its folder. Throws damprig::Error naming
// the file, line and key.
Campaign read_campaign(const std::filesystem::path& manifest);

}  // namespace damprig::rig
