#pragma once
// The score of a change detector against ground truth (`changemon eval`).
//
// Definitions (all over the monitored objects; see event_matching.h for what matches what):
// - recall_no_change: objects present in both passes that no REMOVED event matched (the
//   paper's no-change recall measures false removals; an ADDED on a present object is charged
//   to precision_added instead). A present object that got a REMOVED and later a RETURNED
//   still counts against it and as a false alarm for precision_removed: an operator saw a
//   wrong REMOVED. Such corrections are reported as false_removed_corrected.
// - recall_removed: removed objects and moved objects' old places with a matched REMOVED.
// - recall_added: added objects and moved objects' new places with a matched ADDED.
// - precision_removed / precision_added: events of the kind that matched a removal / addition,
//   over all events of the kind (unmatched ones, duplicates and ones matching a present object
//   are false positives).
// - removed and added recall by the later pass's visible_fraction: observed >= 0.5, partial
//   0.1-0.5, unobservable < 0.1. An added object the later pass barely saw cannot be reported
//   by any detector, like a removal it barely looked at; issue 5's targets are over "observed".
// - false_alarms_unobservable: REMOVED events matched to a present object or to a removal
//   whose visible_fraction is < 0.1: no evidence could justify them. (A REMOVED on an
//   unobservable removal still counts as a true detection for recall and precision.)
// - latency of each detected removal: event utime minus the later pass's first_observed_utime
//   (sensor time) and in frames (event frame index from the session's first_utime and
//   frame_period_us, minus first_observed_frame); removals never observed have no latency.
//   Median: the middle value (mean of the two middle ones); p90: linear interpolation between
//   order statistics at rank 0.9 (n - 1).
// - confusion: rows truth (no_change, removed, added), columns predicted (none, removed, added).
//   A present object is predicted "removed" if a REMOVED matched it, else "added" if an ADDED
//   did, else "none".
// - More than two sessions: each later pass is scored against, per object, the latest earlier
//   pass that saw its place (scoring_targets.h, referencePassOf), else the pass before. Totals (of
//   a scene and over scenes) add the counts and recompute ratios from the sums (micro
//   average); latency statistics pool all latencies. An event reporting a change of an earlier
//   pass that no event had reported (removed_late, added_late) is true for precision and counts
//   for no pass's recall. Events of the reference pass or of a
//   session the ground truth does not know are unmatched false positives.
// - monitored removals (when the map's instances as the later pass began are given:
//   `changemon compare --monitored-out`, monitored_map.h): an observed removal is monitored
//   when a confirmed instance of that map covered the object by issue 4's rule, or an event
//   reported it. A missed removal no instance covered is the map's miss: the detector had no
//   instance for it. Scored for the pass pair whose later pass is the file's session.
// - observed removals both passes saw: also the pass before's visible fraction >= 0.5, and
//   their recall: whether the misses are what the earlier pass barely showed.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "detection/core/change_event.h"
#include "detection/evaluation/event_matching.h"
#include "detection/evaluation/monitored_map.h"
#include "detection/evaluation/scoring_targets.h"
#include "mapping/simulation/ground_truth.h"

namespace changemon::eval {

enum VisibilityBucket { kObserved = 0, kPartial = 1, kUnobservable = 2 };
VisibilityBucket visibilityBucket(double visible_fraction);
const char* visibilityBucketName(int bucket);  // "observed", "partial", "unobservable"

// Countable outcomes; adding two gives the outcome of both (totals).
struct ChangeCounts {
  int pairs = 0;    // pass pairs scored
  int objects = 0;  // monitored objects present in either pass, per pair
  int moved_objects = 0;
  int no_change = 0, no_change_kept = 0;  // kept: no REMOVED matched
  int removed = 0, removed_detected = 0;
  int added = 0, added_detected = 0;
  std::array<int, 3> removed_by_visibility{};  // indexed by VisibilityBucket
  std::array<int, 3> removed_detected_by_visibility{};
  std::array<int, 3> added_by_visibility{};  // indexed by VisibilityBucket
  std::array<int, 3> added_detected_by_visibility{};
  // Observed removals that an instance of the map as the later pass began covered, or that
  // were reported (see above), and of those the reported ones; only for pairs given that map.
  int monitored_pairs = 0;
  int removed_observed_monitored = 0, removed_observed_monitored_detected = 0;
  int removed_observed_unmonitored = 0;     // ... and the missed ones no instance covered,
  int removed_observed_only_tentative = 0;  // ... of which a tentative instance covered
  // Observed removals that the pass before also saw at least half of, and of those the
  // reported ones: a removal the earlier pass barely showed often has no instance to check.
  int removed_observed_both = 0, removed_observed_both_detected = 0;

  int removed_events = 0, removed_events_true = 0;
  int added_events = 0, added_events_true = 0;
  int returned_events = 0;
  int false_removed_on_present = 0;  // REMOVED matched to an object that is there
  int false_removed_corrected = 0;   // ... of which a later RETURNED matched the same object
  int false_added_on_present = 0;    // ADDED matched to an object that was there before
  int returned_on_present = 0;       // RETURNED matched to an object that is there
  int returned_on_removed = 0;       // RETURNED matched to an object that is gone (wrong)
  int false_alarms_unobservable = 0;
  // True events that report a change of an earlier pass (scoring_targets.h, lateTargets):
  // counted as true for precision, not for the recall of this pass or of the one that missed it.
  int removed_late = 0, added_late = 0;
  int unmatched_removed = 0, unmatched_added = 0, unmatched_returned = 0;
  // confusion[truth][predicted], truth as TruthClass, predicted 0 none, 1 removed, 2 added.
  std::array<std::array<int, 3>, 3> confusion{};
  std::vector<double> latency_us, latency_frames;

  int unmatchedEvents() const { return unmatched_removed + unmatched_added + unmatched_returned; }
  void add(const ChangeCounts& other);
};

// num / den, or nullopt when den is 0.
std::optional<double> ratio(int num, int den);
std::optional<double> f1Score(std::optional<double> precision, std::optional<double> recall);
std::optional<double> median(std::vector<double> values);
// Linear interpolation between order statistics at rank q (n - 1); nullopt for no values.
std::optional<double> percentile(std::vector<double> values, double q);

// The ratios of a ChangeCounts, as printed.
struct ChangeRates {
  std::optional<double> recall_no_change, recall_removed, recall_added;
  std::array<std::optional<double>, 3> recall_removed_by_visibility;
  std::array<std::optional<double>, 3> recall_added_by_visibility;
  std::optional<double> recall_removed_observed_monitored;
  std::optional<double> recall_removed_observed_both;
  std::optional<double> precision_removed, precision_added, f1_removed, f1_added;
  std::optional<double> latency_frames_median, latency_frames_p90;
  std::optional<double> latency_ms_median, latency_ms_p90;
};
ChangeRates ratesOf(const ChangeCounts& counts);

// An event worth listing: one that matched nothing, or a REMOVED on a present object.
struct NotedEvent {
  std::string scene;
  ChangeEvent event;
  std::string reason;
  std::optional<int32_t> gt_id;  // the object a false alarm matched
  double visible_fraction = 0;   // of that object in the event's pass
};

// A change the later pass could see (visible fraction >= 0.5) that no event reported.
struct MissedChange {
  std::string scene, session;
  int32_t gt_id = 0;
  std::string category;
  std::string truth;  // "removed" or "added"
  double visible_fraction = 0;
  double reference_visible_fraction = 0;  // how well the pass before saw it
  std::array<double, 3> centre{};         // of its box
  // A missed removal: whether the map's instances as the later pass began were given, and
  // which of them held the object (none covering it: the map's miss).
  bool monitored_known = false;
  ObjectHolders holders;
};

struct PairScore {
  std::string reference_session, session;
  ChangeCounts counts;
};

struct SceneScore {
  std::string scene;
  std::vector<PairScore> pairs;
  ChangeCounts counts;  // all pairs plus the events no pair scores
  std::vector<NotedEvent> unmatched;
  std::vector<NotedEvent> false_alarms;
  std::vector<NotedEvent> late;  // true events reporting an earlier pass's change (lateTargets)
  std::vector<MissedChange> missed;
};

// Scores all events of one scene (any order; they are sorted by utime, event_seq). With
// `monitored`, also the monitored removals of its pass pair (see above).
SceneScore scoreScene(const GroundTruth& gt, const std::vector<ChangeEvent>& events,
                      const std::string& scene_name, const MatchParams& params = {},
                      const MonitoredMap* monitored = nullptr);

struct EvaluationReport {
  std::vector<SceneScore> scenes;
  ChangeCounts totals;
};
EvaluationReport makeReport(std::vector<SceneScore> scenes);

}  // namespace changemon::eval
