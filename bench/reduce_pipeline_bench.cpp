// HVD with 3 components on 10^6 samples, and the free-decay analysis of a 20 s, 5 kHz record
// (processing only; file parsing is timed on its own).
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>

#include "damprig/reduce/analytic_signal.hpp"
#include "damprig/reduce/free_decay.hpp"
#include "damprig/reduce/hvd.hpp"
#include "damprig/reduce/signal_table.hpp"

namespace {

constexpr double kPi = std::numbers::pi;

std::vector<double> three_tones(std::size_t n, double fs) {
  std::vector<double> x(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / fs;
    x[k] = std::cos(2 * kPi * 10 * t) + 0.4 * std::cos(2 * kPi * 31 * t) +
           0.15 * std::cos(2 * kPi * 77 * t);
  }
  return x;
}

std::vector<double> rig_decay(double fs, double duration_s) {
  const auto n = static_cast<std::size_t>(fs * duration_s);
  const double wn = 2 * kPi * 15.0, zeta = 0.02, wd = wn * std::sqrt(1 - zeta * zeta);
  std::mt19937_64 generator(3);
  std::normal_distribution<double> noise(0.0, 5e-6);
  std::vector<double> x(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / fs;
    const double after = std::max(0.0, t - 1.0);
    const double decay = t < 1.0
                             ? 2e-3
                             : 2e-3 * std::exp(-zeta * wn * after) *
                                   (std::cos(wd * after) + zeta * wn / wd * std::sin(wd * after));
    x[k] = decay + 4e-5 * std::cos(2 * kPi * 5 * t) + 1.5e-5 * std::cos(2 * kPi * 10 * t) +
           noise(generator);
  }
  return x;
}

void BM_AnalyticSignal1e6(benchmark::State& state) {
  const auto x = three_tones(1000000, 1000.0);
  damprig::reduce::analytic_signal(x, {damprig::reduce::EndTreatment::kMirror, 0});
  for (auto _ : state) {
    auto z = damprig::reduce::analytic_signal(x, {damprig::reduce::EndTreatment::kMirror, 0});
    benchmark::DoNotOptimize(z.data());
  }
}

void BM_Hvd3Components1e6(benchmark::State& state) {
  const auto x = three_tones(1000000, 1000.0);
  damprig::reduce::HvdOptions options;
  options.max_components = 3;
  options.cutoff_hz = 4.0;
  for (auto _ : state) {
    auto r = damprig::reduce::hvd(x, 1000.0, options);
    benchmark::DoNotOptimize(r.residual.data());
  }
}

// state.range(0): the cycle method (0 local fit, the default; 2 FREEVIB curves only).
void BM_FreeDecay20s5kHz(benchmark::State& state) {
  const auto x = rig_decay(5000.0, 20.0);
  damprig::reduce::FreeDecayOptions options;
  options.rotation_speed_rev_s = 5.0;
  options.cycle_method = static_cast<damprig::reduce::CycleMethod>(state.range(0));
  for (auto _ : state) {
    auto r = damprig::reduce::analyze_free_decay(x, 5000.0, 0.0, options);
    benchmark::DoNotOptimize(r.damping_ratio);
  }
}

void BM_ParseCsv20s5kHz(benchmark::State& state) {
  const auto x = rig_decay(5000.0, 20.0);
  const auto path = std::filesystem::temp_directory_path() / "damprig_bench_decay.csv";
  {
    std::ofstream out(path);
    out << "time_s,tip_displacement_m\n";
    char line[64];
    for (std::size_t k = 0; k < x.size(); ++k) {
      std::snprintf(line, sizeof line, "%.6f,%.6e\n", static_cast<double>(k) / 5000.0, x[k]);
      out << line;
    }
  }
  for (auto _ : state) {
    auto table = damprig::reduce::read_signal_table(path);
    benchmark::DoNotOptimize(table.columns.data());
  }
  std::filesystem::remove(path);
}

}  // namespace

BENCHMARK(BM_AnalyticSignal1e6)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Hvd3Components1e6)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FreeDecay20s5kHz)->Arg(0)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ParseCsv20s5kHz)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
