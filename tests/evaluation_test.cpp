// `changemon eval`'s scoring on hand-made ground truth and events with known answers: recalls,
// precisions, latencies (median and p90 exactly), false alarms including the unobservable-object
// rule, moved objects, IoU versus centre matching, one event per object and kind, categories.
#include <gtest/gtest.h>

#include <array>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "detection/evaluation/change_metrics.h"
#include "detection/evaluation/eval_report.h"
#include "detection/evaluation/event_matching.h"
#include "detection/evaluation/monitored_map.h"
#include "mapping/io/json_reader.h"
#include "tests/support/test_util.h"

namespace changemon::eval {
namespace {

constexpr int64_t kT1Start = 50000000;  // t1's first frame, microseconds
constexpr int64_t kPeriod = 100000;     // 10 Hz

GroundTruthObject object(int32_t id, const std::string& category, double x,
                         const std::string& change, double visible = 0.8) {
  GroundTruthObject o;
  o.gt_id = id;
  o.category = category;
  o.monitored = true;
  o.bbox_min = {x, 0, 0.7};
  o.bbox_max = {x + 0.2, 0.2, 0.9};
  o.change = change;
  if (change == "no_change" || change == "moved") o.present_in = {"t0", "t1"};
  if (change == "removed") o.present_in = {"t0"};
  if (change == "added") o.present_in = {"t1"};
  o.visible_fraction = {{"t0", 0.9}, {"t1", visible}};
  return o;
}

// First observed in t1 at frame `frame` (utime from the session's start).
void observedAt(GroundTruthObject* o, int32_t frame) {
  o->first_observed_frame["t1"] = frame;
  o->first_observed_utime["t1"] = kT1Start + frame * kPeriod;
}

ChangeEvent event(ChangeKind kind, const std::string& category, double x, int64_t utime,
                  const std::string& session = "t1") {
  static int64_t seq = 0;
  ChangeEvent e;
  e.kind = kind;
  e.category = category;
  e.session_id = session;
  e.utime = utime;
  e.event_seq = ++seq;
  e.bbox_min = {x + 0.01, 0.01, 0.71};  // slightly off the true box, IoU ~0.8
  e.bbox_max = {x + 0.2, 0.2, 0.9};
  return e;
}

GroundTruth twoSessions() {
  GroundTruth gt;
  gt.scene = "hand-made";
  gt.sessions = {{"t0", 1000000, kPeriod, 100}, {"t1", kT1Start, kPeriod, 100}};
  return gt;
}

// Three passes t0, t1, t2 (t2 starts at 90 s).
GroundTruth threeSessions() {
  GroundTruth gt = twoSessions();
  gt.sessions.push_back({"t2", 90000000, kPeriod, 100});
  return gt;
}

// An object of a three-pass scene: the passes it is in, and how much of its place t0, t1 and t2
// saw.
GroundTruthObject inPasses(int32_t id, const std::string& category, double x,
                           const std::string& change, std::vector<std::string> present_in,
                           std::array<double, 3> visible) {
  GroundTruthObject o = object(id, category, x, change);
  o.present_in = std::move(present_in);
  o.visible_fraction = {{"t0", visible[0]}, {"t1", visible[1]}, {"t2", visible[2]}};
  return o;
}

// The scene of the header comment's table: every rule once.
struct HandMadeScene {
  GroundTruth gt = twoSessions();
  std::vector<ChangeEvent> events;

  HandMadeScene() {
    using K = ChangeKind;
    auto& o = gt.objects;
    o.push_back(object(1, "book", 0, "no_change"));          // A: kept
    o.push_back(object(2, "book", 1, "no_change", 0.05));    // B: unobservable, REMOVED
    o.push_back(object(3, "cup", 2, "no_change", 0.6));      // C: REMOVED then RETURNED
    o.push_back(object(4, "cup", 3, "removed", 0.9));        // D: detected, 5 frames
    o.push_back(object(5, "laptop", 4, "removed", 0.3));     // E: centre match, 20 frames
    o.push_back(object(6, "keyboard", 5, "removed", 0.05));  // F: never seen, missed
    o.push_back(object(7, "bottle", 6, "removed", 0.7));     // G: detected + duplicate
    o.push_back(object(8, "cup", 8, "moved", 0.5));          // H: moved 8 -> 9
    o.back().moved_to_min = Eigen::Vector3d(9, 0, 0.7);
    o.back().moved_to_max = Eigen::Vector3d(9.2, 0.2, 0.9);
    o.push_back(object(9, "book", 11, "added"));          // I: detected
    o.push_back(object(10, "book", 12, "added"));         // J: missed
    o.push_back(object(11, "monitor", 13, "no_change"));  // unmonitored
    o.back().monitored = false;
    observedAt(&o[3], 10);
    observedAt(&o[4], 20);
    observedAt(&o[6], 30);
    observedAt(&o[7], 40);

    events.push_back(event(K::kRemoved, "book", 1, 51000000));                // B
    events.push_back(event(K::kRemoved, "cup", 2, 51100000));                 // C
    events.push_back(event(K::kReturned, "cup", 2, 52100000));                // C corrected
    events.push_back(event(K::kRemoved, "cup", 3, kT1Start + 15 * kPeriod));  // D: 5 frames
    // E: a small box near the laptop's top corner: IoU < 0.25, centre inside the grown box.
    ChangeEvent e = event(K::kRemoved, "laptop", 4, kT1Start + 40 * kPeriod);
    e.bbox_min = {4.15, 0.15, 0.85};
    e.bbox_max = {4.23, 0.23, 0.93};
    events.push_back(e);
    events.push_back(event(K::kRemoved, "bottle", 6, kT1Start + 31 * kPeriod));  // G: 1 frame
    events.push_back(event(K::kRemoved, "bottle", 6, kT1Start + 32 * kPeriod));  // duplicate
    events.push_back(event(K::kRemoved, "cup", 8, kT1Start + 43 * kPeriod));     // H: 3 frames
    events.push_back(event(K::kAdded, "cup", 9, 55000000));                      // H new place
    events.push_back(event(K::kAdded, "book", 11, 56000000));                    // I
    events.push_back(event(K::kRemoved, "monitor", 13, 56100000));   // unmonitored: unmatched
    events.push_back(event(K::kRemoved, "bottle", 0, 56200000));     // book A's box, wrong class
    events.push_back(event(K::kAdded, "cup", 20, 56300000));         // nothing there
    events.push_back(event(K::kRemoved, "book", 0, 2000000, "t0"));  // in the reference pass
  }
};

TEST(BoxMatching, IoUAndCentreRule) {
  Box unit{{0, 0, 0}, {1, 1, 1}};
  EXPECT_DOUBLE_EQ(boxIoU(unit, Box{{0.5, 0, 0}, {1.5, 1, 1}}), 0.5 / 1.5);
  EXPECT_DOUBLE_EQ(boxIoU(unit, unit), 1.0);
  EXPECT_DOUBLE_EQ(boxIoU(unit, Box{{2, 0, 0}, {3, 1, 1}}), 0.0);
  EXPECT_DOUBLE_EQ(boxIoU(Box{}, Box{}), 0.0);    // no volume: no NaN
  Box small{{1.02, 0.4, 0.4}, {1.08, 0.6, 0.6}};  // centre x = 1.05: on the grown boundary
  EXPECT_TRUE(centreInGrownBox(small, unit, 0.05));
  EXPECT_FALSE(centreInGrownBox(small, unit, 0.04));
}

TEST(EventMatchingTest, MatchesByIoUAloneOrByCentreAlone) {
  Target t;
  t.category = "book";
  t.truth = TruthClass::kRemoved;
  t.box = Box{{0, 0, 0}, {1, 1, 1}};
  // IoU exactly 0.25 with the centre (x = 1.25) outside the grown box: matches by IoU.
  ChangeEvent by_iou;
  by_iou.category = "book";
  by_iou.bbox_min = {0.5, 0, 0};
  by_iou.bbox_max = {2.0, 1, 1};
  ASSERT_DOUBLE_EQ(boxIoU(eventBox(by_iou), t.box), 0.25);
  ASSERT_FALSE(centreInGrownBox(eventBox(by_iou), t.box, 0.05));
  EXPECT_TRUE(matchEvents({t}, {by_iou})[0].target.has_value());
  // IoU just below 0.25 and centre outside: no match.
  ChangeEvent too_far = by_iou;
  too_far.bbox_max = {2.01, 1, 1};
  EXPECT_FALSE(matchEvents({t}, {too_far})[0].target.has_value());
  // Tiny box, IoU ~0, centre 4 cm outside the object: matches by the centre rule; 6 cm: not.
  ChangeEvent by_centre;
  by_centre.category = "book";
  by_centre.bbox_min = {1.03, 0.5, 0.5};
  by_centre.bbox_max = {1.05, 0.52, 0.52};
  EXPECT_TRUE(matchEvents({t}, {by_centre})[0].target.has_value());
  by_centre.bbox_min[0] = 1.05;
  by_centre.bbox_max[0] = 1.07;
  EXPECT_FALSE(matchEvents({t}, {by_centre})[0].target.has_value());
  // Same box, other category: no match.
  ChangeEvent cup = by_iou;
  cup.category = "cup";
  EXPECT_FALSE(matchEvents({t}, {cup})[0].target.has_value());
}

TEST(EventMatchingTest, BestIoUWinsAndEachObjectTakesOneEventPerKind) {
  Target a, b;
  a.category = b.category = "cup";
  a.truth = b.truth = TruthClass::kRemoved;
  a.box = Box{{0, 0, 0}, {1, 1, 1}};
  b.box = Box{{0.6, 0, 0}, {1.6, 1, 1}};
  ChangeEvent e;
  e.kind = ChangeKind::kRemoved;
  e.category = "cup";
  e.bbox_min = {0.5, 0, 0};  // IoU with b 0.9/1.1, with a 0.5/1.5
  e.bbox_max = {1.5, 1, 1};
  auto m = matchEvents({a, b}, {e});
  ASSERT_TRUE(m[0].target.has_value());
  EXPECT_EQ(*m[0].target, 1u);
  // Two identical events for one object: the earlier one matches, the later is a duplicate,
  // whatever their input order.
  ChangeEvent late = e, early = e;
  late.utime = 200;
  early.utime = 100;
  m = matchEvents({b}, {late, early});
  EXPECT_FALSE(m[0].target.has_value());
  EXPECT_TRUE(m[0].lost_to_other_event);
  EXPECT_TRUE(m[1].target.has_value());
  // An ADDED for the same object is another kind: it does not compete with the REMOVED, but
  // an ADDED matches only later-pass places, so it does not match this removed object.
  ChangeEvent added = e;
  added.kind = ChangeKind::kAdded;
  m = matchEvents({b}, {e, added});
  EXPECT_TRUE(m[0].target.has_value());
  EXPECT_FALSE(m[1].target.has_value());
  EXPECT_FALSE(m[1].lost_to_other_event);
}

// Two books side by side, the left one removed. A REMOVED for the whole left book, then one for
// a sliver of its top edge whose centre also lies within 5 cm of the right book's box (what the
// part split-off reported in the thinned-laps runs): the sliver is a duplicate of the left book,
// not a REMOVED of the present right one.
TEST(EventMatchingTest, ADuplicateIsNotPassedOnToTheNeighbour) {
  Target removed, present;
  removed.category = present.category = "book";
  removed.truth = TruthClass::kRemoved;
  present.truth = TruthClass::kNoChange;
  removed.box = Box{{3.143, 6.687, 0.55}, {3.189, 6.864, 0.812}};
  present.box = Box{{3.189, 6.71, 0.55}, {3.212, 6.864, 0.75}};
  ChangeEvent whole, sliver;
  whole.kind = sliver.kind = ChangeKind::kRemoved;
  whole.category = sliver.category = "book";
  whole.bbox_min = {3.14, 6.68, 0.56};
  whole.bbox_max = {3.20, 6.86, 0.82};
  whole.utime = 300;
  sliver.bbox_min = {3.16, 6.68, 0.78};
  sliver.bbox_max = {3.20, 6.72, 0.82};
  sliver.utime = 200;  // the earlier one: order alone does not decide
  ASSERT_TRUE(centreInGrownBox(eventBox(sliver), present.box, 0.05));
  ASSERT_GT(boxIoU(eventBox(sliver), removed.box), boxIoU(eventBox(sliver), present.box));
  const auto m = matchEvents({removed, present}, {whole, sliver});
  ASSERT_TRUE(m[0].target.has_value());
  EXPECT_EQ(*m[0].target, 0u);
  EXPECT_FALSE(m[1].target.has_value());
  EXPECT_TRUE(m[1].lost_to_other_event);
  // Alone, the sliver stands for the removed book.
  const auto alone = matchEvents({removed, present}, {sliver});
  ASSERT_TRUE(alone[0].target.has_value());
  EXPECT_EQ(*alone[0].target, 0u);
  // Overlapping neither (IoU 0), a small event stands for the nearer box.
  ChangeEvent tiny = sliver;
  tiny.bbox_min = {3.205, 6.72, 0.77};    // centre x 3.2075: 0.0185 right of the removed book
  tiny.bbox_max = {3.210, 6.725, 0.775};  // and z 0.7725: 0.0225 above the present one
  ASSERT_EQ(boxIoU(eventBox(tiny), present.box), 0.0);
  ASSERT_EQ(boxIoU(eventBox(tiny), removed.box), 0.0);
  EXPECT_NEAR(centreDistanceToBox(eventBox(tiny), removed.box), 0.0185, 1e-9);
  EXPECT_NEAR(centreDistanceToBox(eventBox(tiny), present.box), 0.0225, 1e-9);
  const auto nearest = matchEvents({present, removed}, {tiny});
  ASSERT_TRUE(nearest[0].target.has_value());
  EXPECT_EQ(*nearest[0].target, 1u);
}

TEST(ChangeMetricsTest, StatisticsAreExact) {
  EXPECT_EQ(median({5, 1, 20, 3}), 4.0);
  EXPECT_EQ(median({7, 1, 3}), 3.0);
  EXPECT_DOUBLE_EQ(*percentile({5, 1, 20, 3}, 0.9), 15.5);
  EXPECT_DOUBLE_EQ(*percentile({42}, 0.9), 42.0);
  EXPECT_FALSE(median({}).has_value());
  EXPECT_FALSE(ratio(0, 0).has_value());
  EXPECT_FALSE(f1Score(0.0, 0.0).has_value());
  EXPECT_DOUBLE_EQ(*f1Score(0.4, 0.8), 0.64 / 1.2);
}

TEST(ChangeMetricsTest, HandMadeSceneGivesKnownScores) {
  HandMadeScene scene;
  const SceneScore s = scoreScene(scene.gt, scene.events, "hand-made");
  const ChangeCounts& c = s.counts;
  EXPECT_EQ(c.objects, 10);  // the unmonitored monitor does not count
  EXPECT_EQ(c.moved_objects, 1);
  EXPECT_EQ(c.no_change, 3);
  EXPECT_EQ(c.no_change_kept, 1);
  EXPECT_EQ(c.removed, 5);  // D, E, F, G and H's old place
  EXPECT_EQ(c.removed_detected, 4);
  EXPECT_EQ(c.added, 3);  // H's new place, I, J
  EXPECT_EQ(c.added_detected, 2);
  EXPECT_EQ(c.removed_events, 10);
  EXPECT_EQ(c.removed_events_true, 4);
  EXPECT_EQ(c.added_events, 3);
  EXPECT_EQ(c.added_events_true, 2);
  EXPECT_EQ(c.returned_events, 1);
  EXPECT_EQ(c.returned_on_present, 1);
  EXPECT_EQ(c.false_removed_on_present, 2);
  EXPECT_EQ(c.false_removed_corrected, 1);
  EXPECT_EQ(c.false_alarms_unobservable, 1);  // B: present, visible 0.05, REMOVED
  EXPECT_EQ(c.unmatched_removed, 4);          // duplicate, unmonitored, wrong class, reference pass
  EXPECT_EQ(c.unmatched_added, 1);
  EXPECT_EQ(c.unmatchedEvents(), 5);
  EXPECT_EQ(s.unmatched.size(), 5u);
  EXPECT_EQ(s.false_alarms.size(), 2u);
  // Missed changes the later pass saw: J (added, visible 0.8); F was never seen, E is partial.
  ASSERT_EQ(s.missed.size(), 1u);
  EXPECT_EQ(s.missed[0].gt_id, 10);
  EXPECT_EQ(s.missed[0].truth, "added");
  EXPECT_EQ(s.missed[0].session, "t1");

  const ChangeRates r = ratesOf(c);
  EXPECT_DOUBLE_EQ(*r.recall_no_change, 1.0 / 3);
  EXPECT_DOUBLE_EQ(*r.recall_removed, 0.8);
  EXPECT_DOUBLE_EQ(*r.recall_added, 2.0 / 3);
  EXPECT_DOUBLE_EQ(*r.precision_removed, 0.4);
  EXPECT_DOUBLE_EQ(*r.precision_added, 2.0 / 3);
  EXPECT_DOUBLE_EQ(*r.f1_removed, 2 * 0.4 * 0.8 / 1.2);
  // Visibility split: D 0.9, G 0.7, H 0.5 observed; E 0.3 partial; F 0.05 unobservable.
  EXPECT_EQ(c.removed_by_visibility, (std::array<int, 3>{3, 1, 1}));
  EXPECT_EQ(c.removed_detected_by_visibility, (std::array<int, 3>{3, 1, 0}));
  EXPECT_DOUBLE_EQ(*r.recall_removed_by_visibility[kObserved], 1.0);
  EXPECT_DOUBLE_EQ(*r.recall_removed_by_visibility[kUnobservable], 0.0);
  // Latencies: D 5, E 20, G 1, H 3 frames (100 ms each).
  EXPECT_DOUBLE_EQ(*r.latency_frames_median, 4.0);
  EXPECT_DOUBLE_EQ(*r.latency_frames_p90, 15.5);
  EXPECT_DOUBLE_EQ(*r.latency_ms_median, 400.0);
  EXPECT_DOUBLE_EQ(*r.latency_ms_p90, 1550.0);
  // Confusion: rows truth no_change/removed/added, columns none/removed/added.
  using Row = std::array<int, 3>;
  EXPECT_EQ(c.confusion[0], (Row{1, 2, 0}));
  EXPECT_EQ(c.confusion[1], (Row{1, 4, 0}));
  EXPECT_EQ(c.confusion[2], (Row{1, 0, 2}));
}

// The observed removals the pass before also saw at least half of: the ones the map could hold.
TEST(ChangeMetricsTest, ObservedRemovalsBothPassesSawAreCountedApart) {
  HandMadeScene scene;
  for (GroundTruthObject& o : scene.gt.objects) {
    if (o.gt_id == 4) o.visible_fraction["t0"] = 0.5;  // D: detected, just seen enough before
    if (o.gt_id == 7) o.visible_fraction["t0"] = 0.3;  // G: detected, barely seen before
  }
  // K: removed, seen well by both passes, no event.
  scene.gt.objects.push_back(object(12, "cup", 14, "removed", 0.8));
  const SceneScore s = scoreScene(scene.gt, scene.events, "hand-made");
  EXPECT_EQ(s.counts.removed_by_visibility[kObserved], 4);  // D, G, H's old place, K
  EXPECT_EQ(s.counts.removed_observed_both, 3);             // not G
  EXPECT_EQ(s.counts.removed_observed_both_detected, 2);    // D, H
  EXPECT_DOUBLE_EQ(*ratesOf(s.counts).recall_removed_observed_both, 2.0 / 3);

  const EvaluationReport report = makeReport({s});
  const YAML::Node j = parseJson(reportToJson(report));
  EXPECT_EQ(j["removed_observed_both"].as<int>(), 3);
  EXPECT_EQ(j["removed_observed_both_detected"].as<int>(), 2);
  EXPECT_DOUBLE_EQ(j["recall_removed_observed_both"].as<double>(), 2.0 / 3);
  EXPECT_NE(reportToTable(report).find(">= 0.5, in both passes 2 / 3 0.667"), std::string::npos)
      << reportToTable(report);
}

TEST(ChangeMetricsTest, RemovalOfAnUnobservedObjectIsAFalseAlarmButCountsAsDetected) {
  GroundTruth gt = twoSessions();
  gt.objects.push_back(object(1, "cup", 0, "removed", 0.05));
  gt.objects.push_back(object(2, "cup", 1, "no_change", 0.09));  // present, barely seen, no event
  const SceneScore s = scoreScene(gt, {event(ChangeKind::kRemoved, "cup", 0, 51000000)}, "x");
  EXPECT_EQ(s.counts.false_alarms_unobservable, 1);
  EXPECT_EQ(s.counts.removed_detected, 1);
  EXPECT_EQ(s.counts.no_change_kept, 1);
  // No first observation: no latency is recorded for it.
  EXPECT_TRUE(s.counts.latency_frames.empty());
  EXPECT_FALSE(ratesOf(s.counts).latency_frames_median.has_value());
}

TEST(ChangeMetricsTest, MovedObjectNeedsRemovedAtOldAndAddedAtNewPlace) {
  GroundTruth gt = twoSessions();
  GroundTruthObject o = object(1, "laptop", 0, "moved");
  o.moved_to_min = Eigen::Vector3d(3, 0, 0.7);
  o.moved_to_max = Eigen::Vector3d(3.2, 0.2, 0.9);
  gt.objects.push_back(o);
  // ADDED at the old place and REMOVED at the new place are both wrong.
  SceneScore wrong = scoreScene(gt,
                                {event(ChangeKind::kAdded, "laptop", 0, 51000000),
                                 event(ChangeKind::kRemoved, "laptop", 3, 51000000)},
                                "x");
  EXPECT_EQ(wrong.counts.removed_detected, 0);
  EXPECT_EQ(wrong.counts.added_detected, 0);
  EXPECT_EQ(wrong.counts.unmatchedEvents(), 2);
  SceneScore right = scoreScene(gt,
                                {event(ChangeKind::kRemoved, "laptop", 0, 51000000),
                                 event(ChangeKind::kAdded, "laptop", 3, 51000000)},
                                "x");
  EXPECT_EQ(right.counts.removed, 1);
  EXPECT_EQ(right.counts.added, 1);
  EXPECT_EQ(right.counts.removed_detected, 1);
  EXPECT_EQ(right.counts.added_detected, 1);
  EXPECT_EQ(right.counts.objects, 1);
  EXPECT_DOUBLE_EQ(*ratesOf(right.counts).precision_removed, 1.0);
  EXPECT_DOUBLE_EQ(*ratesOf(right.counts).precision_added, 1.0);
}

TEST(ChangeMetricsTest, LaterPassesAreScoredAgainstThePassBefore) {
  GroundTruth gt = twoSessions();
  gt.sessions.push_back({"t2", 90000000, kPeriod, 100});
  GroundTruthObject stays_then_goes = object(1, "book", 0, "removed");
  stays_then_goes.present_in = {"t0", "t1"};  // removed between t1 and t2
  stays_then_goes.visible_fraction["t2"] = 0.9;
  stays_then_goes.first_observed_frame["t2"] = 2;
  gt.objects.push_back(stays_then_goes);
  const std::vector<ChangeEvent> events = {
      event(ChangeKind::kRemoved, "book", 0, 90000000 + 6 * kPeriod, "t2")};
  const SceneScore s = scoreScene(gt, events, "three");
  ASSERT_EQ(s.pairs.size(), 2u);
  EXPECT_EQ(s.pairs[0].session, "t1");
  EXPECT_EQ(s.pairs[0].counts.no_change, 1);
  EXPECT_EQ(s.pairs[0].counts.no_change_kept, 1);
  EXPECT_EQ(s.pairs[1].reference_session, "t1");
  EXPECT_EQ(s.pairs[1].counts.removed_detected, 1);
  EXPECT_EQ(s.counts.pairs, 2);
  EXPECT_EQ(s.counts.latency_frames, std::vector<double>{4});
  // The same event in t1 would be a false alarm: the book is still there in t1.
  const SceneScore early =
      scoreScene(gt, {event(ChangeKind::kRemoved, "book", 0, 51000000, "t1")}, "three");
  EXPECT_EQ(early.counts.false_removed_on_present, 1);
  EXPECT_EQ(early.counts.removed_detected, 0);
}

TEST(ChangeMetricsTest, AChangeMadeWhileThePlaceWentUnseenIsScoredWhenAPassSeesItAgain) {
  // Three passes; t1 does not look at the shelf. A book taken away after t0 and a cup put there
  // after t0 are news in t2, the first pass that sees their places again.
  GroundTruth gt = threeSessions();
  gt.objects = {inPasses(1, "book", 0, "removed", {"t0"}, {0.9, 0.0, 0.9}),
                inPasses(2, "cup", 1, "added", {"t1", "t2"}, {0.8, 0.05, 0.9}),
                // Seen in t1: judged against t1, as before.
                inPasses(3, "laptop", 2, "no_change", {"t0", "t1", "t2"}, {0.9, 0.9, 0.9})};
  EXPECT_EQ(referencePassOf(gt, gt.objects[0], 2), 0u);
  EXPECT_EQ(referencePassOf(gt, gt.objects[1], 2), 0u);
  EXPECT_EQ(referencePassOf(gt, gt.objects[2], 2), 1u);
  // A place no earlier pass saw is judged against the pass before.
  GroundTruthObject never = object(4, "book", 3, "no_change");
  never.visible_fraction = {{"t2", 0.9}};
  EXPECT_EQ(referencePassOf(gt, never, 2), 1u);

  const std::vector<ChangeEvent> events = {
      event(ChangeKind::kRemoved, "book", 0, 90000000 + 6 * kPeriod, "t2"),
      event(ChangeKind::kAdded, "cup", 1, 90000000 + 6 * kPeriod, "t2")};
  const SceneScore s = scoreScene(gt, events, "unseen-shelf");
  ASSERT_EQ(s.pairs.size(), 2u);
  const ChangeCounts& t2 = s.pairs[1].counts;
  EXPECT_EQ(t2.removed_detected, 1);
  EXPECT_EQ(t2.added_detected, 1);
  EXPECT_EQ(t2.false_removed_on_present, 0);
  EXPECT_EQ(t2.false_added_on_present, 0);
  EXPECT_EQ(t2.unmatched_removed, 0);
  EXPECT_EQ(t2.no_change, 1);  // the laptop
  EXPECT_EQ(t2.objects, 3);
  // In t1 both changes were already there but unseen: a removal and an addition the pass
  // could not observe, which no event reported.
  const ChangeCounts& t1 = s.pairs[0].counts;
  EXPECT_EQ(t1.removed, 1);
  EXPECT_EQ(t1.added, 1);
  EXPECT_EQ(t1.removed_detected + t1.added_detected, 0);
}

TEST(ChangeMetricsTest, AChangeReportedAPassLateIsTrueButCountsForNoPasssRecall) {
  // t1 sees the book gone and the cup new, and reports neither; t2 reports both. Beside the book
  // stands another that stays, which the late REMOVED must not fall on.
  GroundTruth gt = threeSessions();
  gt.objects = {inPasses(1, "book", 0, "removed", {"t0"}, {0.9, 0.9, 0.9}),
                inPasses(2, "cup", 1, "added", {"t1", "t2"}, {0.8, 0.9, 0.9}),
                inPasses(3, "book", 0.19, "no_change", {"t0", "t1", "t2"}, {0.9, 0.9, 0.9})};
  const int64_t t2_frame = 90000000 + 3 * kPeriod;
  std::vector<ChangeEvent> events = {event(ChangeKind::kRemoved, "book", 0, t2_frame, "t2"),
                                     event(ChangeKind::kAdded, "cup", 1, t2_frame, "t2")};
  SceneScore s = scoreScene(gt, events, "late");
  ASSERT_EQ(s.pairs.size(), 2u);
  const ChangeCounts& t1 = s.pairs[0].counts;
  EXPECT_EQ(t1.removed, 1);
  EXPECT_EQ(t1.removed_detected, 0);  // t1 is charged with the miss
  EXPECT_EQ(t1.added_detected, 0);
  const ChangeCounts& t2 = s.pairs[1].counts;
  EXPECT_EQ(t2.removed, 0);  // not a change of the pair (t1, t2)
  EXPECT_EQ(t2.added, 0);
  EXPECT_EQ(t2.removed_late, 1);
  EXPECT_EQ(t2.added_late, 1);
  EXPECT_EQ(t2.removed_events_true, 1);
  EXPECT_EQ(t2.added_events_true, 1);
  EXPECT_EQ(t2.false_removed_on_present, 0);  // not passed on to the book beside it
  EXPECT_EQ(t2.false_added_on_present, 0);
  EXPECT_EQ(t2.unmatchedEvents(), 0);
  ASSERT_EQ(s.late.size(), 2u);
  EXPECT_EQ(s.late[0].gt_id, 1);
  EXPECT_DOUBLE_EQ(*ratesOf(s.counts).precision_removed, 1.0);

  // Reported in t1 already, a second report in t2 is no late news: a false positive.
  events.insert(events.begin(), event(ChangeKind::kRemoved, "book", 0, 51000000, "t1"));
  s = scoreScene(gt, events, "reported");
  EXPECT_EQ(s.pairs[0].counts.removed_detected, 1);
  EXPECT_EQ(s.pairs[1].counts.removed_late, 0);
  EXPECT_EQ(s.pairs[1].counts.removed_events_true, 0);
  EXPECT_EQ(s.pairs[1].counts.removed_events, 1);
}

TEST(ChangeMetricsTest, AMoveIsScoredInThePairOfItsMoveSession) {
  GroundTruth gt = twoSessions();
  gt.sessions.push_back({"t2", 90000000, kPeriod, 100});
  GroundTruthObject o = object(1, "cup", 0, "moved");
  o.present_in = {"t0", "t1", "t2"};
  o.moved_to_min = Eigen::Vector3d(3, 0, 0.7);
  o.moved_to_max = Eigen::Vector3d(3.2, 0.2, 0.9);
  o.moved_in = "t2";
  gt.objects.push_back(o);
  const std::vector<ChangeEvent> events = {event(ChangeKind::kRemoved, "cup", 0, 91000000, "t2"),
                                           event(ChangeKind::kAdded, "cup", 3, 91000000, "t2")};
  SceneScore s = scoreScene(gt, events, "late-move");
  EXPECT_EQ(s.pairs[0].counts.no_change, 1);  // still at the old place in t1
  EXPECT_EQ(s.pairs[0].counts.removed, 0);
  EXPECT_EQ(s.pairs[1].counts.removed_detected, 1);
  EXPECT_EQ(s.pairs[1].counts.added_detected, 1);
  // Without moved_in the move would be taken to happen in t1 (second session of present_in).
  gt.objects[0].moved_in.clear();
  s = scoreScene(gt, events, "early-move");
  EXPECT_EQ(s.pairs[0].counts.removed, 1);
  EXPECT_EQ(s.pairs[1].counts.no_change, 1);
  EXPECT_EQ(s.pairs[1].counts.false_removed_on_present, 0);  // REMOVED at the old box: no object
  EXPECT_EQ(s.pairs[1].counts.unmatched_removed, 1);
  EXPECT_EQ(s.pairs[1].counts.false_added_on_present, 1);  // ADDED where it already was
}

TEST(ChangeMetricsTest, TwoSessionChangeMustAgreeWithPresentIn) {
  GroundTruth gt = twoSessions();
  gt.objects.push_back(object(17, "cup", 0, "removed"));
  gt.objects.back().present_in = {"t0", "t1"};
  try {
    scoreScene(gt, {}, "x");
    ADD_FAILURE() << "inconsistent ground truth accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("gt_id 17"), std::string::npos) << e.what();
  }
}

TEST(ChangeMetricsTest, TotalsAddScenesAndRecomputeRatios) {
  HandMadeScene scene;
  GroundTruth other = twoSessions();
  other.objects.push_back(object(1, "cup", 0, "removed", 0.9));
  std::vector<SceneScore> scenes;
  scenes.push_back(scoreScene(scene.gt, scene.events, "a"));
  scenes.push_back(scoreScene(other, {event(ChangeKind::kRemoved, "cup", 0, 51000000)}, "b"));
  const EvaluationReport report = makeReport(scenes);
  EXPECT_EQ(report.totals.objects, 11);
  EXPECT_EQ(report.totals.removed, 6);
  EXPECT_EQ(report.totals.removed_detected, 5);
  EXPECT_DOUBLE_EQ(*ratesOf(report.totals).precision_removed, 5.0 / 11);
}

// An instance of the map as t1 began whose voxels lie on the front face (y = 0.01) of the box
// [x0, x1] x [0, 0.2] x [0.7, 0.9], one every 2 cm.
MonitoredInstance faceInstance(int64_t id, const std::string& category, double x0, double x1,
                               InstanceState state = InstanceState::kPresent) {
  MonitoredInstance m;
  m.info.id = id;
  m.info.category = category;
  m.info.state = state;
  for (double x = x0 + 0.01; x < x1; x += 0.02)
    for (double z = 0.71; z < 0.9; z += 0.02) m.voxel_centers.emplace_back(x, 0.01, z);
  return m;
}

// Which missed removals the map had an instance for: the cup at 3 was held and found, the book
// held (by issue 4's coverage rule) and missed, the laptop held by no instance (a cup's
// instance over it is of another class, a laptop instance already removed and a tentative one
// do not count, and a laptop instance with 2 of its voxels there is too little), so the map's
// miss; the tentative one is named, as the object was found but not confirmed. A cup reported by an
// event though no instance held it counts as monitored; the partly seen bottle, and a removal of
// the later pass pair, are not counted.
TEST(ChangeMetricsTest, MonitoredRemovalsTellTheDetectorsMissesFromTheMapsOnes) {
  GroundTruth gt = twoSessions();
  gt.sessions.push_back({"t2", 90000000, kPeriod, 100});
  gt.objects.push_back(object(1, "cup", 3, "removed", 0.9));
  gt.objects.push_back(object(2, "book", 0, "removed", 0.9));
  gt.objects.push_back(object(3, "laptop", 5, "removed", 0.9));
  gt.objects.push_back(object(4, "bottle", 7, "removed", 0.3));
  gt.objects.push_back(object(7, "cup", 11, "removed", 0.9));
  GroundTruthObject late = object(5, "cup", 9, "removed", 0.9);
  late.present_in = {"t0", "t1"};
  gt.objects.push_back(late);
  // Another book put down in t1 where book 2 stood, a little forward: its box holds the
  // instance's voxels deeper, but only the objects of t0 may take them.
  gt.objects.push_back(object(8, "book", 0, "added", 0.9));
  gt.objects.back().bbox_min[1] = -0.05;
  gt.objects.back().bbox_max[1] = 0.15;
  gt.objects.back().present_in = {"t1", "t2"};
  for (GroundTruthObject& o : gt.objects) o.visible_fraction["t2"] = 0.9;

  MonitoredMap map;
  map.session = "t1";
  map.resolution = 0.02;
  map.instances = {faceInstance(10, "cup", 3, 3.2),
                   faceInstance(11, "book", 0, 0.2),
                   faceInstance(12, "cup", 5, 5.2),
                   faceInstance(13, "laptop", 5, 5.2, InstanceState::kRemoved),
                   faceInstance(14, "laptop", 5, 5.2, InstanceState::kTentative),
                   faceInstance(15, "bottle", 7, 7.2),
                   faceInstance(16, "cup", 9, 9.2)};
  MonitoredInstance sliver = faceInstance(18, "laptop", 5.16, 5.2);  // 2 x 10 voxels...
  sliver.voxel_centers.resize(2);                                    // ... of which 2 are kept
  for (int k = 0; k < 40; ++k) sliver.voxel_centers.emplace_back(6.0 + 0.02 * k, 0.5, 0.5);
  map.instances.push_back(sliver);
  map.instances[4].info.points_seen = 300;  // the tentative laptop instance
  map.instances[4].info.frames_seen = 4;
  const std::vector<ChangeEvent> events = {event(ChangeKind::kRemoved, "cup", 3, 51000000),
                                           event(ChangeKind::kRemoved, "cup", 11, 51000000)};

  const SceneScore s = scoreScene(gt, events, "monitored", {}, &map);
  EXPECT_EQ(s.counts.monitored_pairs, 1);
  EXPECT_EQ(s.counts.removed_observed_monitored, 3);
  EXPECT_EQ(s.counts.removed_observed_monitored_detected, 2);
  EXPECT_EQ(s.counts.removed_observed_unmonitored, 1);
  EXPECT_EQ(s.counts.removed_observed_only_tentative, 1);
  EXPECT_DOUBLE_EQ(*ratesOf(s.counts).recall_removed_observed_monitored, 2.0 / 3);
  // The book and the laptop removed and the book added in t1, the late cup in t2.
  ASSERT_EQ(s.missed.size(), 4u);
  EXPECT_EQ(s.missed[0].gt_id, 2);
  EXPECT_TRUE(s.missed[0].monitored_known);
  EXPECT_EQ(s.missed[0].holders.covering, std::vector<int64_t>{11});
  EXPECT_EQ(s.missed[1].gt_id, 3);
  EXPECT_TRUE(s.missed[1].monitored_known);
  EXPECT_TRUE(s.missed[1].holders.covering.empty());
  ASSERT_EQ(s.missed[1].holders.partial.size(), 1u);
  EXPECT_EQ(s.missed[1].holders.partial[0].id, 18);
  EXPECT_EQ(s.missed[1].holders.partial[0].voxels_in, 2);
  EXPECT_EQ(s.missed[1].holders.partial[0].voxels, 42);
  ASSERT_EQ(s.missed[1].holders.tentative.size(), 1u);  // found, not confirmed
  EXPECT_EQ(s.missed[1].holders.tentative[0].id, 14);
  EXPECT_TRUE(s.missed[0].holders.tentative.empty());
  EXPECT_EQ(s.missed[2].truth, "added");
  EXPECT_EQ(s.missed[3].session, "t2");
  EXPECT_FALSE(s.missed[3].monitored_known);  // the map is the one t1 began with

  const std::string table = reportToTable(makeReport({s}));
  EXPECT_NE(table.find(">= 0.5, monitored      2 / 3 0.667"), std::string::npos) << table;
  EXPECT_NE(table.find("(1 observed removals had no instance, 1 of them a tentative one; 1 of 2 "
                       "pairs)"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("no instance (2 voxels in 18 of 42); tentative 14 (300 points, 4 frames)"),
            std::string::npos)
      << table;
  const YAML::Node j = parseJson(reportToJson(makeReport({s})));
  EXPECT_EQ(j["removed_observed_monitored"].as<int>(), 3);
  EXPECT_EQ(j["removed_observed_unmonitored"].as<int>(), 1);
  EXPECT_DOUBLE_EQ(j["recall_removed_observed_monitored"].as<double>(), 2.0 / 3);

  // Without the map nothing is counted and the table has no such row.
  const SceneScore plain = scoreScene(gt, events, "plain");
  EXPECT_EQ(plain.counts.monitored_pairs, 0);
  EXPECT_EQ(plain.counts.removed_observed_monitored, 0);
  EXPECT_FALSE(plain.missed[0].monitored_known);
  EXPECT_EQ(reportToTable(makeReport({plain})).find(">= 0.5, monitored"), std::string::npos);
  EXPECT_TRUE(
      parseJson(reportToJson(makeReport({plain})))["recall_removed_observed_monitored"].IsNull());
}

// monitored.json reads back what was written, and names the instance and field that are wrong.
TEST(MonitoredMapTest, ReadsBackAndNamesWhatIsWrong) {
  MonitoredMap map;
  map.session = "t1";
  map.resolution = 0.02;
  map.instances = {faceInstance(3, "book", 0, 0.04), faceInstance(8, "cup", 1, 1.02)};
  map.instances[1].info.state = InstanceState::kUnverified;
  test::TempDir dir;
  const std::string path = dir / "monitored.json";
  std::ofstream(path) << monitoredMapToJson(map);
  const MonitoredMap back = readMonitoredMap(path);
  EXPECT_EQ(back.session, "t1");
  EXPECT_DOUBLE_EQ(back.resolution, 0.02);
  ASSERT_EQ(back.instances.size(), 2u);
  EXPECT_EQ(instancesToJson({back.instances[1].info}), instancesToJson({map.instances[1].info}));
  ASSERT_EQ(back.instances[0].voxel_centers.size(), map.instances[0].voxel_centers.size());
  EXPECT_TRUE(back.instances[0].voxel_centers[3].isApprox(map.instances[0].voxel_centers[3]));

  auto errorOf = [&](const std::string& text) {
    std::ofstream(path) << text;
    try {
      readMonitoredMap(path);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string entry =
      "{\"id\": 3, \"category\": \"cup\", \"state\": \"present\", \"bbox_min\": [0, 0, 0], "
      "\"bbox_max\": [1, 1, 1]";
  const std::string head = "{\"session\": \"t1\", \"resolution\": 0.02, \"instances\": [";
  // Each malformed file and what its error must name.
  const std::vector<std::pair<std::string, std::string>> broken = {
      {"[]", "monitored.json: expected a JSON object"},
      {"{\"session\": \"t1\", \"instances\": []}", "needs 'session', 'resolution' and 'instances'"},
      {"{\"session\": [1], \"resolution\": 0.02, \"instances\": []}",
       "monitored.json: a field has the wrong type"},
      {"{\"session\": \"t1\", \"resolution\": 0.02, \"instances\": 4}",
       "'instances' is not a list"},
      {head + entry + ", \"voxel_centers\": [[1, 2, \"x\"]]}]}",
       "instance 0: a voxel centre is not a number"},
      {"{\"session\": \"t1\", \"resolution\": 0, \"instances\": []}",
       "'resolution' must be positive"},
      {head + entry + "}]}", "monitored.json: instance 0: 'voxel_centers' is missing"},
      {head + entry + ", \"voxel_centers\": [[1, 2]]}]}",
       "instance 0: a voxel centre is not a list of 3 numbers"},
      {head + "{\"id\": 1}]}", "instance 0: missing 'category'"},
  };
  for (const auto& [text, why] : broken)
    EXPECT_NE(errorOf(text).find(why), std::string::npos) << text << " -> " << errorOf(text);
}

TEST(ChangeMetricsTest, AddedRecallIsSplitByTheLaterPassesVisibleFraction) {
  // Two books put down in t1: one the later pass saw well and an ADDED reported, one it barely
  // saw (behind the door) and nothing reported. Only the first is an "observed" addition.
  GroundTruth gt = twoSessions();
  gt.objects.push_back(object(1, "book", 0, "added", 0.9));
  gt.objects.push_back(object(2, "book", 1, "added", 0.05));
  const SceneScore s = scoreScene(gt, {event(ChangeKind::kAdded, "book", 0, 55000000)}, "two");
  EXPECT_EQ(s.counts.added_by_visibility, (std::array<int, 3>{1, 0, 1}));
  EXPECT_EQ(s.counts.added_detected_by_visibility, (std::array<int, 3>{1, 0, 0}));
  const ChangeRates r = ratesOf(s.counts);
  EXPECT_DOUBLE_EQ(*r.recall_added, 0.5);
  EXPECT_DOUBLE_EQ(*r.recall_added_by_visibility[kObserved], 1.0);
  EXPECT_FALSE(r.recall_added_by_visibility[kPartial].has_value());
  EXPECT_DOUBLE_EQ(*r.recall_added_by_visibility[kUnobservable], 0.0);
  const YAML::Node j = parseJson(reportToJson(makeReport({s})));
  EXPECT_DOUBLE_EQ(j["recall_added_observed"].as<double>(), 1.0);
  EXPECT_EQ(j["recall_added_by_visibility"]["unobservable"]["objects"].as<int>(), 1);
  EXPECT_EQ(j["recall_added_by_visibility"]["unobservable"]["detected"].as<int>(), 0);
  const std::string table = reportToTable(makeReport({s}));
  EXPECT_NE(table.find("1 / 1 1.000"), std::string::npos) << table;
  EXPECT_NE(table.find("0 / 1 0.000"), std::string::npos) << table;
}

// A moved object's two targets are each scored on how well the later pass saw their own place:
// here it looked where the cup was (0.9) and barely where it went (0.05, behind a door), so the
// addition nobody reported is not an observed miss. A file without the new place's measures
// (written before they existed) scores both on the old place's.
TEST(ChangeMetricsTest, AMovedObjectsAdditionIsScoredOnHowWellItsNewPlaceWasSeen) {
  GroundTruth gt = twoSessions();
  GroundTruthObject o = object(1, "cup", 0, "moved", 0.9);
  o.moved_to_min = Eigen::Vector3d(3, 0, 0.7);
  o.moved_to_max = Eigen::Vector3d(3.2, 0.2, 0.9);
  observedAt(&o, 10);
  o.moved_to_visible_fraction = {{"t0", 0.8}, {"t1", 0.05}};
  gt.objects.push_back(o);
  const std::vector<ChangeEvent> events = {
      event(ChangeKind::kRemoved, "cup", 0, kT1Start + 14 * kPeriod)};
  SceneScore s = scoreScene(gt, events, "moved");
  EXPECT_EQ(s.counts.removed_by_visibility, (std::array<int, 3>{1, 0, 0}));
  EXPECT_EQ(s.counts.removed_detected_by_visibility, (std::array<int, 3>{1, 0, 0}));
  EXPECT_EQ(s.counts.added_by_visibility, (std::array<int, 3>{0, 0, 1}));
  EXPECT_EQ(s.counts.latency_frames, std::vector<double>{4});  // from the old place's frame 10

  // Seen well at the new place, first at frame 30: an observed addition, timed from there.
  gt.objects[0].moved_to_visible_fraction["t1"] = 0.7;
  gt.objects[0].moved_to_first_observed_frame["t1"] = 30;
  gt.objects[0].moved_to_first_observed_utime["t1"] = kT1Start + 30 * kPeriod;
  const std::vector<Target> targets = scoringTargets(gt, 1);
  ASSERT_EQ(targets.size(), 2u);
  EXPECT_EQ(targets[0].truth, TruthClass::kRemoved);
  EXPECT_EQ(*targets[0].first_observed_frame, 10);
  EXPECT_EQ(targets[1].truth, TruthClass::kAdded);
  EXPECT_DOUBLE_EQ(targets[1].visible_fraction, 0.7);
  EXPECT_EQ(*targets[1].first_observed_frame, 30);
  EXPECT_EQ(*targets[1].first_observed_utime, kT1Start + 30 * kPeriod);
  s = scoreScene(gt, events, "moved");
  EXPECT_EQ(s.counts.added_by_visibility, (std::array<int, 3>{1, 0, 0}));

  // An older file: no moved_to measures, both targets on the old place's.
  gt.objects[0].moved_to_visible_fraction.clear();
  gt.objects[0].moved_to_first_observed_frame.clear();
  gt.objects[0].moved_to_first_observed_utime.clear();
  const std::vector<Target> old_style = scoringTargets(gt, 1);
  ASSERT_EQ(old_style.size(), 2u);
  EXPECT_DOUBLE_EQ(old_style[1].visible_fraction, 0.9);
  EXPECT_EQ(*old_style[1].first_observed_frame, 10);
}

TEST(EvalReportTest, JsonHasTheRequiredKeysAndNullForUndefined) {
  GroundTruth gt = twoSessions();
  gt.objects.push_back(object(1, "cup", 0, "no_change"));
  const EvaluationReport report = makeReport({scoreScene(gt, {}, "quiet")});
  const YAML::Node j = parseJson(reportToJson(report));
  for (const char* key : {"recall_no_change",
                          "recall_removed",
                          "recall_removed_observed",
                          "recall_added",
                          "precision_removed",
                          "precision_added",
                          "false_alarms_unobservable",
                          "unmatched_events",
                          "latency_frames_median",
                          "latency_frames_p90",
                          "objects",
                          "removed_objects",
                          "added_objects",
                          "f1_removed",
                          "f1_added",
                          "latency_ms_median",
                          "latency_ms_p90",
                          "recall_removed_by_visibility",
                          "confusion",
                          "scenes",
                          "unmatched",
                          "false_alarms"})
    EXPECT_TRUE(j[key].IsDefined()) << key;
  EXPECT_EQ(j["recall_no_change"].as<double>(), 1.0);
  EXPECT_TRUE(j["recall_removed"].IsNull());  // 0 / 0
  EXPECT_TRUE(j["precision_removed"].IsNull());
  EXPECT_TRUE(j["latency_frames_median"].IsNull());
  EXPECT_EQ(j["objects"].as<int>(), 1);
  EXPECT_EQ(j["confusion"]["counts"][0][0].as<int>(), 1);
  EXPECT_EQ(j["scenes"][0]["scene"].as<std::string>(), "quiet");

  const std::string table = reportToTable(report);
  EXPECT_NE(table.find("Class-wise recall"), std::string::npos);
  EXPECT_NE(table.find("1.000"), std::string::npos);
  EXPECT_NE(table.find(" -"), std::string::npos);  // undefined ratio
}

TEST(EvalReportTest, HandMadeSceneJsonCarriesTheNumbersAndTheUnmatchedEvents) {
  HandMadeScene scene;
  const EvaluationReport report = makeReport({scoreScene(scene.gt, scene.events, "hand-made")});
  const YAML::Node j = parseJson(reportToJson(report));
  EXPECT_DOUBLE_EQ(j["recall_removed"].as<double>(), 0.8);
  EXPECT_DOUBLE_EQ(j["precision_removed"].as<double>(), 0.4);
  EXPECT_EQ(j["false_alarms_unobservable"].as<int>(), 1);
  EXPECT_EQ(j["unmatched_events"].as<int>(), 5);
  EXPECT_DOUBLE_EQ(j["latency_frames_p90"].as<double>(), 15.5);
  EXPECT_EQ(j["recall_removed_by_visibility"]["partial"]["objects"].as<int>(), 1);
  ASSERT_EQ(j["unmatched"].size(), 5u);
  EXPECT_EQ(j["false_alarms"].size(), 2u);
  const std::string table = reportToTable(report);
  EXPECT_NE(table.find("Events that match nothing: 5"), std::string::npos) << table;
  EXPECT_NE(table.find("duplicate"), std::string::npos) << table;
  EXPECT_NE(table.find("reference pass"), std::string::npos) << table;
}

}  // namespace
}  // namespace changemon::eval
