#include "mapping/io/json_fields.h"

#include <cmath>
#include <limits>

namespace changemon::json {

std::string childPath(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

std::string indexPath(const std::string& parent, size_t index) {
  return parent + "[" + std::to_string(index) + "]";
}

void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error((path.empty() ? std::string("document") : path) + ": " + what);
}

void expectObject(const YAML::Node& node, const std::string& path) {
  if (!node.IsMap()) fail(path, "expected an object");
}

void expectArray(const YAML::Node& node, const std::string& path) {
  if (!node.IsSequence()) fail(path, "expected an array");
}

bool hasMember(const YAML::Node& obj, const std::string& key) {
  return obj.IsMap() && obj[key].IsDefined();
}

YAML::Node member(const YAML::Node& obj, const std::string& path, const std::string& key) {
  expectObject(obj, path);
  YAML::Node n = obj[key];
  if (!n.IsDefined()) fail(childPath(path, key), "missing");
  return n;
}

namespace {

// yaml-cpp tags plain (unquoted) scalars "?" and quoted ones "!": JSON numbers and booleans are
// plain, JSON strings quoted.
bool isPlainScalar(const YAML::Node& node) { return node.IsScalar() && node.Tag() == "?"; }

template <class T>
T convertPlain(const YAML::Node& node, const std::string& path, const char* expected) {
  if (!isPlainScalar(node)) fail(path, std::string("expected ") + expected);
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    fail(path, std::string("expected ") + expected + ", got '" + node.Scalar() + "'");
  }
}

}  // namespace

double asDouble(const YAML::Node& node, const std::string& path) {
  double d = convertPlain<double>(node, path, "a number");
  if (!std::isfinite(d)) fail(path, "expected a finite number, got '" + node.Scalar() + "'");
  return d;
}

int64_t asInt64(const YAML::Node& node, const std::string& path) {
  return convertPlain<int64_t>(node, path, "an integer");
}

int32_t asInt32(const YAML::Node& node, const std::string& path) {
  return convertPlain<int32_t>(node, path, "a 32-bit integer");
}

uint64_t asUint64(const YAML::Node& node, const std::string& path) {
  if (isPlainScalar(node) && !node.Scalar().empty() && node.Scalar()[0] == '-')
    return static_cast<uint64_t>(asInt64(node, path));
  return convertPlain<uint64_t>(node, path, "an unsigned integer");
}

bool asBool(const YAML::Node& node, const std::string& path) {
  if (!isPlainScalar(node) || (node.Scalar() != "true" && node.Scalar() != "false"))
    fail(path, "expected true or false");
  return node.Scalar() == "true";
}

std::string asString(const YAML::Node& node, const std::string& path) {
  if (!node.IsScalar() || node.Tag() != "!") fail(path, "expected a string");
  return node.Scalar();
}

std::array<double, 3> asVec3(const YAML::Node& node, const std::string& path) {
  if (!node.IsSequence() || node.size() != 3) fail(path, "expected 3 numbers");
  std::array<double, 3> v{};
  for (size_t i = 0; i < 3; ++i) {
    if (!isPlainScalar(node[i])) fail(path, "expected 3 numbers");
    v[i] = asDouble(node[i], indexPath(path, i));
  }
  return v;
}

}  // namespace changemon::json
