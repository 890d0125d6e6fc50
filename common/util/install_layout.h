#pragma once
// Where Holdfast's data files are (issue #15): the source tree the binaries
// were built from, or the installed tree of the Debian package.
//
//   source tree                 installed (PREFIX = /usr)
//   build/bin/holdfast-*        PREFIX/lib/holdfast/holdfast-*
//   deploy/config/              PREFIX/share/holdfast/config/
//   deploy/dds/                 PREFIX/share/holdfast/dds/
//   services/station/web/       PREFIX/share/holdfast/web/
//   tools/plot_*.py             PREFIX/share/holdfast/tools/
//   runs/ (in the checkout)     runs/ in the current directory
//
// A binary is installed when it sits in a directory named lib/holdfast and
// PREFIX/share/holdfast/config exists beside it; anything else is the source
// tree. HOLDFAST_DATA_DIR (a directory laid out like PREFIX/share/holdfast)
// overrides both.
#include <string>

namespace holdfast::util {

struct Layout {
  bool installed = false;
  std::string data_dir;    // installed: PREFIX/share/holdfast; source tree: the checkout
  std::string source_dir;  // the checkout the binaries were built from
};

// The layout of binaries in exe_dir (pure: only looks at the filesystem).
Layout layoutFor(const std::string& exe_dir, const std::string& source_dir, const char* data_dir_env);

// The running executable's directory (/proc/self/exe), "." when unknown.
std::string executableDirectory();

// This process's layout (computed once).
const Layout& layout();

// A data file named by its path in the source tree, e.g.
// "deploy/config/sasuv6.pbtxt", "deploy/dds/sil.xml", "services/station/web",
// "tools/plot_run.py"; in an installed tree, the same file under share/holdfast.
std::string dataPath(const Layout& l, const std::string& source_rel);
std::string dataPath(const std::string& source_rel);

// Where runs (logs, CSVs, plots, summaries) go: HOLDFAST_RUNS_DIR; else runs/
// of the checkout, or, installed, runs/ in the current directory.
std::string runsDirectory();

}  // namespace holdfast::util
