// holdfast shm status|clean: the Fast DDS files in /dev/shm, and removing the
// ones killed processes left behind (common/transport/domain.h says how a
// stale file is told from a live one).
#include <cstdio>
#include <iostream>
#include <memory>

#include "common/transport/domain.h"
#include "common/util/json.h"
#include "services/cli/commands.h"

namespace holdfast::cli {

namespace {

struct ShmFlags {
  bool dry_run = false;
  bool json = false;
  std::string dir = "/dev/shm";
};

int status(const ShmFlags& f) {
  const transport::ShmUsage all = transport::fastDdsSharedMemory(f.dir);
  transport::ShmCleanOptions o;
  o.dir = f.dir;
  o.dry_run = true;
  const transport::ShmCleanResult stale = transport::removeStaleSharedMemory(o);
  if (f.json) {
    JsonWriter j;
    j.beginObject();
    j.field("dir", f.dir).field("files", all.files).field("bytes", all.bytes);
    j.field("stale_files", static_cast<long long>(stale.removed.size())).field("stale_bytes", stale.bytes);
    j.field("in_use_files", stale.kept_in_use);
    j.endObject();
    std::cout << j.str() << "\n";
  } else {
    std::printf("%s: %lld Fast DDS files, %.1f MB; %zu stale (%.1f MB), %lld in use\n", f.dir.c_str(), all.files,
                static_cast<double>(all.bytes) / 1e6, stale.removed.size(), static_cast<double>(stale.bytes) / 1e6,
                stale.kept_in_use);
  }
  return 0;
}

int clean(const ShmFlags& f) {
  transport::ShmCleanOptions o;
  o.dir = f.dir;
  o.dry_run = f.dry_run;
  const transport::ShmCleanResult r = transport::removeStaleSharedMemory(o);
  if (f.json) {
    JsonWriter j;
    j.beginObject();
    j.field("dir", f.dir).field("dry_run", f.dry_run).field("removed_files", static_cast<long long>(r.removed.size()));
    j.field("removed_bytes", r.bytes).field("in_use_files", r.kept_in_use);
    j.key("error");
    r.error.empty() ? j.null() : j.value(r.error);
    j.endObject();
    std::cout << j.str() << "\n";
  } else {
    for (const auto& name : r.removed) std::printf("%s %s/%s\n", f.dry_run ? "stale:  " : "removed:", f.dir.c_str(), name.c_str());
    std::printf("%s %zu stale Fast DDS files (%.1f MB); %lld in use by live processes were kept\n",
                f.dry_run ? "would remove" : "removed", r.removed.size(), static_cast<double>(r.bytes) / 1e6, r.kept_in_use);
  }
  if (!r.error.empty()) {
    std::fprintf(stderr, "holdfast shm clean: cannot remove %s\n", r.error.c_str());
    return 1;
  }
  return 0;
}

}  // namespace

void addShmCommands(CLI::App& root, std::vector<Command>& out) {
  CLI::App* shm = root.add_subcommand(
      "shm", "Fast DDS shared memory in /dev/shm: `shm status`, `shm clean` (files no live process uses)");
  shm->require_subcommand(1);
  auto f = std::make_shared<ShmFlags>();
  CLI::App* st = shm->add_subcommand("status", "How many Fast DDS files and bytes, and how many are stale");
  st->add_flag("--json", f->json, "One JSON object");
  st->add_option("--dir", f->dir, "Directory (default /dev/shm)");
  out.push_back({st, [f] { return status(*f); }});
  CLI::App* cl = shm->add_subcommand(
      "clean", "Remove this user's Fast DDS files that no process has open or mapped (left by killed processes); "
               "port files only of domains no Holdfast run holds");
  cl->add_flag("--dry-run", f->dry_run, "List them, remove nothing");
  cl->add_flag("--json", f->json, "One JSON object");
  cl->add_option("--dir", f->dir, "Directory (default /dev/shm)");
  out.push_back({cl, [f] { return clean(*f); }});
}

}  // namespace holdfast::cli
