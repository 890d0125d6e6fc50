// holdfast-disturbance: the current generator. For each state sample it
// publishes tau_E for that sample (constant as in the paper, Gauss-Markov
// with a seed, or sinusoidal), from the scenario of the configuration.
#include "services/common/service.h"
#include "services/disturbance/disturbance_node.h"

int main(int argc, char** argv) {
  holdfast::service::installSignalHandlers();
  CLI::App app{"holdfast-disturbance: the environment's force tau_E per sample"};
  holdfast::service::CommonOptions o;
  holdfast::service::addCommonOptions(&app, &o);
  holdfast::service::parseOrExit(app, argc, argv);
  return holdfast::service::guarded("holdfast-disturbance", [&] { return holdfast::service::runDisturbance(o); });
}
