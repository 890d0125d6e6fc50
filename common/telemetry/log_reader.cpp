#include "common/telemetry/log_reader.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <sys/stat.h>

#include "common/util/file_kind.h"

namespace holdfast::telemetry {

namespace {

uint32_t be32(const unsigned char* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}

int64_t be64(const unsigned char* p) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | p[i];
  return static_cast<int64_t>(v);
}

bool printableChannel(const std::string& c) {
  for (unsigned char ch : c) {
    if (ch < 0x20 || ch > 0x7e) return false;
  }
  return !c.empty();
}

}  // namespace

std::string ReadReport::summary() const {
  std::string s = file + ": " + std::to_string(events) + " events, " + std::to_string(bytes_total) + " bytes";
  if (bytes_skipped > 0) {
    s += "; skipped " + std::to_string(bytes_skipped) + " damaged bytes in " + std::to_string(resyncs) + " place(s)";
  }
  if (torn_tail) s += "; torn tail: the last " + std::to_string(torn_bytes) + " bytes are an incomplete event";
  return s;
}

LogReader::LogReader(const std::string& path) {
  report_.file = path;
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    throw std::runtime_error("cannot open log '" + path + "': " + std::strerror(errno));
  }
  // Regular files only (issue #16: a FIFO blocked every log command forever).
  if (!S_ISREG(st.st_mode)) {
    throw std::runtime_error("cannot open log '" + path + "': it is " + fileKind(st.st_mode) + ", not a log file");
  }
  f_ = std::fopen(path.c_str(), "rb");
  if (f_ == nullptr) throw std::runtime_error("cannot open log '" + path + "': " + std::strerror(errno));
  report_.bytes_total = static_cast<uint64_t>(st.st_size);
}

LogReader::~LogReader() {
  if (f_ != nullptr) std::fclose(f_);
}

const unsigned char* LogReader::view(uint64_t pos, size_t n, size_t* available) {
  if (pos + n > report_.bytes_total) return nullptr;
  if (pos < cache_pos_ || pos + n > cache_pos_ + cache_.size()) {
    const size_t len = static_cast<size_t>(std::min<uint64_t>(std::max<size_t>(n, kWindowBytes), report_.bytes_total - pos));
    cache_.resize(len);
    if (fseeko(f_, static_cast<off_t>(pos), SEEK_SET) != 0 || std::fread(cache_.data(), 1, len, f_) != len) {
      cache_.clear();
      cache_pos_ = 0;
      return nullptr;
    }
    cache_pos_ = pos;
    report_.bytes_read += len;
  }
  if (available != nullptr) *available = static_cast<size_t>(cache_pos_ + cache_.size() - pos);
  return cache_.data() + (pos - cache_pos_);
}

bool LogReader::readAt(uint64_t pos, void* buf, size_t n) {
  const unsigned char* p = view(pos, n, nullptr);
  if (p == nullptr) return false;
  std::memcpy(buf, p, n);
  return true;
}

void LogReader::problem(const std::string& p) {
  if (report_.problems.size() < 20) report_.problems.push_back(p);
}

bool LogReader::resync(uint64_t from, const std::string& why) {
  problem("offset " + std::to_string(from) + ": " + why);
  ++report_.resyncs;
  const unsigned char sync[4] = {0xED, 0xA1, 0xDA, 0x01};
  // Scans what the cache holds from `from` on, reading the file only past
  // its end: damage made of many sync words costs a few bytes each, not a
  // window each (issue #16: 10 MB of them took 26 s).
  uint64_t pos = from + 1;
  while (pos + 4 <= report_.bytes_total) {
    size_t n = 0;
    const unsigned char* p = view(pos, 4, &n);
    if (p == nullptr) break;
    const void* hit = memmem(p, n, sync, 4);
    if (hit != nullptr) {
      const uint64_t at = pos + static_cast<uint64_t>(static_cast<const unsigned char*>(hit) - p);
      report_.bytes_skipped += at - from;
      pos_ = at;
      return true;
    }
    pos += n - 3;  // a sync word may straddle the end of the window
  }
  report_.bytes_skipped += report_.bytes_total - from;
  pos_ = report_.bytes_total;
  return false;
}

bool LogReader::next(LogEvent* out) {
  for (;;) {
    if (pos_ >= report_.bytes_total) return false;
    const uint64_t left = report_.bytes_total - pos_;
    unsigned char h[kLcmHeaderBytes];
    if (left < static_cast<uint64_t>(kLcmHeaderBytes)) {
      // Too short for a header: a torn tail if it starts like one, else damage.
      unsigned char head[4] = {0, 0, 0, 0};
      const size_t n = static_cast<size_t>(std::min<uint64_t>(4, left));
      readAt(pos_, head, n);
      const unsigned char sync[4] = {0xED, 0xA1, 0xDA, 0x01};
      if (std::memcmp(head, sync, n) == 0) {
        report_.torn_tail = true;
        report_.torn_bytes = left;
      } else {
        report_.bytes_skipped += left;
        problem("offset " + std::to_string(pos_) + ": " + std::to_string(left) + " trailing bytes that are not an event");
      }
      pos_ = report_.bytes_total;
      return false;
    }
    readAt(pos_, h, sizeof h);
    if (be32(h) != kLcmSync) {
      if (!resync(pos_, "no sync word")) return false;
      continue;
    }
    const int64_t eventnum = be64(h + 4), ts = be64(h + 12);
    const int32_t chlen = static_cast<int32_t>(be32(h + 20)), datalen = static_cast<int32_t>(be32(h + 24));
    if (chlen <= 0 || chlen > kMaxChannelBytes || datalen < 0 || datalen > kMaxDataBytes) {
      if (!resync(pos_, "event header with impossible lengths (channel " + std::to_string(chlen) + ", data " +
                            std::to_string(datalen) + ")")) {
        return false;
      }
      continue;
    }
    const uint64_t total = static_cast<uint64_t>(kLcmHeaderBytes) + static_cast<uint64_t>(chlen) + static_cast<uint64_t>(datalen);
    if (total > left) {
      // Either the file was cut inside this event, or the lengths are damaged
      // and another event follows: look for a sync word in what is there.
      const uint64_t here = pos_;
      const uint64_t skipped_before = report_.bytes_skipped;
      const uint64_t resyncs_before = report_.resyncs;
      const size_t problems_before = report_.problems.size();
      if (resync(here, "event longer than the rest of the file")) continue;
      // No further event: a torn tail, not damage.
      report_.bytes_skipped = skipped_before;
      report_.resyncs = resyncs_before;
      report_.problems.resize(problems_before);
      report_.torn_tail = true;
      report_.torn_bytes = left;
      pos_ = report_.bytes_total;
      return false;
    }
    // Into the caller's strings, whose storage is reused from event to event
    // (the channel names are longer than a short string's; issue #14), copied
    // once from the window (assigning n zeros first and copying over them
    // wrote every byte of a log twice). What they hold after a false return
    // is unspecified.
    const unsigned char* body = view(pos_ + kLcmHeaderBytes, static_cast<size_t>(total) - kLcmHeaderBytes, nullptr);
    if (body == nullptr) {  // the file shrank under the reader, or a read failed
      problem("offset " + std::to_string(pos_) + ": the event's " + std::to_string(total) +
              " bytes could not be read (the file changed while it was read?)");
      report_.bytes_skipped += left;
      pos_ = report_.bytes_total;
      return false;
    }
    out->channel.assign(reinterpret_cast<const char*>(body), static_cast<size_t>(chlen));
    if (!printableChannel(out->channel)) {
      if (!resync(pos_, "channel name is not printable")) return false;
      continue;
    }
    out->eventnum = eventnum;
    out->timestamp_us = ts;
    out->data.assign(reinterpret_cast<const char*>(body) + chlen, static_cast<size_t>(datalen));
    out->offset = pos_;
    pos_ += total;
    ++report_.events;
    return true;
  }
}

}  // namespace holdfast::telemetry
