#include "common/util/output_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <random>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "common/util/format.h"

namespace holdfast {

OutputFile::Buffer::Buffer() : buf_(1 << 16) { setp(buf_.data(), buf_.data() + buf_.size()); }

bool OutputFile::Buffer::flushAll() {
  const char* p = pbase();
  size_t left = static_cast<size_t>(pptr() - pbase());
  while (left > 0 && error == 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      error = n < 0 ? errno : EIO;
      break;
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
  setp(buf_.data(), buf_.data() + buf_.size());
  return error == 0;
}

OutputFile::Buffer::int_type OutputFile::Buffer::overflow(int_type ch) {
  if (!flushAll()) return traits_type::eof();
  if (!traits_type::eq_int_type(ch, traits_type::eof())) {
    *pptr() = traits_type::to_char_type(ch);
    pbump(1);
  }
  return traits_type::not_eof(ch);
}

OutputFile::OutputFile(std::string path) : path_(std::move(path)), out_(&buf_) {
  if (path_.empty()) throw WriteError("cannot write \"\": no file name given");
  struct stat st {};
  const bool exists = ::stat(path_.c_str(), &st) == 0;
  if (exists && S_ISDIR(st.st_mode)) fail(EISDIR);
  if (exists && !S_ISREG(st.st_mode)) {
    buf_.fd = ::open(path_.c_str(), O_WRONLY | O_CLOEXEC);  // a device or FIFO: in place
  } else {
    std::random_device rd;
    char suffix[32];
    std::snprintf(suffix, sizeof suffix, ".tmp-%08x", rd());
    tmp_ = path_ + suffix;
    buf_.fd = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  }
  if (buf_.fd < 0) {
    const int err = errno;
    tmp_.clear();  // nothing was created
    fail(err);
  }
}

OutputFile::~OutputFile() {
  if (!done_) discard();
}

void OutputFile::discard() {
  done_ = true;
  if (buf_.fd >= 0) ::close(buf_.fd);
  buf_.fd = -1;
  if (!tmp_.empty()) std::remove(tmp_.c_str());
}

void OutputFile::fail(int err) {
  discard();
  throw WriteError("cannot write " + printable(path_, 200) + ": " + std::strerror(err != 0 ? err : EIO) +
                   (tmp_.empty() ? "" : " (it was not written)"));
}

void OutputFile::commit() {
  if (done_) return;
  if (!buf_.flushAll() || out_.bad()) fail(buf_.error);
  if (!tmp_.empty() && ::fsync(buf_.fd) != 0) fail(errno);
  const int fd = buf_.fd;
  buf_.fd = -1;
  if (::close(fd) != 0) fail(errno);
  if (!tmp_.empty() && std::rename(tmp_.c_str(), path_.c_str()) != 0) fail(errno);
  done_ = true;
}

void writeFile(const std::string& path, const std::string& text) {
  OutputFile f(path);
  f.stream() << text;
  f.commit();
}

}  // namespace holdfast
