// A campaign of DEM decays as the rig records them (`damprig synth dem-campaign`): a case run at
// each speed and seed on the beam of the beam model at that speed, its tip displacement through
// the virtual rig's strain bridge, tacho and noise, beside the empty container's runs and a static
// calibration, with the manifest that `damprig reduce` and `characterize` read and the truth
// (docs/dem-fit.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <vector>

#include "damprig/dem/procedure.hpp"
#include "damprig/rig/beam_model.hpp"
#include "damprig/rig/virtual_rig.hpp"

namespace damprig::dem_recording {

struct DemCampaignSpec {
  std::filesystem::path case_file;  // CASE.toml; its [beam] motion must be "sdof"
  std::filesystem::path beam_file;  // BEAM.toml
  std::vector<double> speeds_rev_s{0.0, 1.0, 2.0, 3.0};
  std::vector<std::uint64_t> seeds{7, 8};  // the DEM's, one release each
  double damping_ratio = 0.003;            // the beam's structural damping [-]
  double lead_in_s = 0.5;                  // the cam's hold before the DEM's own [s]
  double empty_decay_s = 2.0;              // the empty container's decay [s]
  std::uint64_t noise_seed = 1;            // the instruments' noise and the calibration
  int threads = 1;
};

// The campaign's runs, every case read and checked before anything runs.
struct DemCampaignPlan {
  DemCampaignSpec spec;
  dem::DemCase base;
  rig::BeamDescription beam;
  struct Run {
    dem::DemCase c;  // at its speed and seed, on the beam model's m_e and f_n there
    rig::VirtualTest test;
    std::filesystem::path file;  // relative to the campaign folder
  };
  std::vector<Run> runs;
  struct EmptyRun {
    std::filesystem::path file;
    rig::ParticleDamperConfiguration pd;
    rig::VirtualTest test;
  };
  std::vector<EmptyRun> empty_runs;
};

// Throws damprig::Error naming the file for a case that cannot make a campaign.
DemCampaignPlan plan_dem_campaign(const DemCampaignSpec& spec);

// Runs the DEM on spec.threads threads and writes the campaign into `folder`: recordings/,
// calibration.csv, campaign.toml and truth.json. Every recording is made in memory before any is
// written, so a failed run (the error names the case, speed and seed) leaves no campaign.
// `progress(done, total)` after each DEM run.
void write_dem_campaign(const DemCampaignPlan& plan,
                        const std::filesystem::path& folder,
                        const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace damprig::dem_recording
