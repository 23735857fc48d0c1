#pragma once
// Conversion between the LCM instance_t and mapping's InstanceInfo: the only place where
// instance_t's fields are read or written.

#include <vector>

#include "daemon/lcm/lcm_types.h"
#include "mapping/instances/instance_info.h"

namespace changemon {

instance_t toInstanceMessage(const InstanceInfo& info);
InstanceInfo toInstanceInfo(const instance_t& msg);
instance_list_t toInstanceListMessage(const std::vector<InstanceInfo>& instances, int64_t utime,
                                      int64_t request_id);

}  // namespace changemon
