#pragma once
// What the events of one later pass are scored against: the truth of every monitored object for
// one pass pair (reference pass -> later pass), derived from ground_truth.json.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "mapping/simulation/ground_truth.h"

namespace changemon::eval {

// Axis-aligned box, world metres.
struct Box {
  std::array<double, 3> min{};
  std::array<double, 3> max{};
};

enum class TruthClass { kNoChange = 0, kRemoved = 1, kAdded = 2 };
const char* truthClassName(TruthClass truth);  // "no_change", "removed", "added"

// One scored unit of a pass pair: a monitored object that stayed ("no_change"), the removal at
// an object's place in the reference pass ("removed"), or an addition at its place in the later
// pass ("added"). A moved object gives two targets: removed at the old box, added at the new.
struct Target {
  int32_t gt_id = 0;
  std::string category;
  TruthClass truth = TruthClass::kNoChange;
  bool moved = false;
  Box box;
  // The later pass's measures of this object (see GroundTruthObject); a missing
  // visible_fraction counts as 0 (no frame saw it).
  double visible_fraction = 0;
  double reference_visible_fraction = 0;  // the reference pass's of the same place (0: none)
  std::optional<int64_t> first_observed_utime;
  std::optional<int32_t> first_observed_frame;
};

// Targets of the pair (sessions[later - 1], sessions[later]) over the monitored objects, in
// ground-truth order. An object present in neither pass gives none. Presence comes from
// present_in; with exactly two sessions `change` must agree with it (throws
// std::runtime_error naming the gt_id otherwise). Needs 1 <= later < sessions.size().
std::vector<Target> scoringTargets(const GroundTruth& gt, size_t later);

// Number of monitored objects present in either pass of the pair.
int scoredObjectCount(const GroundTruth& gt, size_t later);

}  // namespace changemon::eval
