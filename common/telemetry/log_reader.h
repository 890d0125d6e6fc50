// A bounds-checked reader of LCM event logs (the format liblcm writes: per
// event a 28-byte big-endian header -- sync word 0xEDA1DA01, int64 event
// number, int64 timestamp in us, int32 channel length, int32 data length --
// then the channel and the data).
//
// Unlike liblcm 1.3.1's lcm_eventlog_read_next_event, it tells end of file
// from corruption, gives offsets, never allocates more than a sane length,
// resynchronises on the sync word after damage and says how many bytes it
// skipped, and reports a torn tail (a last event cut short, as after kill -9).
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace holdfast::telemetry {

inline constexpr uint32_t kLcmSync = 0xEDA1DA01u;
inline constexpr int kLcmHeaderBytes = 28;
inline constexpr int32_t kMaxChannelBytes = 256;
inline constexpr int32_t kMaxDataBytes = 64 << 20;

struct LogEvent {
  int64_t eventnum = 0;
  int64_t timestamp_us = 0;
  std::string channel;
  std::string data;
  uint64_t offset = 0;  // of the header in the file
};

struct ReadReport {
  std::string file;
  uint64_t bytes_total = 0;
  uint64_t events = 0;
  uint64_t bytes_skipped = 0;     // damaged bytes passed over while resynchronising
  uint64_t resyncs = 0;           // times the reader had to look for the next sync word
  bool torn_tail = false;         // the file ends inside an event
  uint64_t torn_bytes = 0;        // bytes of that last, incomplete event
  std::vector<std::string> problems;  // the first few, with offsets
  uint64_t bytes_read = 0;        // read from the file, re-reads included (about bytes_total)
  bool readable() const { return events > 0; }
  std::string summary() const;     // one line
};

class LogReader {
 public:
  // Throws std::runtime_error naming the file when it cannot be opened.
  explicit LogReader(const std::string& path);
  ~LogReader();
  LogReader(const LogReader&) = delete;
  LogReader& operator=(const LogReader&) = delete;

  // The next event; false at the end of the file (then *out is unspecified).
  bool next(LogEvent* out);
  const ReadReport& report() const { return report_; }

 private:
  // The file's bytes [pos, pos + n) from a window cached in memory, read
  // again only when they are not in it; *available: bytes from pos to the
  // window's end. nullptr past the end of the file.
  const unsigned char* view(uint64_t pos, size_t n, size_t* available);
  bool readAt(uint64_t pos, void* buf, size_t n);
  // Moves pos_ to the next sync word after `from`; false if there is none.
  bool resync(uint64_t from, const std::string& why);
  void problem(const std::string& p);

  static constexpr size_t kWindowBytes = 1 << 20;
  std::FILE* f_ = nullptr;
  std::vector<unsigned char> cache_;
  uint64_t cache_pos_ = 0;
  uint64_t pos_ = 0;
  ReadReport report_;
};

}  // namespace holdfast::telemetry
