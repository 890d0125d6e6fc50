# Cross-building Holdfast for arm64 (issue #15; tools/holdfast package --arch arm64).
# Debian's aarch64-linux-gnu-g++ (crossbuild-essential-arm64) against an arm64
# Debian 12 root that holds the -dev packages (HOLDFAST_ARM64_ROOT, made by
# mmdebstrap). Code generators run on this machine: fastddsgen (Java) and
# protoc, whose version is the root's (both are Debian 12's 3.21.12).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

# try_compile projects include this file again: hand them the root.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES HOLDFAST_ARM64_ROOT)
if(NOT HOLDFAST_ARM64_ROOT)
  message(FATAL_ERROR "HOLDFAST_ARM64_ROOT: give the arm64 build root (-DHOLDFAST_ARM64_ROOT=DIR)")
endif()
set(CMAKE_SYSROOT ${HOLDFAST_ARM64_ROOT})
set(CMAKE_FIND_ROOT_PATH ${HOLDFAST_ARM64_ROOT})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
# The host's protoc (the root's is an arm64 binary).
set(Protobuf_PROTOC_EXECUTABLE /usr/bin/protoc CACHE FILEPATH "protoc of the build machine")
set(ENV{PKG_CONFIG_SYSROOT_DIR} ${HOLDFAST_ARM64_ROOT})
set(ENV{PKG_CONFIG_LIBDIR} ${HOLDFAST_ARM64_ROOT}/usr/lib/aarch64-linux-gnu/pkgconfig:${HOLDFAST_ARM64_ROOT}/usr/share/pkgconfig)
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64-static -L ${HOLDFAST_ARM64_ROOT})
