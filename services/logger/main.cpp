// holdfast-logger: subscribes to every topic and records it (issue #5: LCM
// event logs); never blocks a publisher.
#include "services/common/service.h"
#include "services/logger/logger_node.h"

int main(int argc, char** argv) {
  holdfast::service::installSignalHandlers();
  CLI::App app{"holdfast-logger: records every topic"};
  holdfast::service::LoggerNodeOptions o;
  holdfast::service::addCommonOptions(&app, &o.common);
  holdfast::service::parseOrExit(app, argc, argv);
  return holdfast::service::guarded("holdfast-logger", [&] { return holdfast::service::runLogger(o); });
}
