#include "common/telemetry/log_writer.h"

#include <lcm/eventlog.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>

#include "common/telemetry/schema.h"

namespace holdfast::telemetry {

int64_t nowMicros() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}

LogWriter::LogWriter(std::string path, long long max_bytes, RunInfo run)
    : path_(std::move(path)), max_bytes_(max_bytes), run_(std::move(run)) {
  for (const auto& [channel, type] : channelTypes()) (*run_.mutable_channel_types())[channel] = type;
  open(0);
}

LogWriter::~LogWriter() { close(); }

std::string LogWriter::pathFor(int index) const {
  if (index == 0) return path_;
  const size_t dot = path_.rfind(".lcm");
  const std::string stem = dot == std::string::npos ? path_ : path_.substr(0, dot);
  return stem + "." + std::to_string(index) + ".lcm";
}

void LogWriter::open(int index) {
  const std::string p = pathFor(index);
  log_ = lcm_eventlog_create(p.c_str(), "w");
  if (log_ == nullptr) throw std::runtime_error("cannot create log '" + p + "': " + std::strerror(errno));
  run_.set_file_index(index);
  run_.set_previous_file(index == 0 ? "" : current_);
  current_ = p;
  files_.push_back(p);
  index_ = index;
  bytes_ = 0;
  const int64_t ts = last_ts_ != 0 ? last_ts_ : nowMicros();
  emit(kSchemaChannel, ts, schemaBytes());
  emit(kRunChannel, ts, run_.SerializeAsString());
  flush();
}

bool LogWriter::emit(const std::string& channel, int64_t timestamp_us, const std::string& payload) {
  if (log_ == nullptr) return false;
  lcm_eventlog_event_t ev{};
  ev.timestamp = timestamp_us;
  ev.channellen = static_cast<int32_t>(channel.size());
  ev.datalen = static_cast<int32_t>(payload.size());
  ev.channel = const_cast<char*>(channel.data());
  ev.data = const_cast<char*>(payload.data());
  if (lcm_eventlog_write_event(log_, &ev) != 0) {
    noteError(errno);
    return false;
  }
  bytes_ += 28 + static_cast<long long>(channel.size() + payload.size());
  last_ts_ = timestamp_us;
  return true;
}

bool LogWriter::write(const std::string& channel, int64_t timestamp_us, const std::string& payload) {
  if (log_ == nullptr) return false;
  if (max_bytes_ > 0 && bytes_ >= max_bytes_) {
    LoggerStats s;
    s.set_reason("rotate");
    writeStats(s, timestamp_us);
    lcm_eventlog_destroy(log_);
    log_ = nullptr;
    open(index_ + 1);
  }
  return emit(channel, timestamp_us, payload);
}

void LogWriter::writeStats(const LoggerStats& stats, int64_t timestamp_us) {
  LoggerStats s = stats;
  s.set_bytes(bytes_);
  emit(kLoggerChannel, timestamp_us, s.SerializeAsString());
}

void LogWriter::noteError(int err) {
  ++write_failures_;
  if (error_.empty()) error_ = "cannot write log '" + current_ + "': " + (err != 0 ? std::strerror(err) : "write error");
}

bool LogWriter::flush() {
  if (log_ == nullptr) return false;
  // A buffered write fails here, not in fwrite (disk full: issue #16).
  errno = 0;
  if (std::fflush(log_->f) != 0 || std::ferror(log_->f) != 0) {
    noteError(errno);
    std::clearerr(log_->f);
    return false;
  }
  return true;
}

bool LogWriter::close() {
  if (log_ == nullptr) return error_.empty();
  const bool ok = flush();
  lcm_eventlog_destroy(log_);
  log_ = nullptr;
  return ok && error_.empty();
}

}  // namespace holdfast::telemetry
