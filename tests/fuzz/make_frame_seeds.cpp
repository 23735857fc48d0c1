// Writes a seed corpus for frame_decoder_fuzz (tests/fuzz/frame_seeds.h). Usage:
// frame_decoder_fuzz_seeds DIR
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "tests/fuzz/frame_seeds.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s DIR\n", argv[0]);
    return 2;
  }
  std::filesystem::create_directories(argv[1]);
  for (int variant = 0; variant < changemon::fuzz::kFrameSeedCount; ++variant) {
    const std::vector<uint8_t> buf = changemon::fuzz::frameSeedBytes(variant);
    const std::string path = std::string(argv[1]) + "/seed-" + std::to_string(variant);
    FILE* out = std::fopen(path.c_str(), "wb");
    if (!out || std::fwrite(buf.data(), 1, buf.size(), out) != buf.size()) {
      std::fprintf(stderr, "cannot write %s\n", path.c_str());
      return 1;
    }
    std::fclose(out);
  }
  return 0;
}
