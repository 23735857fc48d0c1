// The paper's classifier (§3.4) on worked examples computed by hand.
#include "detection/knn/knn_change_classifier.h"
#include "tests/support/knn_scene.h"

#include <gtest/gtest.h>

namespace changemon {
namespace {

constexpr int32_t kCup = 0, kTable = 1;

// P_1: two cup points 10 m apart. P_2: six points; by hand, with k = 2:
//   (0,0,0)  -> nearest (0.1) cup, (0.3) table     -> 1 match
//   (10,0,0) -> nearest (10.1) table, (10.2) table -> 0 matches
// n_matches = 1, ratio = 1 / (2 * 2) = 0.25.
const std::vector<Eigen::Vector3f> kP1 = {{0, 0, 0}, {10, 0, 0}};
const std::vector<int32_t> kP1Class = {kCup, kCup};
const std::vector<Eigen::Vector3f> kP2 = {{0.1f, 0, 0},  {0.3f, 0, 0},  {0.6f, 0, 0},
                                          {10.1f, 0, 0}, {10.2f, 0, 0}, {10.5f, 0, 0}};
const std::vector<int32_t> kP2Class = {kCup, kTable, kCup, kTable, kTable, kCup};

TEST(KnnChangeClassifier, RatioOfTheWorkedExample) {
  KnnClassification c = classifyKnnChange(kP1, kP1Class, kP2, kP2Class, 5, 2, 0.3);
  EXPECT_FALSE(c.too_few_points);
  EXPECT_EQ(c.fresh_points, 6);
  EXPECT_EQ(c.matches, 1);
  EXPECT_DOUBLE_EQ(c.ratio, 0.25);
  EXPECT_TRUE(c.removed);                                                             // 0.25 < 0.3
  EXPECT_FALSE(classifyKnnChange(kP1, kP1Class, kP2, kP2Class, 5, 2, 0.25).removed);  // not <
  EXPECT_FALSE(classifyKnnChange(kP1, kP1Class, kP2, kP2Class, 5, 2, 0.1).removed);
}

TEST(KnnChangeClassifier, DenominatorIsKTimesReferenceSizeAsWritten) {
  // k = 30 > |P_2| = 6: every point of P_2 is a neighbour of both reference points; 3 of them
  // are cups, so n_matches = 6 and the ratio is 6 / (30 * 2) = 0.1 (not 6 / (6 * 2)).
  KnnClassification c = classifyKnnChange(kP1, kP1Class, kP2, kP2Class, 5, 30, 0.1);
  EXPECT_EQ(c.matches, 6);
  EXPECT_DOUBLE_EQ(c.ratio, 0.1);
  EXPECT_FALSE(c.removed);  // 0.1 is not below r_change = 0.1
  EXPECT_TRUE(classifyKnnChange(kP1, kP1Class, kP2, kP2Class, 5, 30, 0.11).removed);
}

TEST(KnnChangeClassifier, FewerThanNChangeFreshPointsIsRemovedAtOnce) {
  std::vector<Eigen::Vector3f> four(kP2.begin(), kP2.begin() + 4);
  std::vector<int32_t> four_class(kP2Class.begin(), kP2Class.begin() + 4);
  KnnClassification c = classifyKnnChange(kP1, kP1Class, four, four_class, 5, 2, 0.1);
  EXPECT_TRUE(c.too_few_points);
  EXPECT_TRUE(c.removed);
  EXPECT_EQ(c.fresh_points, 4);
  // With n_change = 4 the same points go to the ratio: (0,0,0) -> 0.1 cup, 0.3 table;
  // (10,0,0) -> 10.1 table, 0.6 (9.4 m) cup: 2 matches, ratio 2 / 4 = 0.5.
  KnnClassification d = classifyKnnChange(kP1, kP1Class, four, four_class, 4, 2, 0.1);
  EXPECT_FALSE(d.too_few_points);
  EXPECT_EQ(d.matches, 2);
  EXPECT_DOUBLE_EQ(d.ratio, 0.5);
  EXPECT_FALSE(d.removed);
}

// Sessions: frames carry points with segments 0 = cup, 1 = table.
using test::cupAt;
using test::frameOf;

std::vector<Eigen::Vector3f> gridIn(float x, int n) {  // n x n points on a plane in the box
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      pts.emplace_back(x + 0.01f + 0.08f * i / n, 0.01f + 0.08f * j / n, 0.05f);
  return pts;
}

std::vector<FramePoint> labelled(const std::vector<Eigen::Vector3f>& pts, int16_t segment) {
  std::vector<FramePoint> out;
  for (const auto& p : pts) out.push_back(FramePoint{p, segment});
  return out;
}

TEST(KnnChangeClassifier, SessionEndDecidesAsThePaperDoes) {
  KnnChangeClassifier knn{DetectionConfig{}};
  // t0: cups 1 (x = 0), 2 (x = 1) and 3 (x = 2) mapped; table points where cup 4 appears later.
  for (int64_t id = 1; id <= 3; ++id) knn.upsertInstance(cupAt(id, id - 1.0f), gridIn(id - 1, 6));
  auto t0_points = labelled(gridIn(0, 6), 0);
  auto more = labelled(gridIn(1, 6), 0);
  auto table = labelled(gridIn(3, 6), 1);
  t0_points.insert(t0_points.end(), more.begin(), more.end());
  t0_points.insert(t0_points.end(), table.begin(), table.end());
  EXPECT_TRUE(knn.processFrame(frameOf("t0", 1000), t0_points).empty());

  // t1: cup 1 still there (same class), cup 2 gone (the table seen in its box), cup 3 never
  // looked at; a new cup 4 where t0 saw only table.
  std::vector<FramePoint> t1_points = labelled(gridIn(0, 5), 0);
  auto table2 = labelled(gridIn(1, 5), 1);
  auto cup4 = labelled(gridIn(3, 5), 0);
  t1_points.insert(t1_points.end(), table2.begin(), table2.end());
  t1_points.insert(t1_points.end(), cup4.begin(), cup4.end());
  EXPECT_TRUE(knn.processFrame(frameOf("t1", 5000), t1_points).empty());
  knn.upsertInstance(cupAt(4, 3.0f), gridIn(3, 5));
  auto events = knn.endSession();
  ASSERT_EQ(events.size(), 3u);
  std::map<int64_t, ChangeKind> kinds;
  for (const auto& e : events) kinds[e.instance_id] = e.kind;
  EXPECT_EQ(kinds.count(1), 0u);
  EXPECT_EQ(kinds[2], ChangeKind::kRemoved);  // 25 table points: ratio 0
  EXPECT_EQ(kinds[3], ChangeKind::kRemoved);  // never seen: the paper's false positive
  EXPECT_EQ(kinds[4], ChangeKind::kAdded);    // swapped roles: t0 saw table there
  for (const auto& e : events) {
    EXPECT_EQ(e.session_id, "t1");
    EXPECT_EQ(e.utime, 5000);
  }
  EXPECT_TRUE(knn.endSession().empty());  // idempotent

  auto decisions = knn.decisions();
  ASSERT_EQ(decisions.size(), 4u);
  EXPECT_FALSE(decisions[0].removed);
  // 25 neighbours found of k = 30, all cups: ratio 25 / 30 as written.
  EXPECT_DOUBLE_EQ(decisions[0].last.ratio, 25.0 / 30.0);
  EXPECT_EQ(decisions[0].last.fresh_points, 25);
  EXPECT_TRUE(decisions[2].last.too_few_points);

  // t2: cup 2 is back: RETURNED at the end of t2.
  knn.processFrame(frameOf("t2", 9000), labelled(gridIn(1, 5), 0));
  auto t2 = knn.endSession();
  bool returned = false;
  for (const auto& e : t2) returned |= e.instance_id == 2 && e.kind == ChangeKind::kReturned;
  EXPECT_TRUE(returned);
}

// With knn_every_frames, an evaluation that falls on a session's last frame must not stand in
// for the session-end one: only that one decides ADDED (the swapped roles).
TEST(KnnChangeClassifier, AnEveryNEvaluationOnTheLastFrameStillLeavesTheSessionEndOne) {
  DetectionConfig config;
  config.knn_every_frames = 2;
  KnnChangeClassifier knn{config};
  knn.upsertInstance(cupAt(2, 1.0f), gridIn(1, 6));
  auto t0_points = labelled(gridIn(1, 6), 0);
  auto table = labelled(gridIn(3, 6), 1);
  t0_points.insert(t0_points.end(), table.begin(), table.end());
  EXPECT_TRUE(knn.processFrame(frameOf("t0", 1000), t0_points).empty());

  // t1, two frames: cup 2 gone (table in its box), a new cup 4 where t0 saw table.
  std::vector<FramePoint> t1_points = labelled(gridIn(1, 5), 1);
  auto cup4 = labelled(gridIn(3, 5), 0);
  t1_points.insert(t1_points.end(), cup4.begin(), cup4.end());
  EXPECT_TRUE(knn.processFrame(frameOf("t1", 5000), t1_points).empty());
  knn.upsertInstance(cupAt(4, 3.0f), gridIn(3, 5));
  auto at_last_frame = knn.processFrame(frameOf("t1", 5100), t1_points);  // every 2: evaluates
  ASSERT_EQ(at_last_frame.size(), 1u);
  EXPECT_EQ(at_last_frame[0].kind, ChangeKind::kRemoved);
  EXPECT_EQ(at_last_frame[0].instance_id, 2);
  auto at_end = knn.endSession();
  ASSERT_EQ(at_end.size(), 1u) << "the session-end evaluation (ADDED) was skipped";
  EXPECT_EQ(at_end[0].kind, ChangeKind::kAdded);
  EXPECT_EQ(at_end[0].instance_id, 4);
  EXPECT_TRUE(knn.endSession().empty());  // idempotent
}

}  // namespace
}  // namespace changemon
