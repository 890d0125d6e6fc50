cmake_minimum_required(VERSION 3.25)
project(holdfast VERSION 0.1.0 LANGUAGES C CXX)

# Release by default: the controller's timing figures only mean something optimised.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# No fused multiply-add contraction on any architecture (issue #15): the
# arm64 build computes the same loop as the amd64 one (x86-64's baseline has
# no FMA; aarch64's compilers contract a*b+c by default).
add_compile_options(-ffp-contract=off)
# Eigen's explicit vectorisation differs by architecture where -ffp-contract
# cannot reach: its NEON pmadd and its aarch64 matrix-product kernel
# (GeneralBlockPanelKernel) are fused multiply-adds (vfmaq_f64), SSE2's are a
# multiply and an add. Scalar Eigen on both gives the same bits (issue #15,
# deploy/debian/arm64-compare.py); bench/results.md has what it costs.
option(HOLDFAST_EIGEN_VECTORIZE "Let Eigen vectorise (amd64 and arm64 then differ in the last bits)" OFF)
if(NOT HOLDFAST_EIGEN_VECTORIZE)
  add_compile_definitions(EIGEN_DONT_VECTORIZE)
endif()
# Debian's hardening: full RELRO with immediate binding (lintian hardening-no-bindnow).
add_link_options(LINKER:-z,relro LINKER:-z,now)
# Record only the shared libraries a binary calls: the ones that call no
# ceres::Solve load none of Ceres's sparse solvers' 15 libraries (issue #14,
# common/control/problem_backend.h), holdfast-cli no Fast DDS (cli/dds_cli.h).
add_link_options(LINKER:--as-needed)
# ccache, where installed (tools/holdfast setup installs it): a clean clone
# rebuilds from the cache outside the checkout (~/.cache/ccache). The paths
# it hashes are relative to the checkout (base_dir) and the build directory
# is not hashed, so another clone's objects serve; set here, so that
# `cmake --build` by hand keys the same way as tools/holdfast.
option(HOLDFAST_CCACHE "Compile through ccache when it is installed" ON)
find_program(HOLDFAST_CCACHE_PROGRAM ccache)
if(HOLDFAST_CCACHE AND HOLDFAST_CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(holdfast_launcher ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${PROJECT_SOURCE_DIR} CCACHE_NOHASHDIR=true
      ${HOLDFAST_CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${holdfast_launcher})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${holdfast_launcher})
endif()
# The tests (and gtest, benchmark) are not built for a cross-built package.
option(HOLDFAST_TESTS "Build the test suite" ON)

# Warnings are per target (holdfast_warnings), never global, so third-party
# headers included as SYSTEM stay quiet and our own code stays clean.
add_library(holdfast_warnings INTERFACE)
target_compile_options(holdfast_warnings INTERFACE -Wall -Wextra -Wpedantic)
# GCC 12 at -O3 reports -Wmaybe-uninitialized inside Eigen's vectorised
# kernels for dynamic-size matrices with a fixed maximum size (our stack-only
# ThrustVec): the unused tail of the fixed storage. False positives; off.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(holdfast_warnings INTERFACE -Wno-maybe-uninitialized)
endif()

# The fuzz build (issue #16; tools/holdfast fuzz makes it in build-fuzz/):
# clang, and every library instrumented for libFuzzer with AddressSanitizer
# and UndefinedBehaviorSanitizer. Only the harnesses of tests/fuzz are built.
option(HOLDFAST_FUZZ "Build the libFuzzer harnesses (clang)" OFF)
if(HOLDFAST_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "HOLDFAST_FUZZ needs clang (CXX=clang++), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -gline-tables-only)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Protobuf REQUIRED)

if(HOLDFAST_TESTS)
  enable_testing()
  include(GoogleTest)
  find_package(GTest REQUIRED)
endif()

add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(services)
if(HOLDFAST_FUZZ)
  add_subdirectory(tests/fuzz)
else()
  if(HOLDFAST_TESTS)
    add_subdirectory(tests)
  endif()
  add_subdirectory(deploy/debian)
endif()
