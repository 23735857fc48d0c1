// Built-in seeds of the config loader smoke driver (tests/fuzz/fuzz_driver_main.cpp): the shipped
// configuration, small files touching each section and value type, and --set lines after a NUL
// (the target's input format, config_loader_fuzz.cpp).
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

std::vector<std::string> fuzzSeeds() {
  std::vector<std::string> seeds;
  std::ifstream shipped(CHANGEMON_SOURCE_DIR "/config/changemond.yaml");
  std::stringstream ss;
  ss << shipped.rdbuf();
  seeds.push_back(ss.str());
  seeds.push_back("");
  seeds.push_back("mapping:\n  resolution: 0.05\n  monitored_categories: [book, cup]\n");
  seeds.push_back("detection:\n  detector: knn\n  min_coverage: 0.7\n");
  seeds.push_back("service:\n  queue_capacity: 16\n  status_period_s: 0.5\n");
  seeds.push_back("lcm:\n  input_url: memq://\n  frames_channel: FRAMES\n");
  seeds.push_back("state:\n  directory: /tmp/x\n  keep_generations: 3\nlogging:\n  level: debug\n");
  seeds.push_back(std::string("mapping:\n  n_sample: 100\n") + '\0' +
                  "mapping.resolution=0.1\nlcm.input_url=memq://\nlogging.level=warn");
  seeds.push_back(std::string("") + '\0' + "mapping.monitored_categories=[book,cup]\n" +
                  "detection.detector=visibility");
  // Strings the printer must quote or escape (print/reload is checked), a bool, list edge cases.
  seeds.push_back(
      "state:\n  directory: \"a\\\"b\\\\c\\n\\t\\x85\\u2028\\ufeff\\0 \"\n"
      "logging:\n  file: \"null\"\n  event_lines: no\n");
  seeds.push_back("mapping:\n  monitored_categories: [\"a, b\", \"\", \"[z]\", \"- x\"]\n");
  seeds.push_back(std::string("lcm:\n  events_channel: X\n") + '\0' +
                  "mapping.min_range=6.0\nlogging.file='# not a comment'");
  return seeds;
}
