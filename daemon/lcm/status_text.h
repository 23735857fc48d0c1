#pragma once
// The readable one-line form of the daemon's status_t (`changemon events --status`, the
// daemon's own periodic log line and its systemd STATUS=).

#include <string>

#include "daemon/lcm/lcm_types.h"

namespace changemon {

std::string formatStatusLine(const status_t& status);

}  // namespace changemon
