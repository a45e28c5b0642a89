// Analytic signal for the lengths of the comparison with scipy.signal.hilbert (plans warm, as in a
// campaign where every record has the same length).
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "damprig/reduce/analytic_signal.hpp"

namespace {

std::vector<double> record(std::size_t n) {
  std::mt19937_64 generator(1);
  std::normal_distribution<double> normal;
  std::vector<double> x(n);
  for (double& v : x) v = normal(generator);
  return x;
}

void BM_AnalyticSignal(benchmark::State& state) {
  const auto x = record(static_cast<std::size_t>(state.range(0)));
  damprig::reduce::analytic_signal(x);  // plan once, outside the timing
  for (auto _ : state) {
    auto z = damprig::reduce::analytic_signal(x);
    benchmark::DoNotOptimize(z.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * state.range(0));
}

}  // namespace

BENCHMARK(BM_AnalyticSignal)
    ->Arg(1 << 16)
    ->Arg(1000000)
    ->Arg(1000003)
    ->Arg(1 << 24)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

BENCHMARK_MAIN();
