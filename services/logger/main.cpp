// holdfast-logger: subscribes to every topic and writes an LCM event log
// (liblcm's format; one event per message, channel = topic, payload = the
// Protobuf encoding), self-describing: it starts with the schema and the
// run's metadata. Never blocks a publisher; flushes every 100 ms; rotates at
// --max-mb; flushes and closes on SIGINT / SIGTERM.
#include "services/common/service.h"
#include "services/logger/logger_node.h"

int main(int argc, char** argv) {
  holdfast::service::installSignalHandlers();
  CLI::App app{"holdfast-logger: records every topic in an LCM event log"};
  holdfast::service::LoggerNodeOptions o;
  holdfast::service::addCommonOptions(&app, &o.common);
  app.add_option("--out", o.out, "Log file")->capture_default_str();
  app.add_option("--max-mb", o.max_mb, "Start a new file after this many MiB (0: never)")
      ->check(CLI::Range(0.0, 1e6))->capture_default_str();
  app.add_option("--flush-ms", o.flush_ms, "Flush at least this often, ms")->check(CLI::Range(1, 10000))->capture_default_str();
  app.add_option("--profile-name", o.profile_name, "Profile name for the run metadata");
  app.add_option("--topics", o.topics, "all: every topic (vehicle side); link: what crosses the topside link")
      ->check(CLI::IsMember({"all", "link"}))->capture_default_str();
  app.add_option("--wait-writers", o.wait_writers,
                 "Topics (rt/holdfast/...) that must each have a writer before the logger is READY (sil's start gate)")
      ->delimiter(',');
  app.add_option("--mode", o.mode, "sil, sil-realtime, vehicle or topside (run metadata)");
  holdfast::service::parseOrExit(app, argc, argv);
  return holdfast::service::guarded("holdfast-logger", [&] { return holdfast::service::runLogger(o); });
}
