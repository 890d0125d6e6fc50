// Loads a Holdfast configuration: a Protobuf text-format file that may name a
// base profile in the same directory (`base: "sasuv6"`). The file's fields
// override the base's: singular fields replace, repeated fields replace as a
// whole, messages merge recursively, and setting one member of a oneof drops
// the base's other member. Every error names the file, line, field and value
// (ConfigError); callers exit with status 2.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include "idl/config.pb.h"

namespace holdfast::config {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One element of a field path: the field and, for repeated fields, the index
// (-1 for a singular field or for the repeated field as a whole).
struct PathElement {
  const google::protobuf::FieldDescriptor* field = nullptr;
  int index = -1;
};
using FieldPath = std::vector<PathElement>;

std::string pathToString(const FieldPath& path);

// Where a field got its value: the file and line (1-based; 0 when unknown).
struct Location {
  std::string file;
  int line = 0;
  std::string toString() const;  // "file:line" or "file"
};

struct ConfigLayer {
  std::string file;
  std::string text;
  std::unique_ptr<Config> message;
  std::unique_ptr<google::protobuf::TextFormat::ParseInfoTree> tree;
};

class LoadedConfig {
 public:
  Config merged;
  // layers[0] is the file that was named, then its base, its base's base...
  std::vector<ConfigLayer> layers;
  // Overrides applied after loading: (field path prefix, the flag that set it),
  // so that an error in an overridden value names the flag, not a file.
  std::vector<std::pair<std::string, std::string>> overrides;

  // The most-derived place that sets the field at `path`.
  Location locate(const FieldPath& path) const;
  // Merged configuration as text (what a log records).
  std::string mergedText() const;
  const std::string& file() const { return layers.front().file; }
};

// Reads, merges and validates. Throws ConfigError.
LoadedConfig loadConfig(const std::string& path);

// Parses text (no base resolution; `base` must be unset) and validates it.
// `name` is used in messages. For tests and for configs embedded in logs.
LoadedConfig loadConfigText(const std::string& text, const std::string& name);

// deploy/config/NAME.pbtxt under the configuration directory.
std::string profilePath(const std::string& profile);
// $HOLDFAST_CONFIG_DIR, else the source tree's deploy/config.
std::string configDirectory();

// Validates `loaded.merged` (throws ConfigError); loadConfig calls it.
void validate(const LoadedConfig& loaded);

// The work one scenario of a configuration implies (issue #16: a config that
// validated could make `sim` allocate without bound or run for hours).
// Validation refuses a scenario past either limit, naming the field.
struct RunWork {
  double steps = 0;               // duration_s / sample_period_s
  bool optimizer = false;         // the controller solves (mpc, lmpc, lbmpc)
  double solve_worst_s = 0;       // one solve at max_iterations, by the modelled solve time
  double compute_worst_s = 0;     // steps * solve_worst_s
  double memory_bytes = 0;        // steps * kStepBytes: what a run holds per step
};
// Per step: what a run holds in memory until it ends. Measured with
// /usr/bin/time (max RSS of 120 s runs against 20 s ones): `sim` 1.3 kB,
// `sil` (holdfast-cli's recorder: the step's samples and its record) 6.0 kB;
// docs/bad-input.md. The record itself is checked by a static_assert in
// common/sim/closed_loop.cpp.
inline constexpr double kStepBytes = 8192;
inline constexpr double kMaxRunMemoryBytes = 8.0 * (1ull << 30);  // 1M steps: 5.8 h at 50 Hz
inline constexpr double kMaxRunComputeS = 24 * 3600.0;
RunWork runWork(const Config& c, const Scenario& s);

}  // namespace holdfast::config
