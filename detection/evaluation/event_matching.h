#pragma once
// Which ground-truth target each change event of a pass stands for.
//
// An event matches a target of the same category whose box overlaps the event's box with
// IoU >= min_iou, or whose box, grown by centre_margin_m on every side, contains the event box's
// centre. REMOVED and RETURNED events are matched against the reference-pass places (targets
// "no_change" and "removed"), ADDED events against the later-pass places ("no_change" and
// "added"). As in object-detection benchmarks (PASCAL VOC, COCO), an event stands for the one
// target it overlaps best (highest IoU, then the nearest box, then the earlier target), and each
// target matches at most one event of each kind: of the events that stand for it, the highest
// IoU wins, ties go to the earliest event (utime, then event_seq, then input order). The others
// are duplicates: they are not passed on to a neighbour (a second REMOVED for the top of a
// removed book would otherwise count as a REMOVED of the present book beside it).

#include <optional>
#include <vector>

#include "detection/core/change_event.h"
#include "detection/evaluation/scoring_targets.h"

namespace changemon::eval {

struct MatchParams {
  double min_iou = 0.25;
  double centre_margin_m = 0.05;
};

double boxIoU(const Box& a, const Box& b);  // 0 for boxes without volume
// The centre of `inner` lies inside `outer` grown by `margin` on every side (inclusive).
bool centreInGrownBox(const Box& inner, const Box& outer, double margin);
Box eventBox(const ChangeEvent& event);
// How far the centre of `inner` lies outside `outer` (0 inside), metres.
double centreDistanceToBox(const Box& inner, const Box& outer);

struct EventMatch {
  std::optional<size_t> target;  // index into the targets, or none
  double iou = 0;                // IoU with the matched target
  // The event's best target was taken by a better or earlier event of the same kind (a
  // duplicate).
  bool lost_to_other_event = false;
};

// One entry per event, in the events' order.
std::vector<EventMatch> matchEvents(const std::vector<Target>& targets,
                                    const std::vector<ChangeEvent>& events,
                                    const MatchParams& params = {});

}  // namespace changemon::eval
