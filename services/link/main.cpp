// holdfast-link: relays the link-sized topics between the vehicle's processes
// (loopback, shared memory) and the topside (the link), as the vehicle's one
// participant on the link (services/link/link_node.h).
#include "services/link/link_node.h"

int main(int argc, char** argv) {
  holdfast::service::installSignalHandlers();
  CLI::App app{"holdfast-link: the vehicle's one DDS participant on the link to the topside"};
  holdfast::service::LinkOptions o;
  holdfast::service::addLinkOptions(&app, &o);
  holdfast::service::parseOrExit(app, argc, argv);
  return holdfast::service::guarded("holdfast-link", [&] { return holdfast::service::runLink(o); });
}
