// Shortest round-trip text for numbers in messages and JSON.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>
#include <string_view>

namespace holdfast {

inline std::string formatDouble(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// Three significant digits, for derived figures in messages ("57.6", "6e+07").
inline std::string formatShort(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

}  // namespace holdfast

namespace holdfast {

// Text from the input, for a message: bytes outside printable ASCII as
// \xNN, cut after `max` characters with "..." and the
// length said, so that a message never echoes raw bytes or a whole huge
// value (issue #16).
inline std::string printable(std::string_view v, size_t max = 64, bool escape_quotes = false) {
  static const char* hex = "0123456789abcdef";
  std::string out;
  size_t shown = 0;
  for (const char ch : v) {
    if (shown >= max) break;
    const auto c = static_cast<unsigned char>(ch);
    if (escape_quotes && (c == '"' || c == '\\')) {
      out += '\\';
      out += ch;
    } else if (c >= 0x20 && c < 0x7f) {
      out += ch;
    } else {
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    }
    ++shown;
  }
  if (shown < v.size()) out += "... (" + std::to_string(v.size()) + " bytes)";
  return out;
}

// The same in double quotes: "abc..." (5000 bytes).
inline std::string quoteValue(std::string_view v, size_t max = 64) {
  const std::string p = printable(v, max, true);
  const size_t cut = v.size() > max ? p.rfind("... (") : std::string::npos;
  std::string out(1, '"');
  if (cut == std::string::npos) {
    out.append(p).push_back('"');
  } else {
    out.append(p, 0, cut).append("...\"").append(p, cut + 3, std::string::npos);
  }
  return out;
}

}  // namespace holdfast
