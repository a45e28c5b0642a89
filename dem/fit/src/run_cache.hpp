// Private to dem_fit: the on-disk cache of reduced DEM runs, one JSON file per run named by the
// SHA-256 of everything the run depends on (the case file's bytes, the beam, the trial values, the
// seed, the settled bed it starts from, the reduction's settings and the code's version and
// commit). An interrupted fit resumes from it, and a point asked for twice costs one run. Each
// entry carries a checksum of its key and content; one that does not match is run again.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "damprig/dem_fit/calibration.hpp"

namespace damprig::dem_fit::detail {

class RunCache {
 public:
  explicit RunCache(std::filesystem::path folder);  // "" : nothing is kept on disk

  // The run under `key`, or nothing when absent or unreadable (a damaged entry is run again).
  std::optional<SimulatedDecay> find(const std::string& key) const;
  // Keeps the run (atomically: a fit killed mid-write leaves no half entry).
  void store(const SimulatedDecay& run) const;

 private:
  std::filesystem::path folder_;
};

// The checksum an entry carries: SHA-256 of its key and its run's JSON text.
std::string entry_checksum(const std::string& key, const std::string& run_text);

// An exact text form of a double for keys (hexadecimal floating point).
std::string exact(double value);

}  // namespace damprig::dem_fit::detail
