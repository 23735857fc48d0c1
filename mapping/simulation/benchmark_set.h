#pragma once
// The fixed benchmark set of `changemon sim --benchmark`: scene pairs with fixed seeds that
// cover every preset and noise level. Later issues report their numbers on it; unit tests use
// their own seeds.

#include <string>
#include <vector>

#include "mapping/simulation/ground_truth.h"
#include "mapping/simulation/simulator.h"

namespace changemon::sim {

struct BenchmarkEntry {
  std::string name;         // directory name, e.g. "office-default"
  std::string noise_level;  // clean, default or heavy
  SimOptions options;
};

// The set, in a fixed order. frames_per_session 0 keeps each entry's own frame count.
std::vector<BenchmarkEntry> benchmarkSet(int frames_per_session = 0);

// Counts of one scene pair's ground truth (monitored objects only), for the summary table.
struct BenchmarkCounts {
  int objects = 0;  // monitored objects in any pass
  int removed = 0, added = 0, moved = 0;
  int unobserved_removed = 0;  // removed or moved away, later visible fraction below 0.1
  int64_t frames = 0;
};
BenchmarkCounts countGroundTruth(const GroundTruth& gt);

// The minimum totals the set guarantees (checked by the tests and at generation).
constexpr int kBenchmarkMinObjects = 300;
constexpr int kBenchmarkMinRemoved = 60;
constexpr int kBenchmarkMinAdded = 25;

}  // namespace changemon::sim
