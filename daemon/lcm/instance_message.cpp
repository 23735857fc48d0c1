#include "daemon/lcm/instance_message.h"

#include <algorithm>

namespace changemon {

instance_t toInstanceMessage(const InstanceInfo& info) {
  instance_t m;
  m.id = info.id;
  m.category = info.category;
  m.state = static_cast<int8_t>(info.state);
  std::copy(info.bbox_min.begin(), info.bbox_min.end(), m.bbox_min);
  std::copy(info.bbox_max.begin(), info.bbox_max.end(), m.bbox_max);
  m.voxel_count = info.voxel_count;
  m.points_seen = info.points_seen;
  m.frames_seen = info.frames_seen;
  m.first_seen_utime = info.first_seen_utime;
  m.last_seen_utime = info.last_seen_utime;
  m.first_session = info.first_session;
  m.last_session = info.last_session;
  return m;
}

InstanceInfo toInstanceInfo(const instance_t& m) {
  InstanceInfo info;
  info.id = m.id;
  info.category = m.category;
  info.state = m.state >= 0 && m.state <= 3 ? static_cast<InstanceState>(m.state)
                                            : InstanceState::kUnverified;
  std::copy(std::begin(m.bbox_min), std::end(m.bbox_min), info.bbox_min.begin());
  std::copy(std::begin(m.bbox_max), std::end(m.bbox_max), info.bbox_max.begin());
  info.voxel_count = m.voxel_count;
  info.points_seen = m.points_seen;
  info.frames_seen = m.frames_seen;
  info.first_seen_utime = m.first_seen_utime;
  info.last_seen_utime = m.last_seen_utime;
  info.first_session = m.first_session;
  info.last_session = m.last_session;
  return info;
}

instance_list_t toInstanceListMessage(const std::vector<InstanceInfo>& instances, int64_t utime,
                                      int64_t request_id) {
  instance_list_t list;
  list.utime = utime;
  list.request_id = request_id;
  for (const auto& info : instances) list.instances.push_back(toInstanceMessage(info));
  list.num_instances = static_cast<int32_t>(list.instances.size());
  return list;
}

}  // namespace changemon
