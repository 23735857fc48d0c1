#pragma once
// Seeding of the simulator's random streams. Every stream is derived from (seed, purpose,
// indices) so that a frame's noise does not depend on how many numbers other parts drew before
// it: output is byte-identical for the same seed and independent of generation order.

#include <cmath>
#include <cstdint>
#include <random>
#include <string_view>

namespace changemon::sim {

inline uint64_t splitMix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// FNV-1a of the purpose string; stable across platforms and compilers (unlike std::hash).
inline uint64_t purposeHash(std::string_view purpose) {
  uint64_t h = 1469598103934665603ULL;
  for (char c : purpose) h = (h ^ static_cast<uint8_t>(c)) * 1099511628211ULL;
  return h;
}

inline std::mt19937_64 makeRng(uint64_t seed, std::string_view purpose, uint64_t a = 0,
                               uint64_t b = 0) {
  uint64_t s = splitMix64(seed ^ purposeHash(purpose));
  s = splitMix64(s ^ a);
  s = splitMix64(s ^ (b * 0x632be59bd9b4e019ULL));
  return std::mt19937_64(s);
}

// Distributions from <random> are implementation-defined in their use of the engine; these
// are not, so the same seed gives the same numbers with any standard library.
inline double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);
}
inline double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * uniform01(rng);
}
// Integer in [lo, hi] (inclusive).
inline int uniformInt(std::mt19937_64& rng, int lo, int hi) {
  if (hi <= lo) return lo;
  return lo + static_cast<int>(rng() % static_cast<uint64_t>(hi - lo + 1));
}
inline bool bernoulli(std::mt19937_64& rng, double p) { return uniform01(rng) < p; }
// Standard normal by Box-Muller (one value per call; deterministic).
inline double gaussian(std::mt19937_64& rng) {
  double u1 = uniform01(rng);
  double u2 = uniform01(rng);
  if (u1 < 1e-300) u1 = 1e-300;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

// Box-Muller using both values of each pair: half the cost of gaussian() in hot loops.
class GaussianPairs {
 public:
  double next(std::mt19937_64& rng) {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = uniform01(rng);
    const double u2 = uniform01(rng);
    if (u1 < 1e-300) u1 = 1e-300;
    const double r = std::sqrt(-2.0 * std::log(u1)), a = 6.283185307179586 * u2;
    spare_ = r * std::sin(a);
    has_spare_ = true;
    return r * std::cos(a);
  }

 private:
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace changemon::sim
