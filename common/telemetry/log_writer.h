// Writes Holdfast logs through liblcm's event-log API (lcm_eventlog_*), so
// LCM's own tools open them. Every file starts with "holdfast.schema" and
// "holdfast.run"; after max_bytes the writer continues in a new file
// (<stem>.1.lcm, <stem>.2.lcm, ...) that starts the same way.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "idl/log_meta.pb.h"

extern "C" {
struct _lcm_eventlog_t;
}

namespace holdfast::telemetry {

class LogWriter {
 public:
  // Throws std::runtime_error naming the file when it cannot be created.
  LogWriter(std::string path, long long max_bytes, RunInfo run);
  ~LogWriter();
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;

  // One event; false when the write failed (disk full): the caller counts it.
  bool write(const std::string& channel, int64_t timestamp_us, const std::string& payload);
  void writeStats(const LoggerStats& stats, int64_t timestamp_us);
  // False when a write failed (disk full, I/O error): error() says which
  // file and why, failures() how many writes or flushes failed.
  bool flush();
  bool close();
  const std::string& error() const { return error_; }
  long long failures() const { return write_failures_; }
  const std::string& currentFile() const { return current_; }
  const std::vector<std::string>& files() const { return files_; }
  long long bytes() const { return bytes_; }

 private:
  void open(int index);
  bool emit(const std::string& channel, int64_t timestamp_us, const std::string& payload);
  std::string pathFor(int index) const;
  void noteError(int err);

  std::string path_;
  long long max_bytes_;
  RunInfo run_;
  _lcm_eventlog_t* log_ = nullptr;
  std::string current_;
  std::vector<std::string> files_;
  long long bytes_ = 0;
  int index_ = 0;
  int64_t last_ts_ = 0;
  std::string error_;  // the first write error
  long long write_failures_ = 0;
};

int64_t nowMicros();  // system clock, us since the UNIX epoch (LCM's convention)

}  // namespace holdfast::telemetry
