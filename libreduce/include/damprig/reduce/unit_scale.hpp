// Records worked on at unit scale. Spectra, envelopes, energies and least squares square a record
// and stop on absolute tolerances, so their results would depend on the record's unit (a decay of
// 1e-9 would come out 1.2 % off in zeta, one of 1e+-200 would not be found). Scaling by a power of
// two is exact: the analysis sees the same digits at an order-one scale, and its amplitudes are
// scaled back with the same exponent.
#pragma once

#include <span>
#include <vector>

namespace damprig::reduce {

// The e with max |x| 2^-e in [0.5, 1); 0 for a record of zeros (or an empty one).
int unit_exponent(std::span<const double> x);

// x 2^e, sample by sample (exact unless it leaves the range of a double).
std::vector<double> scaled_by_power_of_two(std::span<const double> x, int e);

}  // namespace damprig::reduce
