// changemond: the change-monitoring service.
#include <changemon/version.h>

#include <cstdio>

#include "daemon/config/config_options.h"
#include "daemon/util/arg_parser.h"

int main(int argc, char** argv) {
  using namespace changemon;
  ArgParser args("changemond",
                 "Builds a labelled map from RGB-D frames received over LCM and publishes "
                 "change events.");
  ConfigOptions config_options;
  config_options.addTo(args);
  bool print_config = false, version = false;
  args.flag("print-config", "print the effective configuration as YAML and exit", &print_config);
  args.flag("version", "print the version and exit", &version);
  if (auto code = args.parse(argc, argv)) return *code;
  if (version) {
    std::printf("changemond %s\n", CHANGEMON_VERSION);
    return 0;
  }
  AppConfig config;
  try {
    config = config_options.load();
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "changemond: configuration error:\n%s\n", e.what());
    return 2;
  }
  if (print_config) {
    std::fputs(printConfig(config).c_str(), stdout);
    return 0;
  }
  std::fprintf(stderr, "changemond: the service is not built yet (see issue [5/6])\n");
  return 1;
}
