// Every file of tests/fuzz/corpus/<target>/ through its fuzz target, in the
// normal build: the seeds, and every input the fuzzer found a crash, a hang
// or a leak with (named crash-*, timeout-*, leak-*, oom-*), which stay there
// as regression tests once fixed.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "tests/fuzz/target.h"

namespace {

using Target = int (*)(const uint8_t*, size_t);

// The config target is also seeded with the shipped profiles (as
// `tools/holdfast fuzz config` is).
std::vector<std::filesystem::path> corpus(const std::string& target) {
  std::vector<std::filesystem::path> files;
  const std::filesystem::path src(HOLDFAST_SOURCE_DIR);
  std::vector<std::filesystem::path> dirs{src / "tests/fuzz/corpus" / target};
  if (target == "config") dirs.push_back(src / "deploy/config");
  for (const auto& dir : dirs) {
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
      if (e.is_regular_file()) files.push_back(e.path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

void runCorpus(const std::string& target, Target fn) {
  const auto files = corpus(target);
  ASSERT_FALSE(files.empty()) << "tests/fuzz/corpus/" << target << " has no inputs";
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    SCOPED_TRACE(f.filename().string());
    EXPECT_EQ(fn(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()), 0);
  }
}

TEST(FuzzCorpus, LogReader) { runCorpus("log_reader", holdfastFuzz_log_reader); }
TEST(FuzzCorpus, Config) { runCorpus("config", holdfastFuzz_config); }
TEST(FuzzCorpus, Cli) { runCorpus("cli", holdfastFuzz_cli); }
TEST(FuzzCorpus, Sample) { runCorpus("sample", holdfastFuzz_sample); }

}  // namespace
