# The libFuzzer harnesses (issue #16). Included by the top level only with
# -DHOLDFAST_FUZZ=ON and clang, which then instruments every library with
# -fsanitize=fuzzer-no-link,address,undefined: `tools/holdfast fuzz` makes
# that build in build-fuzz/ and runs them. In the normal build the same
# sources are the corpus regression test (tests/CMakeLists.txt).
set(HOLDFAST_FUZZ_TARGETS log_reader config cli sample)
foreach(t ${HOLDFAST_FUZZ_TARGETS})
  add_executable(fuzz_${t} ${t}_fuzz.cpp)
  target_compile_definitions(fuzz_${t} PRIVATE HOLDFAST_LIBFUZZER)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_log_reader PRIVATE holdfast_logdata holdfast_sim)
target_link_libraries(fuzz_config PRIVATE holdfast_sim holdfast_config)
target_link_libraries(fuzz_cli PRIVATE holdfast_cli_lib)
target_link_libraries(fuzz_sample PRIVATE holdfast_service holdfast_transport holdfast_telemetry)
add_custom_target(fuzz_all DEPENDS fuzz_log_reader fuzz_config fuzz_cli fuzz_sample)
