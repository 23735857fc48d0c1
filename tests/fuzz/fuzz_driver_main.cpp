// A deterministic stand-in for libFuzzer's main(), so the fuzz targets run in CI with any
// compiler (gcc has no libFuzzer): runs LLVMFuzzerTestOneInput over the target's seeds
// (fuzzSeeds(), tests/fuzz/*_seeds.cpp), every file given on the command line (regression inputs
// of crashes found earlier), then over seeded mutations of them: bit flips, interesting bytes,
// truncations, big-endian length fields overwritten with edge values (LCM encodes lengths that
// way), chunk deletion, duplication and insertion, splices of two inputs, dictionary tokens. No
// coverage feedback; the value is in running the same hostile inputs on every build, ideally with
// sanitizers (the *_fuzz_asan targets).
//
//   NAME [--runs N] [--max-seconds S] [--seed N] [--crash-dir DIR] [FILE|DIR ...]
//
// The inputs depend only on --seed and the seeds, never on time; --max-seconds only stops early
// (and says so). When an input crashes (abort, a sanitizer with abort_on_error=1, a signal), it is
// written to DIR/crash-<run> before the process dies, ready to become a regression file.

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);
// The target's built-in seed inputs.
std::vector<std::string> fuzzSeeds();

namespace {

// --- crash capture (async-signal-safe)
// ------------------------------------------------------------

const std::string* g_current = nullptr;  // the input being run
char g_crash_path[4096] = {0};           // "<dir>/crash-" ; the run number is appended
uint64_t g_run = 0;

void appendNumber(char* buf, size_t cap, uint64_t n) {
  char digits[24];
  int k = 0;
  do {
    digits[k++] = static_cast<char>('0' + n % 10);
    n /= 10;
  } while (n && k < 23);
  size_t len = std::strlen(buf);
  while (k > 0 && len + 1 < cap) buf[len++] = digits[--k];
  buf[len] = 0;
}

void onCrash(int sig) {
  char path[sizeof g_crash_path + 24];
  std::memcpy(path, g_crash_path, sizeof g_crash_path);
  appendNumber(path, sizeof path, g_run);
  const char msg[] = "\nfuzz driver: input crashed, written to ";
  if (write(2, msg, sizeof msg - 1) < 0) {
  }
  if (g_current && g_crash_path[0]) {
    int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      if (write(fd, g_current->data(), g_current->size()) < 0) {
      }
      close(fd);
    }
    if (write(2, path, std::strlen(path)) < 0 || write(2, "\n", 1) < 0) {
    }
  }
  signal(sig, SIG_DFL);
  raise(sig);
}

// --- mutations -----------------------------------------------------------------------------------

const char* const kDictionary[] = {
    ":",    "\n", " ",  "-",   "[",          "]",      "{",   "}",    "'",     "\"",   ",", "&a",
    "*a",   "!!", "#",  "0x",  "1e999",      "-1e999", "nan", ".inf", "-.inf", "null", "~", "=",
    "true", "0",  "-1", "1.5", "9999999999", "\t",     "? ",  "---",  "...",   "|",    ">", "%"};

constexpr int64_t kInteresting[] = {0,
                                    1,
                                    2,
                                    3,
                                    7,
                                    8,
                                    16,
                                    127,
                                    128,
                                    255,
                                    256,
                                    1000,
                                    4096,
                                    65535,
                                    65536,
                                    0x7fffffff,
                                    0x80000000,
                                    0xffffffff,
                                    -1,
                                    -2,
                                    1 << 20,
                                    1 << 24,
                                    0x7fffffffffffffff};

class Mutator {
 public:
  Mutator(uint64_t seed, const std::vector<std::string>* pool) : rng_(seed), pool_(pool) {}

  std::string next() {
    std::string s = (*pool_)[pick(pool_->size())];
    const int steps = 1 + static_cast<int>(pick(4));
    for (int i = 0; i < steps; ++i) mutate(&s);
    if (s.size() > kMaxSize) s.resize(kMaxSize);
    return s;
  }

 private:
  static constexpr size_t kMaxSize = 1 << 20;

  size_t pick(size_t n) { return n == 0 ? 0 : static_cast<size_t>(rng_() % n); }

  // A big-endian (LCM) or little-endian value of `width` bytes at a random offset.
  void overwriteInteger(std::string* s, int width) {
    if (s->size() < static_cast<size_t>(width)) return;
    int64_t v = kInteresting[pick(std::size(kInteresting))];
    if (pick(4) == 0) v = static_cast<int64_t>(s->size()) + static_cast<int64_t>(pick(5)) - 2;
    const size_t at = pick(s->size() - width + 1);
    const bool big = pick(4) != 0;
    for (int b = 0; b < width; ++b) {
      const int shift = 8 * (big ? width - 1 - b : b);
      (*s)[at + b] = static_cast<char>((static_cast<uint64_t>(v) >> shift) & 0xff);
    }
  }

  void mutate(std::string* s) {
    switch (pick(11)) {
      case 0:  // flip 1..8 bits
        if (!s->empty())
          for (size_t k = 1 + pick(8); k > 0; --k)
            (*s)[pick(s->size())] ^= static_cast<char>(1u << pick(8));
        break;
      case 1:  // an interesting byte
        if (!s->empty())
          (*s)[pick(s->size())] = static_cast<char>(kInteresting[pick(std::size(kInteresting))]);
        break;
      case 2:  // truncate
        s->resize(pick(s->size() + 1));
        break;
      case 3:
        overwriteInteger(s, 4);
        break;
      case 4:
        overwriteInteger(s, pick(2) ? 2 : 8);
        break;
      case 5: {  // delete a chunk
        if (s->empty()) break;
        const size_t at = pick(s->size()), n = 1 + pick(std::min<size_t>(64, s->size() - at));
        s->erase(at, n);
        break;
      }
      case 6: {  // duplicate a chunk
        if (s->empty()) break;
        const size_t at = pick(s->size()), n = 1 + pick(std::min<size_t>(64, s->size() - at));
        s->insert(pick(s->size() + 1), s->substr(at, n));
        break;
      }
      case 7: {  // random bytes
        std::string junk(1 + pick(16), '\0');
        for (char& c : junk) c = static_cast<char>(rng_());
        s->insert(pick(s->size() + 1), junk);
        break;
      }
      case 8: {  // splice: a prefix of this input, a suffix of another
        const std::string& other = (*pool_)[pick(pool_->size())];
        *s = s->substr(0, pick(s->size() + 1)) + other.substr(pick(other.size() + 1));
        break;
      }
      case 9:  // a dictionary token
        s->insert(pick(s->size() + 1), kDictionary[pick(std::size(kDictionary))]);
        break;
      default: {  // overwrite a range with one repeated byte
        if (s->empty()) break;
        const size_t at = pick(s->size()), n = 1 + pick(std::min<size_t>(32, s->size() - at));
        std::fill_n(s->begin() + static_cast<std::ptrdiff_t>(at), n,
                    static_cast<char>(pick(2) ? 0xff : 0));
        break;
      }
    }
  }

  std::mt19937_64 rng_;
  const std::vector<std::string>* pool_;
};

// --- main
// ------------------------------------------------------------------------------------------

void readInputs(const std::filesystem::path& path, std::vector<std::string>* out) {
  namespace fs = std::filesystem;
  std::vector<fs::path> files;
  if (fs::is_directory(path)) {
    for (const auto& entry : fs::directory_iterator(path))
      if (entry.is_regular_file() && entry.path().filename().string().rfind("README", 0) != 0)
        files.push_back(entry.path());
    std::sort(files.begin(), files.end());  // the same order on every machine
  } else {
    files.push_back(path);
  }
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    if (!in) {
      std::fprintf(stderr, "fuzz driver: cannot read %s\n", f.c_str());
      std::exit(2);
    }
    std::stringstream ss;
    ss << in.rdbuf();
    out->push_back(ss.str());
  }
}

void runOne(const std::string& input) {
  g_current = &input;
  LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t*>(input.data()), input.size());
  g_current = nullptr;
  ++g_run;
}

}  // namespace

int main(int argc, char** argv) {
  uint64_t runs = 10000, seed = 20261213;
  double max_seconds = 0;
  std::string crash_dir = ".";
  std::vector<std::string> inputs = fuzzSeeds();
  const size_t builtin = inputs.size();
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "fuzz driver: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    try {
      if (a == "--runs")
        runs = std::stoull(value());
      else if (a == "--seed")
        seed = std::stoull(value());
      else if (a == "--max-seconds")
        max_seconds = std::stod(value());
      else if (a == "--crash-dir")
        crash_dir = value();
      else if (a.rfind("--", 0) == 0) {
        std::fprintf(stderr,
                     "usage: %s [--runs N] [--max-seconds S] [--seed N] [--crash-dir DIR] "
                     "[FILE|DIR ...]\n",
                     argv[0]);
        return 2;
      } else
        readInputs(a, &inputs);
    } catch (const std::exception&) {
      std::fprintf(stderr, "fuzz driver: bad value for %s\n", a.c_str());
      return 2;
    }
  }
  if (inputs.empty()) inputs.push_back("");
  std::snprintf(g_crash_path, sizeof g_crash_path, "%s/crash-", crash_dir.c_str());
  for (int sig : {SIGABRT, SIGSEGV, SIGBUS, SIGFPE, SIGILL}) signal(sig, onCrash);

  const auto start = std::chrono::steady_clock::now();
  for (const std::string& in : inputs) runOne(in);
  Mutator mutator(seed, &inputs);
  uint64_t mutated = 0;
  bool stopped_early = false;
  for (; mutated < runs; ++mutated) {
    if (max_seconds > 0 && (mutated & 255) == 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >
            max_seconds) {
      stopped_early = true;
      break;
    }
    runOne(mutator.next());
  }
  const double took =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "fuzz driver: %zu seeds (%zu built in), %llu mutated inputs (seed %llu) in %.1f s%s\n",
      inputs.size(), builtin, static_cast<unsigned long long>(mutated),
      static_cast<unsigned long long>(seed), took,
      stopped_early ? ", stopped at --max-seconds" : "");
  return 0;
}
