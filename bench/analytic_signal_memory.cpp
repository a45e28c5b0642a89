// Peak extra memory of one analytic_signal() call on a record of N samples: the rise of the
// process's resident high-water mark (VmHWM) over the call, planning included, divided by N. Usage:
// analytic_signal_memory N
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>

#include "damprig/reduce/analytic_signal.hpp"

namespace {

long high_water_kib() {
  std::ifstream status("/proc/self/status");
  std::string key;
  long value = 0;
  while (status >> key) {
    if (key == "VmHWM:") {
      status >> value;
      return value;
    }
    status.ignore(1 << 12, '\n');
  }
  return -1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: analytic_signal_memory N\n");
    return 1;
  }
  const auto n = static_cast<std::size_t>(std::strtoull(argv[1], nullptr, 10));
  std::vector<double> x(n);
  std::mt19937_64 generator(1);
  std::normal_distribution<double> normal;
  for (double& v : x) v = normal(generator);
  const long before = high_water_kib();
  const auto z = damprig::reduce::analytic_signal(x);
  const long after = high_water_kib();
  const double extra_bytes = static_cast<double>(after - before) * 1024.0;
  std::printf("{\"n\": %zu, \"extra_bytes\": %.0f, \"bytes_per_sample\": %.2f, \"check\": %g}\n",
              n,
              extra_bytes,
              extra_bytes / static_cast<double>(n),
              z[n / 2].real());
  return 0;
}
