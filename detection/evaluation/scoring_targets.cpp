#include "detection/evaluation/scoring_targets.h"

#include <algorithm>
#include <stdexcept>

namespace changemon::eval {

const char* truthClassName(TruthClass truth) {
  switch (truth) {
    case TruthClass::kNoChange:
      return "no_change";
    case TruthClass::kRemoved:
      return "removed";
    case TruthClass::kAdded:
      return "added";
  }
  return "unknown";
}

namespace {

Box toBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  return Box{{lo.x(), lo.y(), lo.z()}, {hi.x(), hi.y(), hi.z()}};
}

// Index of the first session in which a moved object is at moved_to: moved_in, or else the
// second session of present_in (in session order); sessions.size() if there is none.
size_t moveSession(const GroundTruth& gt, const GroundTruthObject& o) {
  int present_seen = 0;
  for (size_t i = 0; i < gt.sessions.size(); ++i) {
    const std::string& id = gt.sessions[i].session_id;
    if (!o.moved_in.empty() ? id == o.moved_in : presentIn(o, id) && ++present_seen == 2) return i;
  }
  return gt.sessions.size();
}

// Where the object is in session `index`, or nullopt if it is absent there. A moved object is
// at its old box before its move session, at moved_to from then on; `old_place` tells which.
std::optional<Box> placeIn(const GroundTruth& gt, const GroundTruthObject& o, size_t index,
                           bool* old_place) {
  *old_place = true;
  if (!presentIn(o, gt.sessions[index].session_id)) return std::nullopt;
  if (o.change != "moved" || !o.moved_to_min || !o.moved_to_max)
    return toBox(o.bbox_min, o.bbox_max);
  if (index < moveSession(gt, o)) return toBox(o.bbox_min, o.bbox_max);
  *old_place = false;
  return toBox(*o.moved_to_min, *o.moved_to_max);
}

void checkTwoSessionChange(const GroundTruth& gt, const GroundTruthObject& o) {
  const bool in0 = presentIn(o, gt.sessions[0].session_id);
  const bool in1 = presentIn(o, gt.sessions[1].session_id);
  bool ok = (o.change == "no_change" && in0 && in1) || (o.change == "moved" && in0 && in1) ||
            (o.change == "removed" && in0 && !in1) || (o.change == "added" && !in0 && in1);
  if (!ok)
    throw std::runtime_error("ground truth object gt_id " + std::to_string(o.gt_id) + ": change '" +
                             o.change + "' disagrees with present_in");
}

void checkLater(const GroundTruth& gt, size_t later) {
  if (later == 0 || later >= gt.sessions.size())
    throw std::runtime_error("scoringTargets: session index out of range");
}

}  // namespace

bool presentIn(const GroundTruthObject& o, const std::string& session) {
  return std::find(o.present_in.begin(), o.present_in.end(), session) != o.present_in.end();
}

size_t referencePassOf(const GroundTruth& gt, const GroundTruthObject& o, size_t later) {
  checkLater(gt, later);
  if (o.change == "moved") return later - 1;
  for (size_t j = later; j-- > 0;) {
    const auto it = o.visible_fraction.find(gt.sessions[j].session_id);
    if (it != o.visible_fraction.end() && it->second >= kPlaceSeenFraction) return j;
  }
  return later - 1;
}

std::vector<Target> scoringTargets(const GroundTruth& gt, size_t later) {
  checkLater(gt, later);
  const std::string& session = gt.sessions[later].session_id;
  std::vector<Target> targets;
  for (const GroundTruthObject& o : gt.objects) {
    if (!o.monitored) continue;
    if (gt.sessions.size() == 2) checkTwoSessionChange(gt, o);
    const size_t ref = referencePassOf(gt, o, later);
    const std::string& reference = gt.sessions[ref].session_id;
    bool ref_old = true, later_old = true;
    std::optional<Box> before = placeIn(gt, o, ref, &ref_old);
    std::optional<Box> after = placeIn(gt, o, later, &later_old);
    if (!before && !after) continue;

    // The later pass's measures of the place a target's box is: the object's own, or for a
    // moved object's new place its moved_to measures (files without them: the old place's).
    const bool has_new_place_measures = !o.moved_to_visible_fraction.empty();
    auto target = [&](TruthClass truth, const Box& box, bool old_place) {
      const bool new_place = !old_place && has_new_place_measures;
      Target t;
      t.gt_id = o.gt_id;
      t.category = o.category;
      t.moved = o.change == "moved";
      t.truth = truth;
      t.box = box;
      t.reference_session = reference;
      const auto& vis = new_place ? o.moved_to_visible_fraction : o.visible_fraction;
      const auto& fu = new_place ? o.moved_to_first_observed_utime : o.first_observed_utime;
      const auto& ff = new_place ? o.moved_to_first_observed_frame : o.first_observed_frame;
      if (auto it = vis.find(session); it != vis.end()) t.visible_fraction = it->second;
      if (auto it = vis.find(reference); it != vis.end()) t.reference_visible_fraction = it->second;
      if (auto it = fu.find(session); it != fu.end()) t.first_observed_utime = it->second;
      if (auto it = ff.find(session); it != ff.end()) t.first_observed_frame = it->second;
      targets.push_back(t);
    };

    const bool moves_now = before && after && ref_old && !later_old;
    if (before && after && !moves_now) {
      target(TruthClass::kNoChange, *after, later_old);
      continue;
    }
    if (before) target(TruthClass::kRemoved, *before, ref_old);
    if (after) target(TruthClass::kAdded, *after, later_old);
  }
  return targets;
}

std::vector<Target> lateTargets(const GroundTruth& gt, size_t later,
                                const std::set<int32_t>& reported_removed,
                                const std::set<int32_t>& reported_added) {
  checkLater(gt, later);
  const std::string& session = gt.sessions[later].session_id;
  std::vector<Target> targets;
  for (const GroundTruthObject& o : gt.objects) {
    if (!o.monitored || o.change == "moved") continue;
    const size_t ref = referencePassOf(gt, o, later);
    const bool in_ref = presentIn(o, gt.sessions[ref].session_id), in_later = presentIn(o, session);
    if (in_ref != in_later) continue;  // a change of this pair: scoringTargets has it
    bool before = false, absent_before = false;
    for (size_t j = 0; j < ref; ++j) {
      const bool in_j = presentIn(o, gt.sessions[j].session_id);
      before = before || in_j;
      absent_before = absent_before || !in_j;
    }
    const bool late_removal = !in_ref && before && !reported_removed.count(o.gt_id);
    const bool late_addition = in_ref && absent_before && !reported_added.count(o.gt_id);
    if (!late_removal && !late_addition) continue;
    Target t;
    t.gt_id = o.gt_id;
    t.category = o.category;
    t.truth = late_removal ? TruthClass::kRemoved : TruthClass::kAdded;
    t.late = true;
    t.box = toBox(o.bbox_min, o.bbox_max);
    t.reference_session = gt.sessions[ref].session_id;
    if (auto it = o.visible_fraction.find(session); it != o.visible_fraction.end())
      t.visible_fraction = it->second;
    if (auto it = o.visible_fraction.find(t.reference_session); it != o.visible_fraction.end())
      t.reference_visible_fraction = it->second;
    targets.push_back(t);
  }
  return targets;
}

int scoredObjectCount(const GroundTruth& gt, size_t later) {
  int n = 0;
  for (const GroundTruthObject& o : gt.objects) {
    if (!o.monitored) continue;
    if (presentIn(o, gt.sessions[referencePassOf(gt, o, later)].session_id) ||
        presentIn(o, gt.sessions[later].session_id))
      ++n;
  }
  return n;
}

}  // namespace changemon::eval
