// The link's compact status types (issue #13) and the full ones: the vehicle
// makes a link sample from its full status; the topside makes a full status
// back from it (the fields the link does not carry are zero), so that the
// monitor, the station and the operator tools read one type.
#pragma once

#include "idl/AllocatorStatus.h"
#include "idl/ControllerStatus.h"
#include "idl/LinkAllocatorStatus.h"
#include "idl/LinkControllerStatus.h"

namespace holdfast::service {

msg::LinkControllerStatus linkStatusOf(const msg::ControllerStatus& s);
msg::ControllerStatus controllerStatusOf(const msg::LinkControllerStatus& l);
msg::LinkAllocatorStatus linkStatusOf(const msg::AllocatorStatus& s);
msg::AllocatorStatus allocatorStatusOf(const msg::LinkAllocatorStatus& l);

}  // namespace holdfast::service
