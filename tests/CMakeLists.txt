# Unit tests (label unit), integration tests that run real binaries (label
# integration), and slow ones (label slow).

function(holdfast_test name)
  cmake_parse_arguments(T "" "LABEL" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main holdfast_warnings)
  target_compile_definitions(${name} PRIVATE
    HOLDFAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    HOLDFAST_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  # Skipped only by a named skip (tests/support/skip.h): gtest's own
  # "[  SKIPPED ]" also marks the tests of a fixture whose set-up failed.
  gtest_discover_tests(${name} PROPERTIES LABELS ${T_LABEL} SKIP_REGULAR_EXPRESSION "HOLDFAST_SKIP[(]"
                       DISCOVERY_TIMEOUT 60)
endfunction()

holdfast_test(holdfast_model_test LABEL unit
  SOURCES model/dynamics_test.cpp model/allocation_test.cpp model/plant_test.cpp
          model/integrator_test.cpp model/bounds_test.cpp
          model/jacobian_test.cpp model/free_surface_test.cpp model/fixed_products_test.cpp
  LIBS holdfast_model)

holdfast_test(holdfast_config_test LABEL unit
  SOURCES config/loader_test.cpp config/check_test.cpp config/install_layout_test.cpp
  LIBS holdfast_config holdfast_util)

holdfast_test(holdfast_config_cli_test LABEL integration
  SOURCES config/config_cli_test.cpp
  LIBS holdfast_config)
add_dependencies(holdfast_config_cli_test holdfast_cli)

holdfast_test(holdfast_control_test LABEL unit
  SOURCES control/controller_test.cpp control/allocator_test.cpp
  LIBS holdfast_config holdfast_control holdfast_sim)

holdfast_test(holdfast_transport_test LABEL unit
  SOURCES transport/domain_test.cpp transport/notifier_test.cpp transport/fastdds_log_test.cpp
  LIBS holdfast_transport)

# Real Fast DDS participants in one process: the QoS profiles' promises.
holdfast_test(holdfast_transport_qos_test LABEL integration
  SOURCES transport/lockstep_qos_test.cpp
  LIBS holdfast_transport)
# Two processes alone in a network namespace: the real-time profile's samples
# go by shared memory, not UDP on loopback (issue #14).
add_test(NAME Transport.RealtimeSamplesTakeSharedMemory
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/transport/realtime_path_test.py ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(Transport.RealtimeSamplesTakeSharedMemory PROPERTIES LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 180)

holdfast_test(holdfast_nav_test LABEL unit
  SOURCES nav/nav_test.cpp
  LIBS holdfast_nav)

# Closed loops on the realistic sensors and T200 thrusters (in process, a few seconds each).
holdfast_test(holdfast_station_keeping_test LABEL unit
  SOURCES nav/station_keeping_test.cpp
  LIBS holdfast_sim)

holdfast_test(holdfast_ops_test LABEL unit
  SOURCES ops/setpoint_test.cpp ops/vehicle_mode_test.cpp ops/reference_model_test.cpp
          ops/vehicle_ops_test.cpp
  LIBS holdfast_control)

holdfast_test(holdfast_closed_loop_test LABEL unit
  SOURCES control/closed_loop_test.cpp control/mpc_riccati_test.cpp control/constrained_step_test.cpp
          sim/metrics_test.cpp
  LIBS holdfast_sim)

# Modes, failsafes and guidance (issue #12) on closed loops in process.
holdfast_test(holdfast_ops_closed_loop_test LABEL unit
  SOURCES sim/ops_closed_loop_test.cpp
  LIBS holdfast_sim)

holdfast_test(holdfast_sim_cli_test LABEL integration
  SOURCES sim/sim_cli_test.cpp
  LIBS holdfast_config)
add_dependencies(holdfast_sim_cli_test holdfast_cli)

# The log format and reader; the fuzzer (HOLDFAST_FUZZ_CASES=... for more).
holdfast_test(holdfast_telemetry_test LABEL unit
  SOURCES telemetry/telemetry_test.cpp telemetry/stage_times_test.cpp
  LIBS holdfast_logdata ${LCM_LIBRARY})
target_include_directories(holdfast_telemetry_test SYSTEM PRIVATE ${LCM_INCLUDE_DIR})
holdfast_test(holdfast_fuzz_test LABEL fuzz
  SOURCES telemetry/fuzz_test.cpp
  LIBS holdfast_logdata)

# The libFuzzer harnesses of tests/fuzz: their corpora (seeds and every
# crash found) through the same code in this build, as regression tests...
holdfast_test(holdfast_fuzz_corpus_test LABEL unit
  SOURCES fuzz/corpus_test.cpp fuzz/log_reader_fuzz.cpp fuzz/config_fuzz.cpp fuzz/cli_fuzz.cpp fuzz/sample_fuzz.cpp
  LIBS holdfast_cli_lib)
# ...and a short run of each under libFuzzer (clang, ASan, UBSan; build-fuzz/,
# made by the first test; 20 s each): a crash, a leak, an input slower than 10 s or a
# process over 1 GiB fails it. `tools/holdfast fuzz --seconds 600` for long runs.
set(HOLDFAST_FUZZ_SECONDS 20 CACHE STRING "seconds per fuzz target in the test suite")
add_test(NAME Fuzz.build COMMAND ${PROJECT_SOURCE_DIR}/tools/holdfast fuzz --build-only)
set_tests_properties(Fuzz.build PROPERTIES LABELS fuzz FIXTURES_SETUP fuzz_build TIMEOUT 3600)
foreach(t log_reader config cli sample)
  add_test(NAME Fuzz.${t} COMMAND ${PROJECT_SOURCE_DIR}/tools/holdfast fuzz ${t} --seconds ${HOLDFAST_FUZZ_SECONDS} --no-build)
  set_tests_properties(Fuzz.${t} PROPERTIES LABELS fuzz FIXTURES_REQUIRED fuzz_build TIMEOUT 600)
endforeach()

# Issue #16: the bad input that hung, wrote nothing with exit 0, or named nothing.
holdfast_test(holdfast_bad_input_test LABEL integration
  SOURCES telemetry/bad_input_test.cpp
  LIBS holdfast_telemetry holdfast_service)
add_dependencies(holdfast_bad_input_test holdfast_cli)

# holdfast log / replay on logs the real SIL writes.
holdfast_test(holdfast_log_cli_test LABEL integration
  SOURCES telemetry/log_cli_test.cpp
  LIBS holdfast_config holdfast_transport holdfast_telemetry holdfast_logdata)
add_dependencies(holdfast_log_cli_test holdfast_cli holdfast_plant holdfast_disturbance holdfast_controller
                 holdfast_allocator holdfast_logger)

# Benchmarks (not tests): run by `tools/holdfast bench`.
find_package(benchmark REQUIRED)
add_executable(holdfast_bench bench/control_bench.cpp)
target_link_libraries(holdfast_bench PRIVATE holdfast_sim benchmark::benchmark holdfast_warnings)
target_compile_definitions(holdfast_bench PRIVATE HOLDFAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                  HOLDFAST_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
# `tools/holdfast bench instructions` counts the instructions of the replays'
# solves under callgrind (Debian valgrind): the solver benchmarks switch its
# collection on around each solve (a few no-op instructions outside valgrind).
include(CheckIncludeFileCXX)
check_include_file_cxx(valgrind/callgrind.h HOLDFAST_HAVE_CALLGRIND)
if(HOLDFAST_HAVE_CALLGRIND)
  target_compile_definitions(holdfast_bench PRIVATE HOLDFAST_HAVE_CALLGRIND)
endif()
# Issue #14's peer benchmark: IPOPT (Debian coinor-libipopt-dev) on the same NLP.
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT IMPORTED_TARGET ipopt)
if(IPOPT_FOUND)
  target_sources(holdfast_bench PRIVATE bench/ipopt_peer.cpp)
  target_link_libraries(holdfast_bench PRIVATE PkgConfig::IPOPT)
  target_compile_definitions(holdfast_bench PRIVATE HOLDFAST_HAVE_IPOPT)
else()
  message(STATUS "IPOPT not found (coinor-libipopt-dev): holdfast_bench runs without the IPOPT peer")
endif()
add_executable(holdfast_bench_flood bench/flood_main.cpp)
target_link_libraries(holdfast_bench_flood PRIVATE holdfast_transport holdfast_warnings)
# The bare bus (issue #14): the SIL's traffic without its compute, on Fast DDS directly.
add_executable(holdfast_bench_bus bench/bus_main.cpp)
target_link_libraries(holdfast_bench_bus PRIVATE holdfast_transport holdfast_warnings)
add_test(NAME BareBus.EveryHopOfEveryStepIsAnsweredAndTimed
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/bench/bare_bus_test.py ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(BareBus.EveryHopOfEveryStepIsAnsweredAndTimed PROPERTIES LABELS integration TIMEOUT 180)

# The solver's CPU-specific versions (common/util/vector_clones.h) compute the
# same trajectory: natively and under qemu-x86_64 as a CPU with AVX2 and one
# without AVX (issue #14).
add_test(NAME VectorClones.EveryVersionComputesTheSameTrajectory
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/sim/same_bits_on_every_cpu.py ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(VectorClones.EveryVersionComputesTheSameTrajectory PROPERTIES LABELS slow SKIP_RETURN_CODE 77 TIMEOUT 1200)

holdfast_test(holdfast_slow_test LABEL slow
  SOURCES control/slow_test.cpp
  LIBS holdfast_sim)

add_executable(holdfast_test_inject sil/inject_main.cpp)
target_link_libraries(holdfast_test_inject PRIVATE holdfast_transport holdfast_warnings)

# Real processes over Fast DDS; run serially (ctest without -j).
holdfast_test(holdfast_sil_test LABEL integration
  SOURCES sil/sil_test.cpp sil/determinism_test.cpp sil/security_test.cpp
  LIBS holdfast_config holdfast_transport)
add_dependencies(holdfast_sil_test holdfast_cli holdfast_plant holdfast_disturbance holdfast_controller
                 holdfast_allocator holdfast_navigator holdfast_logger holdfast_test_inject)

# holdfast setpoint / monitor against a real-time SIL on this machine.
holdfast_test(holdfast_operator_test LABEL integration
  SOURCES sil/operator_test.cpp sil/modes_test.cpp
  LIBS holdfast_config holdfast_transport)
add_dependencies(holdfast_operator_test holdfast_cli holdfast_plant holdfast_disturbance holdfast_controller
                 holdfast_allocator holdfast_navigator holdfast_logger)

# The station's pure parts: the Foxglove frames, the token, the echo rules.
holdfast_test(holdfast_station_unit_test LABEL unit
  SOURCES station/station_unit_test.cpp
  LIBS holdfast_station_lib)

# The station with real clients: its API, headless Chromium (puppeteer-core)
# and Foxglove's own protocol client (tests/web, from npm).
holdfast_test(holdfast_station_test LABEL integration
  SOURCES station/station_test.cpp
  LIBS holdfast_station_lib holdfast_config holdfast_transport)
add_dependencies(holdfast_station_test holdfast_cli holdfast_station holdfast_plant holdfast_disturbance holdfast_controller
                 holdfast_allocator holdfast_navigator holdfast_logger holdfast_link)

# The two-host rig: vehicle and topside in two network namespaces over a
# degraded veth link (deploy/netns/split-test; label netns). Exit 77, when
# namespaces cannot be made (not root), is reported as skipped.
foreach(mode plain secure)
  set(args --bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} --out ${CMAKE_BINARY_DIR}/split-test-${mode})
  if(mode STREQUAL "secure")
    list(APPEND args --secure)
  endif()
  add_test(NAME SplitTest.${mode} COMMAND ${PROJECT_SOURCE_DIR}/deploy/netns/split-test ${args})
  set_tests_properties(SplitTest.${mode} PROPERTIES LABELS netns SKIP_RETURN_CODE 77 RUN_SERIAL TRUE TIMEOUT 1500)
endforeach()

# The Debian package (issue #15): tools/holdfast package (CPack, lintian),
# then deploy/debian/install-test installs it in a fresh Debian 12 root
# (mmdebstrap) and runs holdfast sil there. Root and Debian's archive are
# needed: without them it exits 77 (skipped, named). Label package.
add_test(NAME Package.install
  COMMAND sh -c "'${PROJECT_SOURCE_DIR}/tools/holdfast' package && '${PROJECT_SOURCE_DIR}/deploy/debian/install-test' --deb '${CMAKE_BINARY_DIR}/packages'")
set_tests_properties(Package.install PROPERTIES LABELS "package;slow" SKIP_RETURN_CODE 77 RUN_SERIAL TRUE TIMEOUT 2400
  ENVIRONMENT "HOLDFAST_BUILD_DIR=${CMAKE_BINARY_DIR}")
