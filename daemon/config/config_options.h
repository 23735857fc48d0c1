#pragma once
// --config FILE and --set key.path=value (repeatable): how every command of both binaries
// takes its configuration.

#include <string>
#include <vector>

#include "daemon/config/app_config.h"
#include "daemon/util/arg_parser.h"

namespace changemon {

struct ConfigOptions {
  std::string file;               // "" = built-in defaults
  std::vector<std::string> sets;  // "key.path=value", applied in order after the file

  // Registers --config and --set on `parser`, writing into this object.
  void addTo(ArgParser& parser);
  // loadAppConfig(file, sets); throws ConfigError.
  AppConfig load() const;
};

}  // namespace changemon
