#include "daemon/lcm/lcm_url.h"

#include <stdexcept>

namespace changemon {

std::unique_ptr<lcm::LCM> openLcm(const std::string& url) {
  auto lcm = std::make_unique<lcm::LCM>(url);
  if (!lcm->good())
    throw std::runtime_error("cannot open LCM URL '" + url +
                             "' (malformed, unknown provider, or for udpm:// no multicast route; "
                             "LCM prints the system's reason above)");
  return lcm;
}

}  // namespace changemon
