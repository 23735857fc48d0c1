#pragma once
// Reading JSON files: yaml-cpp parses JSON (a subset of YAML 1.2 flow style). Errors name the
// file, and the line where yaml-cpp stopped.

#include <yaml-cpp/yaml.h>

#include <stdexcept>
#include <string>

namespace changemon {

// Parses a JSON (or YAML) file; throws std::runtime_error naming the file on failure.
YAML::Node loadJsonFile(const std::string& path);
// Parses one JSON text (e.g. a JSON line); throws std::runtime_error on failure.
YAML::Node parseJson(const std::string& text);

}  // namespace changemon
