// Accuracy of the per-cycle estimators at a decay's edges (docs/algorithms.md): decays of known
// zeta(A) and f_n(A) from tests/support, each analysed by analyze_free_decay with every cycle
// method. Prints, per case and method, the error of the release time, the first cycle reported, and
// the mean absolute relative error of zeta and f_n in the first two cycles, the interior and the
// last three cycles. Not a speed benchmark: run it as `build/bench/decay_edge_accuracy`.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include "damprig/reduce/free_decay.hpp"
#include "support/synthetic_signals.hpp"

namespace {

using damprig::reduce::CycleMethod;
using damprig::testing::KnownDecay;

struct Method {
  const char* name;
  CycleMethod method;
  double window_cycles;
};

struct Errors {
  double zeta = 0.0, f = 0.0;
  int count = 0;
  void add(double ez, double ef) {
    zeta += ez;
    f += ef;
    ++count;
  }
  std::string text() const {
    if (count == 0) return "    -   /   -  ";
    char buffer[64];
    std::snprintf(
        buffer, sizeof buffer, "%5.1f %% / %5.2f %%", 100.0 * zeta / count, 100.0 * f / count);
    return buffer;
  }
};

void report(const char* case_name, const KnownDecay& d, const Method& m) {
  damprig::reduce::FreeDecayOptions options;
  options.cycle_method = m.method;
  options.window_cycles = m.window_cycles;
  options.trim_cycles = 1;  // as the rig pipeline runs FREEVIB
  const auto r = damprig::reduce::analyze_free_decay(d.x, d.sample_rate_hz, 0.0, options);
  const double period = 1.0 / d.natural_frequency_hz(0.0);
  Errors first, interior, last;
  const std::size_t n = r.per_cycle.size();
  for (std::size_t i = 0; i < n; ++i) {
    const auto& c = r.per_cycle[i];
    const double ez = std::abs(c.damping_ratio / d.damping_ratio(c.amplitude) - 1.0);
    const double ef = std::abs(c.natural_frequency_hz / d.natural_frequency_hz(c.amplitude) - 1.0);
    if (std::getenv("DUMP") != nullptr && std::string(std::getenv("DUMP")) == m.name)
      std::printf("%zu %.4f A=%.4f z=%.5f zt=%.5f f=%.4f ft=%.4f\n",
                  c.cycle,
                  c.time_s,
                  c.amplitude,
                  c.damping_ratio,
                  d.damping_ratio(c.amplitude),
                  c.natural_frequency_hz,
                  d.natural_frequency_hz(c.amplitude));
    if (c.cycle < 2) {
      first.add(ez, ef);
    } else if (i + 3 >= n) {
      last.add(ez, ef);
    } else {
      interior.add(ez, ef);
    }
  }
  const double first_cycle = n > 0 ? (r.per_cycle.front().time_s - d.release_time_s) / period - 0.5
                                   : std::numeric_limits<double>::quiet_NaN();
  const double last_amplitude =
      n > 0 ? r.per_cycle.back().amplitude : std::numeric_limits<double>::quiet_NaN();
  std::printf("| %s | %s | %+.3f | %.1f | %s | %s | %s | %.3g |\n",
              case_name,
              m.name,
              (r.start_time_s - d.release_time_s) / period,
              first_cycle,
              first.text().c_str(),
              interior.text().c_str(),
              last.text().c_str(),
              last_amplitude);
}

}  // namespace

int main() {
  const std::vector<Method> methods = {{"FREEVIB (HVD), trim 1", CycleMethod::kFreevib, 0.0},
                                       {"crests", CycleMethod::kCrests, 0.0},
                                       {"local fit, 1 period", CycleMethod::kLocalFit, 1.0},
                                       {"local fit, 1.5 periods", CycleMethod::kLocalFit, 1.5},
                                       {"local fit, 2 periods", CycleMethod::kLocalFit, 2.0}};
  auto viscous = damprig::testing::KnownDecaySetup{};
  viscous.viscous_damping_ratio = [](double) { return 0.01; };
  viscous.noise = 1e-3;
  auto zone = damprig::testing::high_damping_zone_setup();
  zone.noise = 1e-3;
  auto coulomb = damprig::testing::KnownDecaySetup{};
  coulomb.viscous_damping_ratio = [](double) { return 0.002; };
  coulomb.friction_over_stiffness = 4e-3;
  coulomb.noise = 2e-4;
  auto zone_no_hold = zone;
  zone_no_hold.hold_s = 0.0;
  struct Case {
    const char* name;
    damprig::testing::KnownDecaySetup setup;
  };
  const std::vector<Case> cases = {{"viscous zeta 0.01, hold 0.2 s", viscous},
                                   {"high-damping zone, hold 0.2 s", zone},
                                   {"high-damping zone, no hold", zone_no_hold},
                                   {"Coulomb F/k 4e-3 + zeta 0.002", coulomb}};
  std::printf(
      "| case | method | release error [periods] | first point [cycle] | first two cycles: "
      "zeta / f_n error | interior | last three | last A |\n|---|---|---|---|---|---|---|---|\n");
  for (const Case& c : cases) {
    const KnownDecay d = damprig::testing::known_decay(c.setup);
    for (const Method& m : methods) report(c.name, d, m);
  }
  return 0;
}
