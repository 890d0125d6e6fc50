#pragma once
// HOLDFAST_VECTOR_CLONES: the solver's hot functions compiled twice on
// amd64, for AVX2 and for the baseline (SSE2), the one to run chosen once
// by the CPU at load time (GCC's target_clones, an ifunc), with everything
// they call in their file inlined into each version (flatten) so that the
// wider vectors reach the loops (issue #14).
//
// The arithmetic is the same in both: Eigen's own vectorisation stays off
// (HOLDFAST_EIGEN_VECTORIZE, issue #15) and -ffp-contract=off forbids fused
// multiply-adds, so what vectorises is the compiler's, which never regroups
// a floating-point sum (no -ffast-math): each lane computes what the scalar
// code would, at any width. An AVX2 machine, an older amd64 one and an
// arm64 vehicle compute the same bits (`tools/holdfast bench` and
// docs/controllers.md show the check, the baseline run under qemu-x86_64
// with a CPU without AVX).
//
// Elsewhere (arm64: GCC 12 has no target_clones there; clang) it is empty.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(HOLDFAST_NO_VECTOR_CLONES)
#define HOLDFAST_VECTOR_CLONES __attribute__((target_clones("avx512f", "avx2", "default"), flatten))
#else
#define HOLDFAST_VECTOR_CLONES
#endif
