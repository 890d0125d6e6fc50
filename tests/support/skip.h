// Named skips. A test that cannot run here says which of the reasons in
// tests/allowed-skips.txt applies:
//   HOLDFAST_SKIP("netns-no-root", "network namespaces need root");
// ctest counts a test as skipped only when its output carries
// "HOLDFAST_SKIP(" (tests/CMakeLists.txt), so a fixture whose set-up failed,
// which gtest prints as "[  SKIPPED ]", is reported as the failure it is;
// `tools/holdfast test` then fails on any name not on the list.
#pragma once

#include <gtest/gtest.h>

#define HOLDFAST_SKIP(name, why) GTEST_SKIP() << "HOLDFAST_SKIP(" name "): " << why
