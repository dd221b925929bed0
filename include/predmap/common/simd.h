#pragma once
/// \file simd.h
/// \brief PREDMAP_SIMD_CLONES: compiles a hot grid kernel twice, for the x86-64 baseline
/// (SSE2) and for x86-64-v3 (AVX2 + FMA), and picks one at load time from the CPU. The
/// library stays portable (no -march flag) and still uses the wide vectors where they are.
/// Define PREDMAP_NO_SIMD_CLONES to compile the baseline only.

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(PREDMAP_NO_SIMD_CLONES)
#define PREDMAP_SIMD_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define PREDMAP_SIMD_CLONES
#endif
