#pragma once
// What the events of one later pass are scored against: the truth of every monitored object for
// one pass pair (reference pass -> later pass), derived from ground_truth.json.

#include <array>
#include <cstdint>
#include <optional>
#include <set>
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
  std::string reference_session;          // the object's reference pass (referencePassOf)
  // A change of an earlier pass that no event has reported yet (lateTargets): an event that
  // reports it now is true, and late; its pass is not charged with missing it.
  bool late = false;
  std::optional<int64_t> first_observed_utime;
  std::optional<int32_t> first_observed_frame;
};

// Whether the object is in the scene in `session` (its present_in lists it).
bool presentIn(const GroundTruthObject& o, const std::string& session);

// Below this visible fraction a pass did not see a place: no evidence there could justify an
// event (the "unobservable" bucket of change_metrics.h).
constexpr double kPlaceSeenFraction = 0.1;

// The pass whose state of object `o` the events of pass `later` are judged against: the latest
// earlier pass that saw its place (visible_fraction >= kPlaceSeenFraction), else the pass just
// before. A rig that re-scans a room does not look at every shelf in every pass: a book taken
// away while the rig looked elsewhere is news in the first pass that sees its place again, and
// a book put there unseen is an addition then, not an object that was always present. With two
// passes this is always the first. A moved object is judged against the pass just before (its
// two places are seen in different passes). Needs 1 <= later < sessions.size().
size_t referencePassOf(const GroundTruth& gt, const GroundTruthObject& o, size_t later);

// Targets of pass `later` over the monitored objects, in ground-truth order, each object's
// against its reference pass (referencePassOf). An object present in neither pass gives none.
// Presence comes from present_in; with exactly two sessions `change` must agree with it
// (throws std::runtime_error naming the gt_id otherwise). Needs 1 <= later < sessions.size().
std::vector<Target> scoringTargets(const GroundTruth& gt, size_t later);

// The changes of earlier passes still unreported as pass `later` is scored: an object that left
// before its reference pass (absent there and now, present in a pass before), whose removal no
// event has matched (not in `reported_removed`); and one that came before its reference pass
// (present there and now, absent in a pass before) whose addition none has (`reported_added`).
// Evidence builds up over passes, so a removal the pass that saw it left undecided can be
// decided in the first frames of the next; scored against the reference pass alone, that event
// would fall on a neighbour. Put before scoringTargets' targets: an ADDED on a late addition
// goes to it rather than to the same object's no_change target. None with two passes.
std::vector<Target> lateTargets(const GroundTruth& gt, size_t later,
                                const std::set<int32_t>& reported_removed,
                                const std::set<int32_t>& reported_added);

// Number of monitored objects present in their reference pass or in pass `later`.
int scoredObjectCount(const GroundTruth& gt, size_t later);

}  // namespace changemon::eval
