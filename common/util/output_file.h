// Every file a command writes goes through this (issue #16): a write that
// fails (disk full, /dev/full, a directory where the file goes, no
// permission) fails the command and names the file and the reason, and no
// output is left half-written without saying so.
//
// A regular file (or a new one) is written to a temporary file beside it and
// renamed over it on commit(), so that the old contents stay whole until the
// new ones are. A path that exists and is not a regular file (/dev/stdout, a
// FIFO, a device) is written in place, with every error checked.
#pragma once

#include <ostream>
#include <stdexcept>
#include <streambuf>
#include <string>
#include <vector>

namespace holdfast {

class WriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class OutputFile {
 public:
  // Opens; throws WriteError "cannot write PATH: WHY".
  explicit OutputFile(std::string path);
  // Not committed: the temporary file is removed and the target left as it was.
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  std::ostream& stream() { return out_; }
  const std::string& path() const { return path_; }
  // Writes what is buffered and closes, checking both, then renames into
  // place; throws WriteError naming the file and the first error's errno.
  void commit();

 private:
  // A buffer over a file descriptor that keeps the errno of its first failed write.
  class Buffer : public std::streambuf {
   public:
    Buffer();
    bool flushAll();
    int fd = -1;
    int error = 0;

   protected:
    int_type overflow(int_type ch) override;
    int sync() override { return flushAll() ? 0 : -1; }

   private:
    std::vector<char> buf_;
  };

  [[noreturn]] void fail(int err);
  void discard();
  std::string path_;
  std::string tmp_;  // empty when written in place
  Buffer buf_;
  std::ostream out_;
  bool done_ = false;
};

// The whole text to `path` through an OutputFile; throws WriteError.
void writeFile(const std::string& path, const std::string& text);

}  // namespace holdfast
