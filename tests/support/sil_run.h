// `holdfast sil` from tests, and small readers for its JSON summary, CSV and
// pids.json.
#pragma once

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/transport/domain.h"
#include "tests/support/process.h"
#include "tests/support/temp_dir.h"

namespace holdfast::testing {

// Minimal readers for the summary JSON and the CSV.
inline double number(const std::string& json, const std::string& key, size_t from = 0) {
  const size_t p = json.find("\"" + key + "\":", from);
  if (p == std::string::npos) return std::nan("");
  const char* s = json.c_str() + p + key.size() + 3;
  if (std::string(s, 4) == "null") return std::nan("");
  return std::strtod(s, nullptr);
}

// The "stats" object of process `name` in the summary.
inline std::string processJson(const std::string& json, const std::string& name) {
  const size_t p = json.find("\"name\":\"" + name + "\"");
  if (p == std::string::npos) return "";
  const size_t e = json.find("{\"name\":", p + 1);
  return json.substr(p, e == std::string::npos ? std::string::npos : e - p);
}

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int col(const std::string& name) const {
    for (size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return static_cast<int>(i);
    }
    return -1;
  }
  double at(size_t row, const std::string& name) const { return std::stod(rows[row][static_cast<size_t>(col(name))]); }
};

inline Csv readCsv(const std::string& path) {
  Csv c;
  std::ifstream in(path);
  std::string line;
  const auto split = [](const std::string& l) {
    std::vector<std::string> out;
    std::stringstream ss(l);
    std::string cell;
    while (std::getline(ss, cell, ',')) out.push_back(cell);
    if (!l.empty() && l.back() == ',') out.push_back("");
    return out;
  };
  if (std::getline(in, line)) c.header = split(line);
  while (std::getline(in, line)) c.rows.push_back(split(line));
  return c;
}

// Two runs' sim.csv, value for value, the wall-clock columns (*_ms) aside:
// the number of values compared, or -1 with the first difference in *why
// (also for a different header or row count).
inline long long compareCsvButTimings(const Csv& a, const Csv& b, std::string* why) {
  if (a.header != b.header || a.rows.size() != b.rows.size()) {
    *why = "header or row count differs (" + std::to_string(a.rows.size()) + " vs " + std::to_string(b.rows.size()) + " rows)";
    return -1;
  }
  long long compared = 0;
  for (size_t c = 0; c < a.header.size(); ++c) {
    const std::string& h = a.header[c];
    if (h.size() > 3 && h.compare(h.size() - 3, 3, "_ms") == 0) continue;
    for (size_t k = 0; k < a.rows.size(); ++k) {
      if (a.rows[k][c] != b.rows[k][c]) {
        *why = "column " + h + " differs at step " + std::to_string(k) + ": " + a.rows[k][c] + " vs " + b.rows[k][c];
        return -1;
      }
      ++compared;
    }
  }
  return compared;
}

inline std::string cli() { return binary("holdfast-cli"); }

struct SilRun {
  int exit_code = -1;
  std::string json;
  std::string csv;
  std::string dir;
  std::string stderr_text;  // the supervisor's own messages (progress, why it stopped)
  // Everything a failed run left to explain itself: its JSON, the
  // supervisor's stderr and the tail of every process log.
  std::string report() const {
    std::string out = "exit " + std::to_string(exit_code) + "\n--- summary JSON\n" + json + "\n--- holdfast sil stderr\n" +
                      stderr_text;
    if (!dir.empty() && std::filesystem::is_directory(dir)) {
      for (const auto& e : std::filesystem::directory_iterator(dir)) {
        if (e.path().extension() != ".log") continue;
        const std::string text = readText(e.path().string());
        out += "\n--- " + e.path().filename().string() + " (last 2000 bytes)\n" +
               text.substr(text.size() > 2000 ? text.size() - 2000 : 0);
      }
    }
    return out;
  }
};

// `holdfast sil ARGS --json --no-plot` in the background; `during` runs while
// it does, with the run directory once pids.json exists.
inline SilRun sil(const TempDir& runs, const std::string& args,
                  const std::function<void(const std::string& dir)>& during = nullptr) {
  SilRun r;
  const std::string tag = std::to_string(std::rand());
  const std::string csv = runs.file("run-" + tag + ".csv"), err = runs.file("run-" + tag + ".stderr");
  std::thread t;
  if (during) {
    t = std::thread([&] {
      for (int i = 0; i < 400; ++i) {
        for (const auto& e : std::filesystem::directory_iterator(runs.path())) {
          if (e.is_directory() && std::filesystem::exists(e.path() / "pids.json")) {
            during(e.path().string());
            return;
          }
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(25));
      }
    });
  }
  const auto res = runCommand("HOLDFAST_RUNS_DIR=" + runs.path().string() + " " + cli() + " sil --json --no-plot --csv " +
                                  csv + " " + args + " 2>" + err,
                              /*merge_stderr=*/false);
  if (t.joinable()) t.join();
  r.exit_code = res.exit_code;
  r.json = res.output;
  r.csv = csv;
  r.stderr_text = readText(err);
  const size_t p = r.json.find("\"output_dir\":\"");
  if (p != std::string::npos) r.dir = r.json.substr(p + 14, r.json.find('"', p + 14) - p - 14);
  if (r.dir.empty()) {  // no summary (the run failed early): its directory from the supervisor's message
    const size_t l = r.stderr_text.find("; logs in ");
    if (l != std::string::npos) r.dir = r.stderr_text.substr(l + 10, r.stderr_text.find('\n', l) - l - 10);
  }
  return r;
}

// A DDS domain no Holdfast run on this machine holds now (its lock taken and
// released), for a test that passes --domain to sil, which then holds it.
inline int freeDomain() { return transport::DomainLock::reserve(-1).domain(); }

// Polls `done` every 25 ms until it is true (true) or TIMEOUT_S passed
// (false), for a test that must act on what a run has done rather than on
// how long it has been up: start-up on a loaded machine can take seconds.
inline bool waitUntil(const std::function<bool()>& done, double timeout_s = 30.0) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < until) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
  return false;
}

// Waits until DIR/SERVICE.log holds NEEDLE (services log to stderr, which
// is unbuffered and redirected to that file).
inline bool waitForLog(const std::string& dir, const std::string& service, const std::string& needle,
                       double timeout_s = 30.0) {
  return waitUntil([&] { return readText(dir + "/" + service + ".log").find(needle) != std::string::npos; }, timeout_s);
}

inline long long pidOf(const std::string& dir, const std::string& name) {
  std::ifstream in(dir + "/pids.json");
  const std::string s((std::istreambuf_iterator<char>(in)), {});
  return static_cast<long long>(number(s, name));
}

}  // namespace holdfast::testing
