#include "mapping/instances/instance_info.h"

namespace changemon {

const char* instanceStateName(InstanceState state) {
  switch (state) {
    case InstanceState::kTentative:
      return "tentative";
    case InstanceState::kPresent:
      return "present";
    case InstanceState::kRemoved:
      return "removed";
    case InstanceState::kUnverified:
      return "unverified";
  }
  return "unknown";
}

bool parseInstanceState(const std::string& name, InstanceState* out) {
  for (InstanceState s : {InstanceState::kTentative, InstanceState::kPresent,
                          InstanceState::kRemoved, InstanceState::kUnverified}) {
    if (name == instanceStateName(s)) {
      *out = s;
      return true;
    }
  }
  return false;
}

void writeInstanceJson(JsonWriter& w, const InstanceInfo& info) {
  w.beginObject();
  w.field("id", info.id);
  w.field("category", info.category);
  w.field("state", instanceStateName(info.state));
  w.key("bbox_min").beginArray();
  for (double v : info.bbox_min) w.value(v);
  w.endArray();
  w.key("bbox_max").beginArray();
  for (double v : info.bbox_max) w.value(v);
  w.endArray();
  w.field("voxel_count", info.voxel_count);
  w.field("points_seen", info.points_seen);
  w.field("frames_seen", info.frames_seen);
  w.field("first_seen_utime", info.first_seen_utime);
  w.field("last_seen_utime", info.last_seen_utime);
  w.field("first_session", info.first_session);
  w.field("last_session", info.last_session);
  w.endObject();
}

std::string instancesToJson(const std::vector<InstanceInfo>& instances, bool pretty) {
  JsonWriter w(pretty);
  w.beginArray();
  for (const auto& info : instances) writeInstanceJson(w, info);
  w.endArray();
  return w.str();
}

}  // namespace changemon
