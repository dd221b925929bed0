#pragma once
/// \file simd.h
/// \brief PREDMAP_SIMD_CLONES: compiles a hot grid kernel three times, for the x86-64
/// baseline (SSE2), for x86-64-v3 (AVX2 + FMA) and for x86-64-v4 (AVX-512), and picks one at
/// load time from the CPU. The library stays portable (no -march flag) and still uses the
/// wide vectors where they are. PREDMAP_SIMD_CLONES_AVX2 stops at x86-64-v3, for kernels whose
/// AVX-512 version measured slower (the edge distance's). Every clone computes the same
/// values: the kernels are element-wise or integer, and no floating-point reduction is
/// reordered (a build with and one without the x86-64-v4 clones gave the same outputs,
/// docs/results.md, session 26). Define PREDMAP_NO_SIMD_CLONES to compile the baseline only,
/// or PREDMAP_NO_AVX512_CLONES to stop every kernel at x86-64-v3: on an AVX-512 machine the
/// build then runs what an AVX2-only CPU (most Intel desktop and embedded parts) runs, so
/// that those clones can be measured too.

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(PREDMAP_NO_SIMD_CLONES)
#define PREDMAP_SIMD_CLONES_AVX2 __attribute__((target_clones("arch=x86-64-v3", "default")))
#ifdef PREDMAP_NO_AVX512_CLONES
#define PREDMAP_SIMD_CLONES PREDMAP_SIMD_CLONES_AVX2
#else
#define PREDMAP_SIMD_CLONES \
  __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#endif
#else
#define PREDMAP_SIMD_CLONES
#define PREDMAP_SIMD_CLONES_AVX2
#endif
