// The results file (HDF5, docs/recording-format.md): one group per decay with its curves and scalar
// summaries, the damping zones per configuration, and provenance (damprig version and commit, every
// input with its SHA-256, every parameter). Written atomically.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "damprig/rig/damping_zones.hpp"
#include "damprig/rig/recording.hpp"
#include "damprig/rig/reduction.hpp"

namespace damprig::rig {

struct ResultsFile {
  std::vector<DecayResult> decays;  // curves and scalars (analysis holds the scalars read back)
  std::vector<DampingZones> zones;
  Metadata provenance;
};

// Writes recordings' decays and the zones; `provenance` gets tool, version and commit added.
void write_results(const std::filesystem::path& path,
                   const std::vector<RecordingReduction>& recordings,
                   const std::vector<DampingZones>& zones,
                   Metadata provenance);

// A decay's ID in the file, the plots and the report: "<recording stem>_decay<index>".
std::string decay_id(const DecayResult& decay);

// Reads a results file back (for plots); throws damprig::Error naming the file and problem.
ResultsFile read_results(const std::filesystem::path& path);

}  // namespace damprig::rig
