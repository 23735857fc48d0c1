// The association oracle (LabelledMap::setAssociationOracle) and the ground truth as one
// (mapping/simulation/association_oracle.h): a diagnosis that replaces association only.
#include <gtest/gtest.h>

#include <algorithm>

#include "mapping/integration/labelled_map.h"
#include "mapping/simulation/association_oracle.h"
#include "tests/support/box_frames.h"
#include "tests/support/registry_queries.h"

namespace changemon {
namespace {

using test::Box;
using test::everyPixelConfig;
using test::frontFrame;
using test::rootsOfCategory;
using test::tableBox;

TEST(AssociationOracle, PiecesTheOracleNamesOneObjectAreOneInstanceWithoutAUnion) {
  // A keyboard seen first as its left end, then as its right end, then whole: by overlap the
  // two ends become two instances, united by the whole (LabelledMap tests). Named one object,
  // they are one instance from the start and nothing is united.
  const Box left{Eigen::Vector3d(0, -0.25, 0.7), Eigen::Vector3d(0.15, -0.1, 0.73), "keyboard"};
  const Box right{Eigen::Vector3d(0, 0.1, 0.7), Eigen::Vector3d(0.15, 0.25, 0.73), "keyboard"};
  const Box whole{Eigen::Vector3d(0, -0.25, 0.7), Eigen::Vector3d(0.15, 0.25, 0.73), "keyboard"};
  LabelledMap map(everyPixelConfig());
  int calls = 0;
  map.setAssociationOracle(
      [&](const DecodedFrame& frame, size_t segment, const std::vector<Eigen::Vector3d>& centres) {
        ++calls;
        EXPECT_LT(segment, frame.segments.size());
        EXPECT_FALSE(centres.empty());
        return int64_t(7);
      });
  int created = 0;
  for (int i = 0; i < 3; ++i)
    created += map.integrate(frontFrame({tableBox(), left}, i)).new_instances;
  for (int i = 3; i < 6; ++i)
    created += map.integrate(frontFrame({tableBox(), right}, i)).new_instances;
  const IntegrationResult r = map.integrate(frontFrame({tableBox(), whole}, 6));
  EXPECT_EQ(calls, 7);  // monitored segments only: the table is stuff
  EXPECT_EQ(created + r.new_instances, 1);
  EXPECT_EQ(r.merges, 0);
  const auto kb = rootsOfCategory(map.registry(), "keyboard");
  ASSERT_EQ(kb.size(), 1u);
  EXPECT_EQ(map.registry().instance(kb[0])->frames_seen, 7);
  EXPECT_TRUE(map.registry().unionFind().history().empty());
}

TEST(AssociationOracle, AnObjectTheOracleNamesAnewIsANewInstanceWhereverItLies) {
  // The same cup in the same place, named object 1 for four frames and object 2 after: overlap
  // would keep one instance; the oracle's second name starts another, and the first keeps its
  // four frames.
  const Box cup{Eigen::Vector3d(0, -0.05, 0.7), Eigen::Vector3d(0.1, 0.05, 0.82), "cup"};
  LabelledMap map(everyPixelConfig());
  int frame_index = 0;
  map.setAssociationOracle([&](const DecodedFrame&, size_t, const std::vector<Eigen::Vector3d>&) {
    return int64_t(frame_index < 4 ? 1 : 2);
  });
  std::vector<int> created;
  for (frame_index = 0; frame_index < 8; ++frame_index)
    created.push_back(map.integrate(frontFrame({tableBox(), cup}, frame_index)).new_instances);
  EXPECT_EQ(created, (std::vector<int>{1, 0, 0, 0, 1, 0, 0, 0}));
  const auto cups = rootsOfCategory(map.registry(), "cup");
  ASSERT_EQ(cups.size(), 2u);
  const uint32_t first = std::min(cups[0], cups[1]), second = std::max(cups[0], cups[1]);
  EXPECT_EQ(map.registry().instance(first)->frames_seen, 4);
  EXPECT_EQ(map.registry().instance(second)->frames_seen, 4);
  // Voxel votes still decide the labels, so the second instance holds voxels of its own.
  EXPECT_GT(map.registry().instance(second)->footprint.size(), 0u);
}

TEST(AssociationOracle, NoNameStartsAnInstanceOfItsOwnAndOneNameInAFrameIsOneInstance) {
  const Box cup{Eigen::Vector3d(0, -0.05, 0.7), Eigen::Vector3d(0.1, 0.05, 0.82), "cup"};
  {
    // -1: the segment shows no object the oracle knows; each such segment is a new instance.
    LabelledMap map(everyPixelConfig());
    map.setAssociationOracle([](const DecodedFrame&, size_t, const std::vector<Eigen::Vector3d>&) {
      return int64_t(-1);
    });
    for (int i = 0; i < 3; ++i)
      EXPECT_EQ(map.integrate(frontFrame({tableBox(), cup}, i)).new_instances, 1);
  }
  {
    // Two segments named as one object in one frame (a split mask): one instance, not
    // cannot-linked with itself; a third segment named otherwise is cannot-linked with it.
    const Box left{Eigen::Vector3d(0, -0.25, 0.7), Eigen::Vector3d(0.15, -0.1, 0.73), "keyboard"};
    const Box right{Eigen::Vector3d(0, 0.1, 0.7), Eigen::Vector3d(0.15, 0.25, 0.73), "keyboard"};
    LabelledMap map(everyPixelConfig());
    map.setAssociationOracle(
        [](const DecodedFrame& frame, size_t s, const std::vector<Eigen::Vector3d>&) {
          return int64_t(frame.segments[s].category == "cup" ? 2 : 1);
        });
    const IntegrationResult r = map.integrate(frontFrame({tableBox(), left, right, cup}, 0));
    EXPECT_EQ(r.segments_associated, 3);
    EXPECT_EQ(r.new_instances, 2);
    const auto kb = rootsOfCategory(map.registry(), "keyboard");
    const auto cups = rootsOfCategory(map.registry(), "cup");
    ASSERT_EQ(kb.size(), 1u);
    ASSERT_EQ(cups.size(), 1u);
    EXPECT_TRUE(map.registry().cannotLink(kb[0], cups[0]));
  }
}

TEST(AssociationOracle, TheGroundTruthNamesTheObjectHoldingMostOfTheSegmentAtItsPlaceInThePass) {
  // Two touching books, and a cup moved between the passes (two places: metricObjects).
  GroundTruth gt;
  gt.sessions = {{"t0", 0, 100000, 10}, {"t1", 2000000, 100000, 10}};
  GroundTruthObject a, b, cup;
  a.gt_id = 1;
  a.category = b.category = "book";
  a.monitored = b.monitored = cup.monitored = true;
  a.bbox_min = Eigen::Vector3d(0, 0, 0.7);
  a.bbox_max = Eigen::Vector3d(0.2, 0.03, 0.95);
  b.gt_id = 2;
  b.bbox_min = Eigen::Vector3d(0, 0.03, 0.7);
  b.bbox_max = Eigen::Vector3d(0.2, 0.06, 0.95);
  a.present_in = b.present_in = cup.present_in = {"t0", "t1"};
  a.change = b.change = "no_change";
  cup.gt_id = 3;
  cup.category = "cup";
  cup.bbox_min = Eigen::Vector3d(1, 1, 0.7);
  cup.bbox_max = Eigen::Vector3d(1.08, 1.08, 0.8);
  cup.change = "moved";
  cup.moved_to_min = Eigen::Vector3d(2, 1, 0.7);
  cup.moved_to_max = Eigen::Vector3d(2.08, 1.08, 0.8);
  gt.objects = {a, b, cup};
  const std::vector<MetricObject> objects = metricObjects(gt);
  ASSERT_EQ(objects.size(), 4u);  // a, b, the cup before and after its move
  const AssociationOracle oracle = groundTruthAssociationOracle(objects, 0.02);

  DecodedFrame t0, t1;
  t0.session_id = "t0";
  t1.session_id = "t1";
  Segment book, mug;
  book.category = "book";
  book.is_thing = true;
  mug.category = "cup";
  mug.is_thing = true;
  t0.segments = t1.segments = {book, mug};
  const auto indexOf = [&](int32_t gt_id, const Eigen::Vector3d& inside) {
    for (size_t i = 0; i < objects.size(); ++i)
      if (objects[i].gt_id == gt_id && (inside.array() >= objects[i].min.array()).all() &&
          (inside.array() <= objects[i].max.array()).all())
        return int64_t(i);
    return int64_t(-2);
  };
  // Mostly on book b (one centre bled onto a): b. Mostly on a: a.
  // (Grown by half a voxel, the boxes overlap over y 0.02-0.04.)
  const std::vector<Eigen::Vector3d> on_b = {
      {0.1, 0.045, 0.8}, {0.1, 0.05, 0.85}, {0.1, 0.015, 0.8}};
  const std::vector<Eigen::Vector3d> on_a = {
      {0.1, 0.005, 0.8}, {0.1, 0.015, 0.85}, {0.1, 0.045, 0.8}};
  EXPECT_EQ(oracle(t0, 0, on_b), indexOf(2, on_b[0]));
  EXPECT_EQ(oracle(t0, 0, on_a), indexOf(1, on_a[0]));
  // A book segment over the cup's place names no book; a cup segment over the books neither.
  const std::vector<Eigen::Vector3d> at_cup = {{1.04, 1.04, 0.75}};
  EXPECT_EQ(oracle(t0, 0, at_cup), -1);
  EXPECT_EQ(oracle(t0, 1, on_a), -1);
  // The cup: at its first place in t0, at its second in t1; its first place is empty in t1.
  const std::vector<Eigen::Vector3d> at_new = {{2.04, 1.04, 0.75}};
  EXPECT_EQ(oracle(t0, 1, at_cup), indexOf(3, at_cup[0]));
  EXPECT_EQ(oracle(t1, 1, at_new), indexOf(3, at_new[0]));
  EXPECT_NE(oracle(t1, 1, at_new), oracle(t0, 1, at_cup));
  EXPECT_EQ(oracle(t1, 1, at_cup), -1);
  EXPECT_EQ(oracle(t0, 1, at_new), -1);
  // Half a voxel of tolerance around a box, not more.
  EXPECT_EQ(oracle(t0, 1, {{1.089, 1.04, 0.75}}), indexOf(3, at_cup[0]));
  EXPECT_EQ(oracle(t0, 1, {{1.095, 1.04, 0.75}}), -1);
  // A segment index outside the frame's table names nothing.
  EXPECT_EQ(oracle(t0, 5, on_a), -1);
}

}  // namespace
}  // namespace changemon
