// Links against the installed damprig::reduce and checks one identity: |analytic(cos)| = 1.
#include <cmath>
#include <cstdio>
#include <damprig/reduce/analytic_signal.hpp>
#include <numbers>
#include <vector>

int main() {
  std::vector<double> x(64);
  for (std::size_t k = 0; k < x.size(); ++k)
    x[k] = std::cos(2.0 * std::numbers::pi * 4.0 * static_cast<double>(k) / 64.0);
  const auto amplitude =
      damprig::reduce::instantaneous_amplitude(damprig::reduce::analytic_signal(x));
  for (double a : amplitude) {
    if (std::abs(a - 1.0) > 1e-12) {
      std::printf("consumer: wrong amplitude %g\n", a);
      return 1;
    }
  }
  std::printf("consumer: damprig::reduce found and working\n");
  return 0;
}
