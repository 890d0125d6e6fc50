// A Holdfast log read into memory for `holdfast log` and `holdfast replay`:
// every file of a rotated set, with what the reader skipped, the run's
// metadata, counts per channel and the samples by step.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/config/loader.h"
#include "common/telemetry/log_reader.h"
#include "common/telemetry/schema.h"
#include "idl/log_meta.pb.h"
#include "services/cli/controller_log.h"
#include "services/common/step_assembler.h"

namespace holdfast::cli {

struct ChannelInfo {
  long long events = 0;
  long long undecodable = 0;
  int64_t first_us = 0, last_us = 0;  // the earliest and the latest receive time
};

// Seconds from a to b (b >= a), without the overflow of int64 b - a when
// damage made the timestamps absurd (issue #16: a negative duration).
double secondsBetween(int64_t a, int64_t b);
// A receive time a Holdfast logger could have written: 1970 to 2100.
bool plausibleTimestamp(int64_t us);

struct LogData {
  std::vector<std::string> files;
  std::vector<telemetry::ReadReport> reports;
  bool have_schema = false;
  std::string schema_problem;
  bool have_run = false;
  telemetry::RunInfo run;
  // The run's configuration as loadConfigText read it, named "<path>
  // (recorded configuration)"; null when the log has none or it does not
  // load. Read once: replay uses it rather than parse it again (issue #14).
  std::shared_ptr<const config::LoadedConfig> run_config;
  std::optional<telemetry::LoggerStats> logger_stats;  // the last one
  std::map<std::string, ChannelInfo> channels;
  std::unique_ptr<service::StepAssembler> steps;  // sized from the run's config, else 16
  ControllerLog controller;  // with ReadOptions::controller_only, instead of the samples in `steps`
  std::vector<std::pair<int64_t, msg::Setpoint>> setpoints;
  // Issue #12: the vehicle's events (rt/holdfast/event), in log order.
  std::vector<ops::Event> vehicle_events;
  // Issue #11: the sensor samples by the step they were delivered in, and
  // the plant's count of them (for replay --into-navigator).
  std::map<long long, service::SensorMessages> sensors;
  int64_t first_us = 0, last_us = 0;  // the earliest and the latest receive time
  long long implausible_timestamps = 0;  // outside 1970..2100
  long long events = 0;
  long long undecodable = 0;
  int thrusters = 0;
  // Where `thrusters` came from: "the run's configuration", "its thrust
  // commands", or "" when the log holds neither (then it is a default, and
  // replay refuses to use it).
  std::string thrusters_from;
  bool readable() const { return events > 0; }
};

// `path` and, after it, its rotations (<stem>.1.lcm, <stem>.2.lcm, ...).
std::vector<std::string> logFiles(const std::string& path);

// What readLog decodes. Every event is read, counted and checked for damage
// either way; what is left out is only not decoded (its channel's
// `undecodable` stays 0).
struct ReadOptions {
  // The sensor samples (imu, attitude, depth, dvl, position_fix,
  // sensor_sync: 45 % of a realistic-sensor log's events) and the topside's
  // copy of the vehicle state, which only `log info` and `replay
  // --into-navigator` use.
  bool sensors = true;
  // The steps' messages kept only as `controller` (what `replay
  // --into-controller` reads of them, about a third of their size) and not
  // in `steps`, which then holds no samples (issue #14).
  bool controller_only = false;
  // The schema event built into a descriptor pool, which only says whether
  // the log decodes by itself (`have_schema`, for `log info`); 1.3 ms of
  // reading the default job's log (issue #14).
  bool check_schema = true;
};

// Reads every file; throws std::runtime_error when the first one cannot be
// opened. Damage is in `reports`, not an exception.
LogData readLog(const std::string& path, const ReadOptions& options = {});

// One line per file: what was read and what was skipped.
std::string describeReports(const LogData& d);

}  // namespace holdfast::cli
