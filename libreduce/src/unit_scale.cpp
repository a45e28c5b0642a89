#include "damprig/reduce/unit_scale.hpp"

#include <algorithm>
#include <cmath>

namespace damprig::reduce {

int unit_exponent(std::span<const double> x) {
  double peak = 0.0;
  for (const double v : x) peak = std::max(peak, std::abs(v));
  return peak > 0.0 && std::isfinite(peak) ? std::ilogb(peak) + 1 : 0;
}

std::vector<double> scaled_by_power_of_two(std::span<const double> x, int e) {
  std::vector<double> out(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) out[k] = std::ldexp(x[k], e);
  return out;
}

}  // namespace damprig::reduce
