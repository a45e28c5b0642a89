// Coverage of the per-cycle standard errors (docs/algorithms.md, docs/performance.md): viscous
// decays of known zeta and f_n with white noise (tests/support), independent in their noise seeds,
// over a grid of damping ratios, frequencies and noise levels, each analysed by analyze_free_decay
// with every cycle method. Per method and quantity it counts the points whose stated 1 sigma and
// 2 sigma hold the truth. Not a speed benchmark: run it as `build/bench/cycle_error_coverage`.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "damprig/reduce/free_decay.hpp"
#include "support/synthetic_signals.hpp"

namespace {

using damprig::reduce::CycleMethod;

struct Coverage {
  int points = 0, within_1 = 0, within_2 = 0;
  void add(double error, double sigma) {
    ++points;
    within_1 += std::abs(error) <= sigma;
    within_2 += std::abs(error) <= 2.0 * sigma;
  }
  void print(const char* method, const char* quantity, int decays) const {
    if (points == 0) {
      std::printf("| %s | %s | %d | 0 | - | - |\n", method, quantity, decays);
      return;
    }
    std::printf("| %s | %s | %d | %d | %.1f %% | %.1f %% |\n",
                method,
                quantity,
                decays,
                points,
                100.0 * within_1 / points,
                100.0 * within_2 / points);
  }
};

}  // namespace

int main() {
  struct Method {
    const char* name;
    CycleMethod method;
  };
  const Method methods[] = {{"local-fit", CycleMethod::kLocalFit},
                            {"crests", CycleMethod::kCrests},
                            {"freevib", CycleMethod::kFreevib}};
  const double dampings[] = {0.005, 0.01, 0.02, 0.04};
  const double frequencies[] = {12.0, 25.0, 60.0};
  const double noises[] = {0.002, 0.01, 0.03};  // of the release amplitude 1
  constexpr int kRepeats = 2;
  std::printf("| cycle method | quantity | decays | points | within 1 sigma | within 2 sigma |\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (const Method& m : methods) {
    Coverage zeta, frequency;
    int decays = 0;
    std::uint64_t seed = 1;
    for (double z : dampings) {
      for (double f : frequencies) {
        for (double noise : noises) {
          for (int k = 0; k < kRepeats; ++k) {
            damprig::testing::KnownDecaySetup setup;
            setup.frequency_hz = f;
            setup.viscous_damping_ratio = [z](double) { return z; };
            setup.noise = noise;
            setup.seed = seed++;
            // Long enough to reach the noise floor (the decay to 1e-3 of its release amplitude).
            setup.duration_s = std::min(20.0, 0.3 + 7.0 / (2.0 * std::numbers::pi * f * z));
            const auto d = damprig::testing::known_decay(setup);
            damprig::reduce::FreeDecayOptions options;
            options.cycle_method = m.method;
            const auto r = damprig::reduce::analyze_free_decay(d.x, d.sample_rate_hz, 0.0, options);
            ++decays;
            for (const auto& c : r.per_cycle) {
              if (std::isfinite(c.damping_ratio_std_error))
                zeta.add(c.damping_ratio - z, c.damping_ratio_std_error);
              if (std::isfinite(c.natural_frequency_std_error_hz))
                frequency.add(c.natural_frequency_hz - f, c.natural_frequency_std_error_hz);
            }
          }
        }
      }
    }
    zeta.print(m.name, "zeta", decays);
    frequency.print(m.name, "f_n", decays);
  }
  return 0;
}
