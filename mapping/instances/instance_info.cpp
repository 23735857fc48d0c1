#include "mapping/instances/instance_info.h"

#include <stdexcept>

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
  writeInstanceFields(w, info);
  w.endObject();
}

void writeInstanceFields(JsonWriter& w, const InstanceInfo& info) {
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
}

std::string instancesToJson(const std::vector<InstanceInfo>& instances, bool pretty) {
  JsonWriter w(pretty);
  w.beginArray();
  for (const auto& info : instances) writeInstanceJson(w, info);
  w.endArray();
  return w.str();
}

InstanceInfo instanceFromJson(const YAML::Node& n) {
  auto need = [&](const char* key) {
    if (!n[key]) throw std::runtime_error(std::string("missing '") + key + "'");
    return n[key];
  };
  auto readCorner = [&](const char* key, std::array<double, 3>* corner) {
    const YAML::Node v = need(key);
    if (!v.IsSequence() || v.size() != 3)
      throw std::runtime_error(std::string("'") + key + "' is not a list of 3 numbers");
    for (size_t a = 0; a < 3; ++a) (*corner)[a] = v[a].as<double>();
  };
  InstanceInfo info;
  try {
    info.id = need("id").as<int64_t>();
    info.category = need("category").as<std::string>();
    if (!parseInstanceState(need("state").as<std::string>(), &info.state))
      throw std::runtime_error("unknown state '" + n["state"].as<std::string>() + "'");
    readCorner("bbox_min", &info.bbox_min);
    readCorner("bbox_max", &info.bbox_max);
    if (n["voxel_count"]) info.voxel_count = n["voxel_count"].as<int32_t>();
    if (n["points_seen"]) info.points_seen = n["points_seen"].as<int64_t>();
    if (n["frames_seen"]) info.frames_seen = n["frames_seen"].as<int32_t>();
    if (n["first_seen_utime"]) info.first_seen_utime = n["first_seen_utime"].as<int64_t>();
    if (n["last_seen_utime"]) info.last_seen_utime = n["last_seen_utime"].as<int64_t>();
    if (n["first_session"]) info.first_session = n["first_session"].as<std::string>();
    if (n["last_session"]) info.last_session = n["last_session"].as<std::string>();
  } catch (const YAML::Exception& e) {
    throw std::runtime_error("a field has the wrong type (" + e.msg + ")");
  }
  return info;
}

}  // namespace changemon
