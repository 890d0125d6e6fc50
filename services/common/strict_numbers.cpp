#include "services/common/strict_numbers.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <string>

namespace holdfast::service {

namespace {

// The reason `text` is not a number of this CLI11 type, or "". An integer's
// leading zeros are dropped, since CLI11 would read "010" as octal 8.
std::string notANumber(const std::string& type, std::string& text) {
  if (text.empty()) return "'' is not a number";
  const bool integer = type.rfind("INT", 0) == 0 || type.rfind("UINT", 0) == 0;
  if (integer) {
    const size_t sign = (text[0] == '-' || text[0] == '+') && type.rfind("INT", 0) == 0 ? 1 : 0;
    if (sign == text.size()) return "'" + text + "' is not an integer";
    for (size_t i = sign; i < text.size(); ++i) {
      if (text[i] < '0' || text[i] > '9') return "'" + text + "' is not a decimal integer";
    }
    const size_t first = text.find_first_not_of('0', sign);
    text.erase(sign, (first == std::string::npos ? text.size() - 1 : first) - sign);  // "010" -> "10", "000" -> "0"
    errno = 0;
    char* end = nullptr;
    if (type.rfind("UINT", 0) == 0) {
      (void)std::strtoull(text.c_str(), &end, 10);
    } else {
      (void)std::strtoll(text.c_str(), &end, 10);
    }
    return errno == ERANGE ? "'" + text + "' is out of range for a 64-bit integer" : "";
  }
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0') return "'" + text + "' is not a number";
  if (errno == ERANGE && std::isinf(v)) return "'" + text + "' is out of range for a double";
  if (!std::isfinite(v)) return "'" + text + "' is not a finite number";
  return "";  // a subnormal (underflow) is a finite number
}

}  // namespace

void strictNumbers(CLI::App* app) {
  for (CLI::Option* opt : app->get_options()) {
    const std::string type = opt->get_type_name();
    if (type.rfind("INT", 0) != 0 && type.rfind("UINT", 0) != 0 && type.rfind("FLOAT", 0) != 0) continue;
    // A transform, not a check: it may rewrite the text (leading zeros), and
    // it runs before the option's own checks (ranges).
    opt->transform(CLI::Validator([type](std::string& text) { return notANumber(type, text); }, ""));
  }
  for (CLI::App* sub : app->get_subcommands([](CLI::App*) { return true; })) strictNumbers(sub);
}

}  // namespace holdfast::service
