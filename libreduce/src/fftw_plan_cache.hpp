// Private: a thread-safe cache of FFTW plans, keyed by kind, length and memory alignment.
//
// FFTW's planner must not run concurrently; executing a plan with the new-array interface is safe
// from any thread as long as the arrays have the alignment the plan was made for. Plans are made
// with FFTW_ESTIMATE, which never touches the arrays it is given, so the caller's arrays serve for
// planning.
#pragma once

#include <fftw3.h>

#include <cstddef>

namespace damprig::reduce::detail {

// Plan for a forward real-to-complex transform of length n from `in` to `out` (out of place).
fftw_plan real_to_complex_plan(std::size_t n, double* in, fftw_complex* out);

// Plan for a backward (inverse, unnormalised) complex transform of length n in place.
fftw_plan complex_backward_in_place_plan(std::size_t n, fftw_complex* data);

// Plan for a forward complex transform of length n in place.
fftw_plan complex_forward_in_place_plan(std::size_t n, fftw_complex* data);

}  // namespace damprig::reduce::detail
