// Writes a fuzz target's built-in seeds (fuzzSeeds(), tests/fuzz/*_seeds.cpp: the same ones the
// smoke driver starts from) as files, one per seed, for libFuzzer's corpus directory. Usage:
// <target>_fuzz_seeds DIR
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

std::vector<std::string> fuzzSeeds();

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s DIR\n", argv[0]);
    return 2;
  }
  std::filesystem::create_directories(argv[1]);
  const std::vector<std::string> seeds = fuzzSeeds();
  for (size_t i = 0; i < seeds.size(); ++i) {
    const std::string path = std::string(argv[1]) + "/seed-" + std::to_string(i);
    FILE* out = std::fopen(path.c_str(), "wb");
    bool ok = out != nullptr;
    if (out) {
      ok = std::fwrite(seeds[i].data(), 1, seeds[i].size(), out) == seeds[i].size();
      ok = std::fclose(out) == 0 && ok;
    }
    if (!ok) {
      std::fprintf(stderr, "cannot write %s\n", path.c_str());
      return 1;
    }
  }
  return 0;
}
