#pragma once
// LCM URLs of the command-line tools: the default output, and opening an LCM instance with an
// error that names the URL (lcm::LCM itself only reports good() == false).

#include <memory>
#include <string>

#include "daemon/lcm/lcm_types.h"

namespace changemon {

// LCM's default multicast group with ttl=0: packets never leave the host.
constexpr const char* kDefaultLcmUrl = "udpm://239.255.76.67:7667?ttl=0";

// Throws std::runtime_error naming the URL when LCM cannot be initialised with it (malformed
// URL, unknown provider, no multicast route, unreadable file:// log ...).
std::unique_ptr<lcm::LCM> openLcm(const std::string& url);

}  // namespace changemon
