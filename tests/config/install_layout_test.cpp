// Where an installed Holdfast finds its data (issue #15): the same binaries
// read the source tree in build/ and share/holdfast once installed.
#include "common/util/install_layout.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <string>

namespace fs = std::filesystem;
using holdfast::util::dataPath;
using holdfast::util::Layout;
using holdfast::util::layoutFor;

namespace {

class InstallLayout : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("holdfast-layout-" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_ / "usr/lib/holdfast");
    fs::create_directories(root_ / "usr/share/holdfast/config");
    fs::create_directories(root_ / "src/build/bin");
  }
  void TearDown() override { fs::remove_all(root_); }
  fs::path root_;
};

TEST_F(InstallLayout, ABinaryInLibHoldfastReadsShareHoldfast) {
  const Layout l = layoutFor((root_ / "usr/lib/holdfast").string(), "/checkout", nullptr);
  ASSERT_TRUE(l.installed);
  const std::string share = (root_ / "usr/share/holdfast").string();
  EXPECT_EQ(l.data_dir, share);
  EXPECT_EQ(dataPath(l, "deploy/config/sasuv6.pbtxt"), share + "/config/sasuv6.pbtxt");
  EXPECT_EQ(dataPath(l, "deploy/config"), share + "/config");
  EXPECT_EQ(dataPath(l, "deploy/dds/sil.xml"), share + "/dds/sil.xml");
  EXPECT_EQ(dataPath(l, "services/station/web"), share + "/web");
  EXPECT_EQ(dataPath(l, "tools/plot_run.py"), share + "/tools/plot_run.py");
  // A prefix of a directory name is not that directory.
  EXPECT_EQ(dataPath(l, "deploy/configs/x"), share + "/deploy/configs/x");
}

TEST_F(InstallLayout, TheBuildTreeReadsItsCheckout) {
  const Layout l = layoutFor((root_ / "src/build/bin").string(), "/checkout", nullptr);
  EXPECT_FALSE(l.installed);
  EXPECT_EQ(dataPath(l, "deploy/dds/sil.xml"), "/checkout/deploy/dds/sil.xml");
  EXPECT_EQ(dataPath(l, "services/station/web"), "/checkout/services/station/web");
}

TEST_F(InstallLayout, LibHoldfastWithoutItsDataIsNotAnInstall) {
  fs::remove_all(root_ / "usr/share/holdfast");
  const Layout l = layoutFor((root_ / "usr/lib/holdfast").string(), "/checkout", nullptr);
  EXPECT_FALSE(l.installed);
  EXPECT_EQ(dataPath(l, "deploy/config"), "/checkout/deploy/config");
}

TEST_F(InstallLayout, HoldfastDataDirOverridesBoth) {
  const Layout l = layoutFor((root_ / "src/build/bin").string(), "/checkout", "/opt/hf/share");
  EXPECT_TRUE(l.installed);
  EXPECT_EQ(dataPath(l, "deploy/config/paper.pbtxt"), "/opt/hf/share/config/paper.pbtxt");
}

}  // namespace
