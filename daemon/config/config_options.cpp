#include "daemon/config/config_options.h"

namespace changemon {

void ConfigOptions::addTo(ArgParser& parser) {
  parser.option("config", "FILE", "YAML configuration (default: the built-in defaults)", &file);
  parser.repeated("set", "KEY=VALUE",
                  "override one configuration key, e.g. mapping.resolution=0.05 or "
                  "mapping.monitored_categories=[book,cup]",
                  &sets);
}

AppConfig ConfigOptions::load() const { return loadAppConfig(file, sets); }

}  // namespace changemon
