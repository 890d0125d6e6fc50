// A configuration's text through everything `holdfast config check` and the
// start of `holdfast sim` do with it: parsing, scenario bases, validation
// (with the work bound), the paper's checks and their reports, and the run
// set-up (model, controller, allocator, sensors, failsafes).
#include <string>

#include "common/config/check.h"
#include "common/config/loader.h"
#include "common/sim/closed_loop.h"
#include "tests/fuzz/target.h"

HOLDFAST_FUZZ_TARGET(config) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  holdfast::config::LoadedConfig lc;
  try {
    lc = holdfast::config::loadConfigText(text, "fuzz.pbtxt");
  } catch (const holdfast::config::ConfigError&) {
    return 0;  // refused with a message: what a bad config must get
  }
  try {
    const holdfast::config::ConfigCheck c = holdfast::config::checkConfig(lc, "");
    (void)holdfast::config::toText(c);
    (void)holdfast::config::toJson(c);
    (void)holdfast::sim::makeRunSetup(lc.merged);
  } catch (const holdfast::config::ConfigError&) {
  }
  return 0;
}
