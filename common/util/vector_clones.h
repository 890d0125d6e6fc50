#pragma once
// HOLDFAST_VECTOR_CLONES: the solver's hot functions compiled three times
// on amd64, for AVX-512, for AVX2 and for the baseline (SSE2), the one to
// run chosen once by the CPU at load time (GCC's target_clones, an ifunc),
// with everything they call in their file inlined into each version
// (flatten) so that the wider vectors reach the loops (issue #14).
//
// The arithmetic is the same in every version: Eigen's own vectorisation
// stays off (HOLDFAST_EIGEN_VECTORIZE, issue #15) and -ffp-contract=off
// forbids fused multiply-adds, so what vectorises is the compiler's, which
// never regroups a floating-point sum (no -ffast-math): each lane computes
// what the scalar code would, at any width. The versions compute the same
// bits. (glibc's sin, cos and tan do not: it picks FMA code for them on
// CPUs with FMA and AVX2, whose last bit differs now and then from its SSE2
// code's; docs/controllers.md.) The check:
// VectorClones.EveryVersionComputesTheSameTrajectory
// (tests/sim/same_bits_on_every_cpu.py runs sim natively and under
// qemu-x86_64 as a CPU with AVX2 and one without AVX); a clone compiled with
// fused multiply-adds fails it.
//
// Elsewhere (arm64: GCC 12 has no target_clones there; clang) it is empty,
// and -DHOLDFAST_NO_VECTOR_CLONES in CXXFLAGS builds the one baseline
// version (the digits are the same either way).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(HOLDFAST_NO_VECTOR_CLONES)
#define HOLDFAST_VECTOR_CLONES __attribute__((target_clones("avx512f", "avx2", "default"), flatten))
#else
#define HOLDFAST_VECTOR_CLONES
#endif
