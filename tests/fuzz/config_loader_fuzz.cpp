// libFuzzer target for the configuration loader: arbitrary bytes as a YAML config file, and
// after the first NUL byte one --set assignment per line (at most kMaxSets: a command line has a
// few; hundreds of unknown keys would each pay for a "did you mean" search over every key and
// slow libFuzzer down a hundredfold without reaching new code). Loading may only ever throw
// ConfigError; a crash, a sanitizer report or any other exception is a bug. A configuration
// that loads must print (printConfig) to YAML that loads back to the same printout. CI runs it
// through the smoke driver (ctest -R fuzz_config_loader) and for a minute coverage-guided with
// libFuzzer (scripts/fuzz.sh); by hand:
//
//   scripts/fuzz.sh --seconds 300 --target config_loader
//
// which builds it (CXX=clang++, -DCHANGEMON_FUZZ=ON, in build-fuzz/), writes the seeds with
// config_loader_fuzz_seeds and adds tests/fuzz/regressions/config_loader/ to the corpus.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "daemon/config/app_config.h"

namespace {
constexpr size_t kMaxSets = 16;
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace changemon;
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::string yaml = input;
  std::vector<std::string> sets;
  if (size_t nul = input.find('\0'); nul != std::string::npos) {
    yaml = input.substr(0, nul);
    for (size_t start = nul + 1; start <= input.size() && sets.size() < kMaxSets;) {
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
