// Shortest round-trip text for numbers in messages and JSON.
#pragma once

#include <charconv>
#include <cmath>
#include <string>

namespace holdfast {

inline std::string formatDouble(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace holdfast
