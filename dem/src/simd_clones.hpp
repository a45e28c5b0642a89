// The DEM step's hot functions, compiled twice: for any x86-64 (SSE2, two doubles a vector) and for
// x86-64-v3 (AVX2, four), the loader choosing the one this processor runs (GCC's target_clones, an
// ifunc). The contact blocks' loops then do four contacts at a time where the processor allows.
// Both versions compute the same bits: no operation is contracted into a fused multiply-add
// (-ffp-contract=off, damprig_target_options), the vector square roots and divisions round as the
// scalar ones do, and the blocks' reductions are counts of 0 and 1. CMake's
// DAMPRIG_SIMD_DISPATCH=OFF (or DAMPRIG_NATIVE_ARCH, which compiles everything for this processor)
// leaves the one version.
#pragma once

#if defined(DAMPRIG_SIMD_DISPATCH) && defined(__x86_64__) && defined(__GNUC__) && \
    !defined(__clang__)
#define DAMPRIG_SIMD_CLONES __attribute__((target_clones("default", "arch=x86-64-v3")))
#else
#define DAMPRIG_SIMD_CLONES
#endif
