// Reduction of 48 recordings of 10 s at 5 kHz with 2 channels (strain, tacho), on 1 and 2 threads.
// The recordings are synthesised once into a temporary folder (not timed); the timing covers
// reading the HDF5 files, checksums, segmentation and the analysis of every decay.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "damprig/rig/campaign.hpp"
#include "damprig/rig/reduction.hpp"
#include "damprig/rig/virtual_rig.hpp"

namespace {

namespace fs = std::filesystem;
using namespace damprig::rig;

struct Setup {
  Campaign campaign;
  ReductionSettings settings;
};

const Setup& setup() {
  static const Setup s = [] {
    Setup out;
    const VirtualCampaign virtual_campaign = sample_campaign(11);
    const fs::path dir = fs::temp_directory_path() / "damprig_rig_reduce_bench";
    fs::create_directories(dir);
    for (int i = 0; i < 48; ++i) {
      auto run = virtual_campaign.runs[static_cast<std::size_t>(i) % virtual_campaign.runs.size()];
      run.test.duration_s = 10.0;
      run.test.releases = 2;
      run.test.seed = static_cast<std::uint64_t>(100 + i);
      const fs::path file = dir / ("rec" + std::to_string(i) + ".h5");
      if (!fs::exists(file))
        write_recording(file, synthesize_recording(virtual_campaign.beam, run.pd, run.test));
      out.campaign.recordings.push_back({file, ""});
    }
    out.settings.gain_m_per_v = virtual_campaign.calibration_gain_m_per_v;
    out.settings.beam = BeamModel(virtual_campaign.beam);
    return out;
  }();
  return s;
}

void BM_Reduce48Recordings(benchmark::State& state) {
  const Setup& s = setup();
  for (auto _ : state) {
    auto results = reduce_campaign(s.campaign, s.settings, static_cast<int>(state.range(0)));
    benchmark::DoNotOptimize(results.data());
  }
}

}  // namespace

BENCHMARK(BM_Reduce48Recordings)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

BENCHMARK_MAIN();
