#pragma once
// Typed access to fields of a parsed JSON object (yaml-cpp node) whose errors name the field's
// path, e.g. "objects[3].bbox_min: expected 3 numbers". Readers of ground truth, event journals
// and other JSON inputs use these so every bad field is reported the same way. Callers add the
// file name (and line) in front. Unknown keys are not an error: readers stay compatible with
// files that carry more fields.

#include <yaml-cpp/yaml.h>

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace changemon::json {

// "parent.key", or "key" when parent is empty (the document root).
std::string childPath(const std::string& parent, const std::string& key);
// "parent[i]".
std::string indexPath(const std::string& parent, size_t index);

// Throws std::runtime_error("<path>: <what>").
[[noreturn]] void fail(const std::string& path, const std::string& what);

void expectObject(const YAML::Node& node, const std::string& path);
void expectArray(const YAML::Node& node, const std::string& path);

// The member `key` of object `obj` (at `path`); throws "<path>.<key>: missing" if absent.
YAML::Node member(const YAML::Node& obj, const std::string& path, const std::string& key);
bool hasMember(const YAML::Node& obj, const std::string& key);

// Scalars. Numbers must be unquoted JSON numbers, strings quoted JSON strings.
double asDouble(const YAML::Node& node, const std::string& path);
int64_t asInt64(const YAML::Node& node, const std::string& path);
int32_t asInt32(const YAML::Node& node, const std::string& path);
// Accepts 0..2^64-1 and, for values JsonWriter wrote through int64, negative numbers too.
uint64_t asUint64(const YAML::Node& node, const std::string& path);
bool asBool(const YAML::Node& node, const std::string& path);
std::string asString(const YAML::Node& node, const std::string& path);
std::array<double, 3> asVec3(const YAML::Node& node, const std::string& path);

// member() + as*() in one call: required fields.
inline double getDouble(const YAML::Node& obj, const std::string& path, const std::string& key) {
  return asDouble(member(obj, path, key), childPath(path, key));
}
inline int64_t getInt64(const YAML::Node& obj, const std::string& path, const std::string& key) {
  return asInt64(member(obj, path, key), childPath(path, key));
}
inline int32_t getInt32(const YAML::Node& obj, const std::string& path, const std::string& key) {
  return asInt32(member(obj, path, key), childPath(path, key));
}
inline bool getBool(const YAML::Node& obj, const std::string& path, const std::string& key) {
  return asBool(member(obj, path, key), childPath(path, key));
}
inline std::string getString(const YAML::Node& obj, const std::string& path,
                             const std::string& key) {
  return asString(member(obj, path, key), childPath(path, key));
}
inline std::array<double, 3> getVec3(const YAML::Node& obj, const std::string& path,
                                     const std::string& key) {
  return asVec3(member(obj, path, key), childPath(path, key));
}

}  // namespace changemon::json
