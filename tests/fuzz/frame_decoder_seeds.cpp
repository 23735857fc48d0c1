// Built-in seeds of the frame decoder smoke driver (tests/fuzz/fuzz_driver_main.cpp): the small
// valid frames of frame_seeds.h, without their fingerprint (the target also tries them with it).
#include <string>
#include <vector>

#include "tests/fuzz/frame_seeds.h"

std::vector<std::string> fuzzSeeds() {
  std::vector<std::string> seeds;
  for (int variant = 0; variant < changemon::fuzz::kFrameSeedCount; ++variant) {
    const std::vector<uint8_t> bytes = changemon::fuzz::frameSeedBytes(variant);
    seeds.emplace_back(bytes.begin(), bytes.end());
  }
  return seeds;
}
