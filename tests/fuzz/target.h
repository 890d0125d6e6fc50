// One fuzz target: built as libFuzzer's LLVMFuzzerTestOneInput in the fuzz
// build (clang, -fsanitize=fuzzer,address,undefined: tools/holdfast fuzz),
// and as a plain function in the normal build, where
// holdfast_fuzz_corpus_test runs every file of tests/fuzz/corpus/<target>/
// through it (the seeds and every crash the fuzzer found: its regression
// tests).
#pragma once

#include <cstddef>
#include <cstdint>

#ifdef HOLDFAST_LIBFUZZER
#define HOLDFAST_FUZZ_TARGET(name) extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
#else
#define HOLDFAST_FUZZ_TARGET(name) int holdfastFuzz_##name(const uint8_t* data, size_t size)
#endif

int holdfastFuzz_log_reader(const uint8_t* data, size_t size);
int holdfastFuzz_config(const uint8_t* data, size_t size);
int holdfastFuzz_cli(const uint8_t* data, size_t size);
int holdfastFuzz_sample(const uint8_t* data, size_t size);
