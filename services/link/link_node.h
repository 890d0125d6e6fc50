// holdfast-link (issue #13): the vehicle's one DDS participant on the link to
// the topside. The vehicle's own processes stay on loopback and shared
// memory (deploy/dds/vehicle.xml); this bridge relays the link-sized topics
// between them and the topside, so that the topside discovers one
// participant with a handful of endpoints instead of every vehicle process
// with all of theirs (docs/station.md, "The thin link").
#pragma once

#include <string>
#include <vector>

#include "services/common/service.h"

namespace holdfast::service {

struct LinkOptions : CommonOptions {
  std::vector<std::string> link_peers;       // the topside's address (default $HOLDFAST_LINK_PEERS)
  std::vector<std::string> link_interfaces;  // this computer's address on the link (default $HOLDFAST_LINK_INTERFACE)
  std::string link_profile = "holdfast_link";
};

void addLinkOptions(CLI::App* app, LinkOptions* o);
// The link participant's options: the link profile of the same file, its
// own addresses (an error names the flag and the variable when none is given).
transport::ParticipantOptions linkParticipantOptions(const std::string& name, const LinkOptions& o);
int runLink(const LinkOptions& o);

}  // namespace holdfast::service
