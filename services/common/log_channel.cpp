#include "services/common/log_channel.h"

#include <ctime>
#include <fstream>
#include <sstream>

#include "common/config/setup.h"
#include "holdfast_version.h"  // generated at build time: services/common/version.cmake

namespace holdfast::service {

int64_t toWallMicros(Clock::time_point arrived) {
  const auto age = Clock::now() - arrived;
  return telemetry::nowMicros() - std::chrono::duration_cast<std::chrono::microseconds>(age).count();
}

const char* buildVersion() { return HOLDFAST_VERSION; }

telemetry::RunInfo runInfo(const std::string& run_id, const config::LoadedConfig& lc, const std::string& config_file,
                           const std::string& mode, const std::string& profile_name) {
  const config::ScenarioSpec sc = config::scenario(lc.merged, "");
  telemetry::RunInfo run;
  run.set_run_id(run_id);
  run.set_version(buildVersion());
  run.set_start_time_us(telemetry::nowMicros());
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  run.set_start_time_utc(buf);
  run.set_seed(sc.disturbance.seed);
  run.set_profile(profile_name.empty() ? lc.merged.description() : profile_name);
  run.set_scenario(sc.name);
  run.set_controller(lc.merged.control().controller());
  run.set_mode(mode);
  std::ifstream in(config_file, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  run.set_config_text(ss.str());
  return run;
}

telemetry::LoggerStats channelStats(const std::vector<Channel>& channels, const char* reason) {
  telemetry::LoggerStats s;
  long long written = 0, dropped = 0;
  for (const auto& c : channels) {
    const transport::ReaderCounters k = c.counters();
    written += c.written;
    dropped += k.dropped() + k.lost;
    (*s.mutable_written_by_channel())[c.topic] = c.written;
    (*s.mutable_dropped_by_channel())[c.topic] = k.dropped() + k.lost;
  }
  s.set_written(written);
  s.set_dropped(dropped);
  s.set_reason(reason);
  return s;
}

}  // namespace holdfast::service
