#include "common/util/install_layout.h"

#include <unistd.h>

#include <array>
#include <cstdlib>
#include <filesystem>
#include <utility>

namespace holdfast::util {
namespace {

namespace fs = std::filesystem;

// Source-tree directory -> installed directory under share/holdfast.
// What deploy/debian/CMakeLists.txt installs there.
constexpr std::array<std::pair<const char*, const char*>, 4> kInstalledDirs{{
    {"deploy/config", "config"},
    {"deploy/dds", "dds"},
    {"services/station/web", "web"},
    {"tools", "tools"},
}};

bool isDirectory(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

}  // namespace

Layout layoutFor(const std::string& exe_dir, const std::string& source_dir, const char* data_dir_env) {
  Layout l;
  l.source_dir = source_dir;
  l.data_dir = source_dir;
  if (data_dir_env != nullptr && *data_dir_env != '\0') {
    l.installed = true;
    l.data_dir = data_dir_env;
    return l;
  }
  const fs::path exe = fs::path(exe_dir).lexically_normal();
  const fs::path libdir = exe.filename().empty() ? exe.parent_path() : exe;
  if (libdir.filename() == "holdfast" && libdir.parent_path().filename() == "lib") {
    const fs::path share = libdir.parent_path().parent_path() / "share" / "holdfast";
    if (isDirectory(share / "config")) {
      l.installed = true;
      l.data_dir = share.string();
    }
  }
  return l;
}

std::string executableDirectory() {
  std::array<char, 4096> buf{};
  const ssize_t n = readlink("/proc/self/exe", buf.data(), buf.size() - 1);
  if (n <= 0) return ".";
  return fs::path(std::string(buf.data(), static_cast<size_t>(n))).parent_path().string();
}

const Layout& layout() {
  static const Layout l = layoutFor(executableDirectory(), HOLDFAST_SOURCE_DIR, std::getenv("HOLDFAST_DATA_DIR"));
  return l;
}

std::string dataPath(const Layout& l, const std::string& source_rel) {
  if (!l.installed) return l.data_dir + "/" + source_rel;
  for (const auto& [src, inst] : kInstalledDirs) {
    const std::string prefix(src);
    if (source_rel == prefix) return l.data_dir + "/" + inst;
    if (source_rel.size() > prefix.size() && source_rel.compare(0, prefix.size(), prefix) == 0 &&
        source_rel[prefix.size()] == '/') {
      return l.data_dir + "/" + inst + source_rel.substr(prefix.size());
    }
  }
  return l.data_dir + "/" + source_rel;
}

std::string dataPath(const std::string& source_rel) { return dataPath(layout(), source_rel); }

std::string runsDirectory() {
  if (const char* e = std::getenv("HOLDFAST_RUNS_DIR"); e != nullptr && *e != '\0') return e;
  if (!layout().installed) return layout().source_dir + "/runs";
  std::error_code ec;
  const fs::path cwd = fs::current_path(ec);
  return ((ec ? fs::path(".") : cwd) / "runs").string();
}

}  // namespace holdfast::util
