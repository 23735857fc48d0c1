// libFuzzer target for the configuration loader: arbitrary bytes as a YAML config file, and
// after the first NUL byte one --set assignment per line. Loading may only ever throw
// ConfigError; a crash, a sanitizer report or any other exception is a bug. A configuration
// that loads must print (printConfig) to YAML that loads back to the same printout. CI runs it
// through the smoke driver (ctest -R fuzz_config_loader); coverage-guided with libFuzzer:
//
//   CXX=clang++ cmake -S . -B build-fuzz -DCHANGEMON_FUZZ=ON
//   cmake --build build-fuzz --target config_loader_fuzz
//   mkdir -p config-corpus && cp config/changemond.yaml config-corpus/
//   build-fuzz/tests/fuzz/config_loader_fuzz config-corpus -max_total_time=300 -rss_limit_mb=1024
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "daemon/config/app_config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace changemon;
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::string yaml = input;
  std::vector<std::string> sets;
  if (size_t nul = input.find('\0'); nul != std::string::npos) {
    yaml = input.substr(0, nul);
    for (size_t start = nul + 1; start <= input.size();) {
      size_t end = std::min(input.find('\n', start), input.size());
      sets.push_back(input.substr(start, end - start));
      start = end + 1;
    }
  }
  AppConfig config;
  try {
    config = parseAppConfig(yaml, "fuzz.yaml", sets);
  } catch (const ConfigError&) {
    return 0;  // rejected with a message: fine
  }
  const std::string printed = printConfig(config);
  try {
    if (printConfig(parseAppConfig(printed, "printed.yaml")) == printed) return 0;
    std::fprintf(stderr, "printConfig output does not reload to itself:\n%s\n", printed.c_str());
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "printConfig output does not load: %s\n%s\n", e.what(), printed.c_str());
  }
  std::abort();
}
