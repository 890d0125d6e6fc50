// A JSON document flattened into path -> value text ("processes[2].stats.
// steps" -> "3000"), for tests that compare two summaries field by field.
// Enough JSON for Holdfast's own output: objects, arrays, strings with
// escapes, numbers, true, false, null. Throws std::runtime_error on anything
// else, so a malformed summary fails the test instead of comparing empty.
#pragma once

#include <cctype>
#include <map>
#include <stdexcept>
#include <string>

namespace holdfast::testing {

class JsonFlattener {
 public:
  static std::map<std::string, std::string> flatten(const std::string& text) {
    JsonFlattener p(text);
    p.skipSpace();
    p.value("");
    p.skipSpace();
    if (p.i_ != p.s_.size()) p.fail("text after the document");
    return p.out_;
  }

 private:
  explicit JsonFlattener(const std::string& s) : s_(s) {}

  [[noreturn]] void fail(const std::string& why) const {
    throw std::runtime_error("JSON at byte " + std::to_string(i_) + ": " + why);
  }
  void skipSpace() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  char peek() const { return i_ < s_.size() ? s_[i_] : '\0'; }
  void expect(char c) {
    if (peek() != c) fail(std::string("expected '") + c + "'");
    ++i_;
  }
  std::string string() {
    expect('"');
    std::string out;
    while (i_ < s_.size() && s_[i_] != '"') {
      if (s_[i_] == '\\' && i_ + 1 < s_.size()) ++i_;
      out += s_[i_++];
    }
    expect('"');
    return out;
  }
  void value(const std::string& path) {
    skipSpace();
    const char c = peek();
    if (c == '{') {
      ++i_;
      skipSpace();
      if (peek() == '}') {
        ++i_;
        out_[path] = "{}";
        return;
      }
      for (;;) {
        skipSpace();
        const std::string key = string();
        skipSpace();
        expect(':');
        value(path.empty() ? key : path + "." + key);
        skipSpace();
        if (peek() == ',') {
          ++i_;
          continue;
        }
        expect('}');
        return;
      }
    }
    if (c == '[') {
      ++i_;
      skipSpace();
      if (peek() == ']') {
        ++i_;
        out_[path] = "[]";
        return;
      }
      for (int n = 0;; ++n) {
        value(path + "[" + std::to_string(n) + "]");
        skipSpace();
        if (peek() == ',') {
          ++i_;
          continue;
        }
        expect(']');
        return;
      }
    }
    if (c == '"') {
      out_[path] = "\"" + string() + "\"";
      return;
    }
    const size_t start = i_;
    while (i_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '-' || s_[i_] == '+' ||
                              s_[i_] == '.')) {
      ++i_;
    }
    if (i_ == start) fail("expected a value");
    out_[path] = s_.substr(start, i_ - start);
  }

  const std::string& s_;
  size_t i_ = 0;
  std::map<std::string, std::string> out_;
};

}  // namespace holdfast::testing
