#pragma once
// The whole configuration of changemond and changemon: one section per component, each a
// struct with a visit() field list. Loading, validation and printing are all driven by those
// lists, so config/changemond.yaml, --set and --print-config always agree with the code.
//
// The visitor interface a visit() list may call (ranges are inclusive):
//   v.field(name, int_or_double&, doc, unit, lo, hi)
//   v.field(name, std::string&, doc)
//   v.field(name, bool&, doc)
//   v.field(name, std::vector<std::string>&, doc)
//   v.choice(name, std::string&, {"allowed", ...}, doc)
//   v.section(name, sub_struct, doc)   // doc may be omitted

#include <stdexcept>
#include <string>
#include <vector>

#include "daemon/config/service_config.h"
#include "detection/detection_config.h"
#include "mapping/core/mapping_config.h"

namespace changemon {

struct AppConfig {
  MappingConfig mapping;
  DetectionConfig detection;
  LcmConfig lcm;
  ServiceConfig service;
  StateConfig state;
  LoggingConfig logging;

  template <class Visitor>
  void visit(Visitor& v) {
    v.section("mapping", mapping,
              "Frame-to-map integration and instance association (paper, Table 2)");
    v.section("detection", detection, "The change decision (paper, Table 2: knn detector)");
    v.section("lcm", lcm, "LCM transport: where frames come from and results go");
    v.section("service", service, "The daemon's frame queue and periodic messages");
    v.section("state", state, "Persistent state, so instances and event numbers survive restarts");
    v.section("logging", logging, "Log output (stderr, optionally a rotating file)");
  }
};

// A configuration that cannot be used. The message names where (file:line or --set) and the
// key path, e.g. "changemond.yaml:12: mapping.resolution: 0 is out of range [0.005, 1] (m)";
// when several keys are wrong, one such line each.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Loads `file` ("" = built-in defaults only; an empty file is valid, a missing key keeps its
// default), then applies each "key.path=value" of `sets` in order (the value is a YAML scalar or
// flow collection, e.g. mapping.monitored_categories=[book, cup]), then checks relations
// between keys. Throws ConfigError.
AppConfig loadAppConfig(const std::string& file, const std::vector<std::string>& sets = {});
// The same for YAML text already in memory; `source_name` stands for the file in messages.
AppConfig parseAppConfig(const std::string& yaml_text, const std::string& source_name,
                         const std::vector<std::string>& sets = {});

// The configuration as YAML, every key preceded by a comment with its meaning, unit and range;
// loadAppConfig() reads it back to the same configuration. printConfig(AppConfig{}) is
// config/changemond.yaml.
std::string printConfig(const AppConfig& config);

// Every key path of the configuration ("mapping.resolution", ...), sections included.
std::vector<std::string> configKeyPaths();

}  // namespace changemon
