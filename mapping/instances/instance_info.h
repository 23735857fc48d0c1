#pragma once
// What the outside sees of one instance: exactly instance_t's fields (lcmtypes/instance_t.lcm),
// with the same names in JSON (instances.json, tool output), so export, the daemon and the tools
// all share one writer.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "mapping/io/json_writer.h"

namespace changemon {

// Values equal instance_t's constants.
enum class InstanceState : int8_t {
  kTentative = 0,   // not yet confirmed (too few points or frames): not monitored
  kPresent = 1,     // confirmed and, as far as the evidence goes, there
  kRemoved = 2,     // set by the detection loop
  kUnverified = 3,  // set by the detection loop: confirmed but not re-observed enough to tell
};

const char* instanceStateName(InstanceState state);  // "tentative", "present", ...
bool parseInstanceState(const std::string& name, InstanceState* out);

struct InstanceInfo {
  int64_t id = 0;
  std::string category;
  InstanceState state = InstanceState::kTentative;
  std::array<double, 3> bbox_min{};  // world, metres (outer faces of the footprint's voxels)
  std::array<double, 3> bbox_max{};
  int32_t voxel_count = 0;
  int64_t points_seen = 0;
  int32_t frames_seen = 0;
  int64_t first_seen_utime = 0;
  int64_t last_seen_utime = 0;
  std::string first_session;
  std::string last_session;
};

// One JSON object with instance_t's field names; state as its name.
void writeInstanceJson(JsonWriter& w, const InstanceInfo& info);
// The same fields into an object the caller opened (to add fields of its own).
void writeInstanceFields(JsonWriter& w, const InstanceInfo& info);
// One such object read back (unknown fields are ignored); throws std::runtime_error naming the
// field that is missing or wrong.
InstanceInfo instanceFromJson(const YAML::Node& node);
// The instances.json document: a JSON list of such objects.
std::string instancesToJson(const std::vector<InstanceInfo>& instances, bool pretty = true);

}  // namespace changemon
