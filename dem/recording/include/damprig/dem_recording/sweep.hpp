// A DEM sweep: cases over rotation speeds, one run per job on the shared parallel runner, each run
// written as a recording, and a campaign manifest that `damprig reduce` reads. The sweep file is
// documented in docs/dem-case.md ("Sweeps").
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "damprig/dem/procedure.hpp"

namespace damprig::dem_recording {

struct Sweep {
  std::filesystem::path source;
  std::string name;
  std::vector<std::filesystem::path> cases;  // resolved against the sweep file's folder
  std::vector<double> speeds_rev_s;          // [rev/s]
  double southwell = 0.0;                    // f_n^2 = f_n0^2 + S Omega^2 (0: the case's f_n)
  double decay_s = 0.0;                      // > 0: overrides the cases' decay_s
};

// Reads a sweep file; throws damprig::Error naming the file, line and key (unknown keys, a case or
// speed listed twice, a negative speed).
Sweep read_sweep(const std::filesystem::path& path);

// One run of a sweep: the case at its speed (beam from its table, or the Southwell law) and the
// recording it is written to.
struct SweepRun {
  dem::DemCase c;
  std::filesystem::path output;
};

// The runs of a sweep into `folder`, every case read and checked before any runs.
std::vector<SweepRun> sweep_runs(const Sweep& sweep, const std::filesystem::path& folder);

// Runs them on `threads` threads, one run per thread, each written atomically with `provenance`'s
// version and commit; `progress(done, total)` after each. On a failure no recording of the sweep is
// left and the error names the case and speed.
void run_sweep(const std::vector<SweepRun>& runs,
               int threads,
               const std::string& version,
               const std::string& commit,
               const std::function<void(std::size_t, std::size_t)>& progress = {});

// The campaign manifest `folder`/campaign.toml (written atomically): the sweep's name and one
// [[recording]] per run, its configuration the case's file stem.
std::filesystem::path write_campaign_manifest(const Sweep& sweep,
                                              const std::vector<SweepRun>& runs,
                                              const std::filesystem::path& folder);

}  // namespace damprig::dem_recording
