#include "detection/evaluation/event_matching.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <tuple>

namespace changemon::eval {

double boxIoU(const Box& a, const Box& b) {
  double inter = 1, va = 1, vb = 1;
  for (int i = 0; i < 3; ++i) {
    inter *= std::max(0.0, std::min(a.max[i], b.max[i]) - std::max(a.min[i], b.min[i]));
    va *= a.max[i] - a.min[i];
    vb *= b.max[i] - b.min[i];
  }
  const double uni = va + vb - inter;
  return uni > 0 ? inter / uni : 0.0;
}

bool centreInGrownBox(const Box& inner, const Box& outer, double margin) {
  for (int i = 0; i < 3; ++i) {
    const double c = 0.5 * (inner.min[i] + inner.max[i]);
    if (c < outer.min[i] - margin || c > outer.max[i] + margin) return false;
  }
  return true;
}

Box eventBox(const ChangeEvent& e) { return Box{e.bbox_min, e.bbox_max}; }

double centreDistanceToBox(const Box& inner, const Box& outer) {
  double d2 = 0;
  for (int i = 0; i < 3; ++i) {
    const double c = 0.5 * (inner.min[i] + inner.max[i]);
    const double out = std::max({0.0, outer.min[i] - c, c - outer.max[i]});
    d2 += out * out;
  }
  return std::sqrt(d2);
}

namespace {

// REMOVED and RETURNED speak of the reference pass's places, ADDED of the later pass's.
bool kindCanMatch(ChangeKind kind, TruthClass truth) {
  if (truth == TruthClass::kNoChange) return true;
  return kind == ChangeKind::kAdded ? truth == TruthClass::kAdded : truth == TruthClass::kRemoved;
}

struct Candidate {
  double iou;
  size_t event, target;
};

}  // namespace

std::vector<EventMatch> matchEvents(const std::vector<Target>& targets,
                                    const std::vector<ChangeEvent>& events,
                                    const MatchParams& params) {
  std::vector<EventMatch> result(events.size());
  for (ChangeKind kind : {ChangeKind::kRemoved, ChangeKind::kAdded, ChangeKind::kReturned}) {
    // Each event's best target: the highest IoU, then the nearest box (a tiny event box overlaps
    // nothing much), then the earlier target.
    std::vector<Candidate> best;
    for (size_t e = 0; e < events.size(); ++e) {
      if (events[e].kind != kind) continue;
      const Box eb = eventBox(events[e]);
      std::optional<Candidate> pick;
      double pick_distance = 0;
      for (size_t t = 0; t < targets.size(); ++t) {
        if (targets[t].category != events[e].category || !kindCanMatch(kind, targets[t].truth))
          continue;
        const double iou = boxIoU(eb, targets[t].box);
        if (iou < params.min_iou && !centreInGrownBox(eb, targets[t].box, params.centre_margin_m))
          continue;
        const double distance = centreDistanceToBox(eb, targets[t].box);
        if (!pick || iou > pick->iou || (iou == pick->iou && distance < pick_distance)) {
          pick = Candidate{iou, e, t};
          pick_distance = distance;
        }
      }
      if (pick) best.push_back(*pick);
    }
    auto order = [&](const Candidate& c) {
      return std::make_tuple(-c.iou, events[c.event].utime, events[c.event].event_seq, c.event);
    };
    std::sort(best.begin(), best.end(),
              [&](const Candidate& a, const Candidate& b) { return order(a) < order(b); });
    std::vector<bool> target_taken(targets.size(), false);
    for (const Candidate& c : best) {
      if (target_taken[c.target]) {
        result[c.event].lost_to_other_event = true;
        continue;
      }
      result[c.event] = {c.target, c.iou, false};
      target_taken[c.target] = true;
    }
  }
  return result;
}

}  // namespace changemon::eval
