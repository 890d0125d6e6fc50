// What a path that is not a regular file is, for a message ("a FIFO", "a
// directory"): the log reader and the config loader open regular files only
// (issue #16).
#pragma once

#include <sys/stat.h>

namespace holdfast {

inline const char* fileKind(mode_t mode) {
  if (S_ISREG(mode)) return "a regular file";
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode) || S_ISBLK(mode)) return "a device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

}  // namespace holdfast
