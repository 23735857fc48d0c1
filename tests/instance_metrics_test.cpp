#include "mapping/simulation/instance_metrics.h"

#include <gtest/gtest.h>

#include "mapping/io/json_reader.h"

namespace changemon {
namespace {

// Voxel centres of a box region at 2 cm.
std::vector<Eigen::Vector3d> voxels(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  std::vector<Eigen::Vector3d> out;
  for (double x = lo.x() + 0.01; x < hi.x(); x += 0.02)
    for (double y = lo.y() + 0.01; y < hi.y(); y += 0.02)
      for (double z = lo.z() + 0.01; z < hi.z(); z += 0.02) out.emplace_back(x, y, z);
  return out;
}

TEST(InstanceMetrics, SplitOverMergeAndPurityByHand) {
  // Two touching books (a, b), a cup, and a bottle nobody saw enough.
  std::vector<MetricObject> objects = {
      {1, "book", Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.04, 0.2, 0.2), 500},
      {2, "book", Eigen::Vector3d(0.04, 0, 0), Eigen::Vector3d(0.08, 0.2, 0.2), 500},
      {3, "cup", Eigen::Vector3d(1, 1, 0), Eigen::Vector3d(1.1, 1.1, 0.1), 500},
      {4, "bottle", Eigen::Vector3d(2, 2, 0), Eigen::Vector3d(2.1, 2.1, 0.2), 50}};
  std::vector<MetricInstance> inst;
  // Book a: exactly one instance, touching book b's face is not a second cover.
  inst.push_back({1, "book", voxels(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.04, 0.2, 0.2))});
  // Book b is split in two halves.
  inst.push_back({2, "book", voxels(Eigen::Vector3d(0.04, 0, 0), Eigen::Vector3d(0.08, 0.1, 0.2))});
  inst.push_back(
      {3, "book", voxels(Eigen::Vector3d(0.04, 0.1, 0), Eigen::Vector3d(0.08, 0.2, 0.2))});
  // The cup instance also swallowed a stray blob 30 cm away: purity (all voxels) 0.5.
  auto cup = voxels(Eigen::Vector3d(1, 1, 0), Eigen::Vector3d(1.1, 1.1, 0.1));
  const size_t cup_n = cup.size();
  auto blob = voxels(Eigen::Vector3d(1.4, 1, 0), Eigen::Vector3d(1.5, 1.1, 0.1));
  cup.insert(cup.end(), blob.begin(), blob.end());
  inst.push_back({4, "cup", cup});
  // An instance covering both books.
  inst.push_back({5, "book", voxels(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.08, 0.2, 0.2))});

  InstanceMetricsParams p;
  const InstanceMetrics m = computeInstanceMetrics(objects, inst, p);
  EXPECT_EQ(m.objects_evaluated, 3);  // the bottle has too few observed points
  EXPECT_EQ(m.instances_confirmed, 5);
  // Book a: instances 1 and 5 -> split; book b: 2, 3, 5 -> split; cup: 4 -> fine.
  EXPECT_EQ(m.objects_split, 2);
  EXPECT_NEAR(m.split_free_fraction, 1.0 / 3.0, 1e-12);
  EXPECT_EQ(m.instances_over_merged, 1);
  EXPECT_NEAR(m.over_merge_fraction, 0.2, 1e-12);
  // Purities: 1, 1, 1, 0.5, and instance 5: half its voxels in either grown box -> 0.5+.
  EXPECT_EQ(cup_n, blob.size());
  EXPECT_NEAR(m.purity_median, 1.0, 1e-12);
  const YAML::Node j = parseJson(instanceMetricsJson(m));
  for (const char* k : {"split_free_fraction", "over_merge_fraction", "purity_median",
                        "instances_confirmed", "objects_evaluated"})
    EXPECT_TRUE(j[k].IsDefined()) << k;
  // The purities behind the median, ascending: the cup's 0.5 first, then the pure books.
  ASSERT_TRUE(j["purities"].IsSequence());
  ASSERT_EQ(j["purities"].size(), m.purities.size());
  EXPECT_EQ(m.purities.size(), 5u);
  EXPECT_NEAR(j["purities"][0].as<double>(), 0.5, 1e-12);
  EXPECT_NEAR(j["purities"][4].as<double>(), 1.0, 1e-12);
  for (size_t i = 1; i < m.purities.size(); ++i)
    EXPECT_LE(j["purities"][i - 1].as<double>(), j["purities"][i].as<double>());
}

TEST(InstanceMetrics, AVoxelStraddlingTouchingBooksIsNoOverMerge) {
  // Books touching at x = 0.025, off the 2 cm grid: the voxel column at x 0.02..0.04
  // holds surface of either book.
  std::vector<MetricObject> objects = {
      {1, "book", Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.025, 0.2, 0.2), 500},
      {2, "book", Eigen::Vector3d(0.025, 0, 0), Eigen::Vector3d(0.06, 0.2, 0.2), 500}};
  // Instance 1: book 1's columns (centres x 0.01, 0.03); instance 2: book 2's last column
  // (x 0.05) only. Column x 0.03 has its centre in book 2's box but is explained by book 1.
  std::vector<MetricInstance> inst = {
      {1, "book", voxels(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.04, 0.2, 0.2))},
      {2, "book", voxels(Eigen::Vector3d(0.04, 0, 0), Eigen::Vector3d(0.06, 0.2, 0.2))}};
  InstanceMetricsParams p;
  InstanceMetrics m = computeInstanceMetrics(objects, inst, p);
  EXPECT_EQ(m.instances_over_merged, 0);
  EXPECT_EQ(m.objects_split, 0);
  EXPECT_NEAR(m.split_free_fraction, 1.0, 1e-12);
  // Both books in one instance: book 2's column at x 0.05 is explained only by book 2.
  inst = {{1, "book", voxels(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.06, 0.2, 0.2))}};
  m = computeInstanceMetrics(objects, inst, p);
  EXPECT_EQ(m.instances_over_merged, 1);
  ASSERT_EQ(m.over_merged.size(), 1u);
  EXPECT_EQ(m.over_merged[0].gt_ids, (std::vector<int32_t>{1, 2}));
}

TEST(InstanceMetrics, ABookUnderTwoVoxelsThickIsItsInstancesOwnObject) {
  // Book 2 is 3.5 cm thick between books 1 and 3, off the 2 cm grid: both of its voxel layers
  // (centres y 0.01 and 0.03) straddle a neighbour, so it has no voxel with it as the only
  // candidate. Its instance also holds a few voxels above its top (z 0.23) that only the
  // taller book 3 explains. Book 2 holds 0.9 and 0.85 of those layers' cubes, so it is the
  // instance's own object, and the strays are too few to make book 3 covered.
  std::vector<MetricObject> objects = {
      {1, "book", Eigen::Vector3d(0, -0.03, 0), Eigen::Vector3d(0.1, 0.002, 0.2), 500},
      {2, "book", Eigen::Vector3d(0, 0.002, 0), Eigen::Vector3d(0.1, 0.037, 0.2), 500},
      {3, "book", Eigen::Vector3d(0, 0.037, 0), Eigen::Vector3d(0.1, 0.068, 0.26), 500}};
  std::vector<Eigen::Vector3d> book2 =
      voxels(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.1, 0.04, 0.2));
  ASSERT_EQ(book2.size(), 100u);
  for (const auto& v : voxels(Eigen::Vector3d(0, 0.02, 0.22), Eigen::Vector3d(0.1, 0.04, 0.24)))
    book2.push_back(v);
  ASSERT_EQ(book2.size(), 105u);
  const std::vector<MetricInstance> inst = {{1, "book", book2}};
  const InstanceMetrics m = computeInstanceMetrics(objects, inst, InstanceMetricsParams());
  EXPECT_EQ(m.instances_over_merged, 0);
  ASSERT_EQ(m.evaluated.size(), 3u);
  EXPECT_TRUE(m.evaluated[0].covering.empty());
  EXPECT_EQ(m.evaluated[1].covering, (std::vector<int64_t>{1}));
  EXPECT_TRUE(m.evaluated[2].covering.empty());
}

TEST(InstanceMetrics, NoiseInFrontOfARecessedSpineIsItsOwnBooksNotTheNeighbours) {
  // Book 1 (y < 0.017) sticks out to x 0.19; book 2 beside it is recessed (spine at x 0.172).
  // Depth noise on book 2's spine fills the voxel layer in front of it (centres x 0.19): those
  // voxels lie in neither box grown by half a voxel, and the nearest box is book 1's (1.3 cm
  // away, book 2's 1.8 cm), but book 2's box grown by one voxel (the purity's tolerance) holds
  // them, so they are book 2's.
  std::vector<MetricObject> objects = {
      {1, "book", Eigen::Vector3d(0, -0.04, 0), Eigen::Vector3d(0.19, 0.017, 0.1), 500},
      {2, "book", Eigen::Vector3d(0, 0.017, 0), Eigen::Vector3d(0.172, 0.06, 0.1), 500}};
  // Book 2's spine voxels (x 0.17) and the noise layer in front of it (x 0.19).
  std::vector<Eigen::Vector3d> book2 =
      voxels(Eigen::Vector3d(0.16, 0.02, 0), Eigen::Vector3d(0.20, 0.06, 0.1));
  ASSERT_EQ(book2.size(), 20u);
  std::vector<MetricInstance> inst = {{1, "book", book2}};
  InstanceMetricsParams p;
  InstanceMetrics m = computeInstanceMetrics(objects, inst, p);
  EXPECT_EQ(m.instances_over_merged, 0);
  ASSERT_EQ(m.evaluated.size(), 2u);
  EXPECT_EQ(m.evaluated[1].covering, (std::vector<int64_t>{1}));
  EXPECT_TRUE(m.evaluated[0].covering.empty());  // book 1 is missed, not covered by noise
  // Voxels deep in book 1 still make the instance cover it.
  auto both = book2;
  for (const auto& v : voxels(Eigen::Vector3d(0.16, -0.04, 0), Eigen::Vector3d(0.20, 0.0, 0.1)))
    both.push_back(v);
  inst = {{1, "book", both}};
  m = computeInstanceMetrics(objects, inst, p);
  EXPECT_EQ(m.instances_over_merged, 1);
}

TEST(InstanceMetrics, ObservedPointsCountedInsideGrownBoxAndMovedObjectsTwice) {
  GroundTruth gt;
  GroundTruthObject o;
  o.gt_id = 7;
  o.category = "cup";
  o.monitored = true;
  o.bbox_min = Eigen::Vector3d(0, 0, 0);
  o.bbox_max = Eigen::Vector3d(0.1, 0.1, 0.1);
  o.change = "moved";
  o.moved_to_min = Eigen::Vector3d(1, 0, 0);
  o.moved_to_max = Eigen::Vector3d(1.1, 0.1, 0.1);
  gt.objects.push_back(o);
  GroundTruthObject wall;
  wall.category = "wall";
  wall.monitored = false;
  gt.objects.push_back(wall);
  auto objects = metricObjects(gt);
  ASSERT_EQ(objects.size(), 2u);
  ObservedPointCounter counter(&objects, 0.02);
  counter.add(Eigen::Vector3f(0.05f, 0.05f, 0.05f));
  counter.add(Eigen::Vector3f(0.11f, 0.05f, 0.05f));  // within one voxel of the box
  counter.add(Eigen::Vector3f(0.15f, 0.05f, 0.05f));  // outside
  counter.add(Eigen::Vector3f(1.05f, 0.05f, 0.05f));
  EXPECT_DOUBLE_EQ(objects[0].observed_points, 2.0);
  EXPECT_DOUBLE_EQ(objects[1].observed_points, 1.0);
  counter.add(Eigen::Vector3f(1.05f, 0.05f, 0.05f), 2.5);
  EXPECT_DOUBLE_EQ(objects[1].observed_points, 3.5);
  // Its passes: the old box before moved_in (default: the second session it is in), the new
  // one from then on.
  gt.objects[0].present_in = {"t0", "t1", "t2"};
  gt.objects[0].moved_in = "t2";
  objects = metricObjects(gt);
  EXPECT_EQ(objects[0].present_in, (std::vector<std::string>{"t0", "t1"}));
  EXPECT_EQ(objects[1].present_in, (std::vector<std::string>{"t2"}));
  gt.objects[0].moved_in.clear();
  EXPECT_EQ(metricObjects(gt)[1].present_in, (std::vector<std::string>{"t1", "t2"}));
}

TEST(ObservedPointCounter, APointBetweenTouchingBooksCountsForOneOfThem) {
  // Two 2 cm books side by side: their boxes grown by one voxel overlap over 6 cm.
  std::vector<MetricObject> books(2);
  books[0].category = books[1].category = "book";
  books[0].min = Eigen::Vector3d(0.00, 0, 0);
  books[0].max = Eigen::Vector3d(0.02, 0.2, 0.25);
  books[1].min = Eigen::Vector3d(0.02, 0, 0);
  books[1].max = Eigen::Vector3d(0.04, 0.2, 0.25);
  ObservedPointCounter counter(&books, 0.02);
  counter.add(Eigen::Vector3f(0.005f, 0.1f, 0.1f));  // inside book 0, in book 1's grown box
  EXPECT_DOUBLE_EQ(books[0].observed_points, 1.0);
  EXPECT_DOUBLE_EQ(books[1].observed_points, 0.0);
  counter.add(Eigen::Vector3f(0.035f, 0.1f, 0.1f));  // inside book 1
  EXPECT_DOUBLE_EQ(books[1].observed_points, 1.0);
  counter.add(Eigen::Vector3f(0.05f, 0.1f, 0.1f));  // beside book 1, in no box: the nearer one
  EXPECT_DOUBLE_EQ(books[0].observed_points, 1.0);
  EXPECT_DOUBLE_EQ(books[1].observed_points, 2.0);
}

// Book a (x 0..0.04) is removed after pass t0; book b (x 0.05..0.10) stays. In pass t1 b's side,
// seen where a stood, puts a column of voxels (x 0.02..0.04) into b's instance, inside a's box;
// a's instance is not seen again and keeps its voxels, a column of b's among them.
struct RemovedBookScan {
  std::vector<MetricObject> objects;
  std::vector<SessionSnapshot> snapshots;
  RemovedBookScan() {
    MetricObject a, b;
    a.gt_id = 1;
    b.gt_id = 2;
    a.category = b.category = "book";
    a.min = Eigen::Vector3d(0, 0, 0);
    a.max = Eigen::Vector3d(0.04, 0.2, 0.2);
    b.min = Eigen::Vector3d(0.05, 0, 0);
    b.max = Eigen::Vector3d(0.10, 0.2, 0.2);
    a.present_in = {"t0"};
    b.present_in = {"t0", "t1"};
    a.observed_in = {{"t0", 500}};
    b.observed_in = {{"t0", 500}, {"t1", 500}};
    a.observed_points = 500;
    b.observed_points = 1000;
    objects = {a, b};
    MetricInstance ia, ib;
    ia.id = 1;
    ib.id = 2;
    ia.category = ib.category = "book";
    // a's instance took in a column of b's spine (x 0.04..0.06), as books in rows do.
    ia.voxel_centers = voxels(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.06, 0.2, 0.2));
    ib.voxel_centers = voxels(Eigen::Vector3d(0.04, 0, 0), Eigen::Vector3d(0.10, 0.2, 0.2));
    ia.last_session = ib.last_session = "t0";
    snapshots.push_back({"t0", {ia, ib}});
    // t1 does not see a's instance again (it keeps its old voxels); b's grows into a's box.
    for (const auto& v : voxels(Eigen::Vector3d(0.02, 0, 0), Eigen::Vector3d(0.04, 0.2, 0.2)))
      ib.voxel_centers.push_back(v);
    ib.last_session = "t1";
    snapshots.push_back({"t1", {ia, ib}});
  }
};

TEST(SessionInstanceMetrics, ANeighboursSideSeenWhereARemovedBookStoodIsNoOverMerge) {
  const RemovedBookScan scan;
  InstanceMetricsParams p;
  // The final map against both passes' objects at once: b's instance covers the removed book.
  const InstanceMetrics whole =
      computeInstanceMetrics(scan.objects, scan.snapshots[1].confirmed, p);
  EXPECT_EQ(whole.instances_over_merged, 1);
  // Per pass: a is scored in the map of t0, b in the map of t1 against t1's objects only, and
  // a's instance, which t1 never saw, does not count there (else its column of b's spine would
  // make b split).
  const InstanceMetrics m = computeSessionInstanceMetrics(scan.objects, scan.snapshots, p);
  EXPECT_EQ(m.objects_evaluated, 2);
  EXPECT_EQ(m.instances_confirmed, 2);  // each scored once, where it was last seen
  EXPECT_EQ(m.instances_over_merged, 0);
  EXPECT_EQ(m.objects_split, 0);
  EXPECT_EQ(m.objects_missed, 0);
  EXPECT_NEAR(m.split_free_fraction, 1.0, 1e-12);
  ASSERT_EQ(m.evaluated.size(), 2u);
  EXPECT_EQ(m.evaluated[0].gt_id, 1);
  EXPECT_EQ(m.evaluated[0].covering, (std::vector<int64_t>{1}));
  EXPECT_EQ(m.evaluated[1].covering, (std::vector<int64_t>{2}));
}

TEST(SessionInstanceMetrics, AnObjectIsScoredInThePassThatLastObservedIt) {
  RemovedBookScan scan;
  // b stays, but pass t1 never observes it, and its instance is not seen in t1 either.
  scan.objects[1].observed_in.erase("t1");
  scan.snapshots[1].confirmed[1] = scan.snapshots[0].confirmed[1];
  InstanceMetricsParams p;
  const InstanceMetrics m = computeSessionInstanceMetrics(scan.objects, scan.snapshots, p);
  EXPECT_EQ(m.objects_evaluated, 2);
  EXPECT_EQ(m.objects_missed, 0);  // scored in t0's map, where its instance covers it
  EXPECT_NEAR(m.split_free_fraction, 1.0, 1e-12);
  // An object no pass of the scan observed is not evaluated.
  scan.objects[1].observed_in.clear();
  EXPECT_EQ(computeSessionInstanceMetrics(scan.objects, scan.snapshots, p).objects_evaluated, 1);
}

TEST(SessionInstanceMetrics, AnObjectIsScoredInTheLastPassThatObservedItEnough) {
  RemovedBookScan scan;
  // b stays; t1 glimpses it in 50 points and finds its instance in none of them.
  scan.objects[1].observed_in["t1"] = 50;
  scan.snapshots[1].confirmed[1] = scan.snapshots[0].confirmed[1];
  InstanceMetricsParams p;
  const InstanceMetrics m = computeSessionInstanceMetrics(scan.objects, scan.snapshots, p);
  // Scored in t0's map (500 points), where its instance covers it, not missed in t1's.
  EXPECT_EQ(m.objects_missed, 0);
  ASSERT_EQ(m.evaluated.size(), 2u);
  EXPECT_EQ(m.evaluated[1].covering, (std::vector<int64_t>{2}));
  // Observed enough in t1 (200 points), it is scored there: t1's map has no instance on it.
  scan.objects[1].observed_in["t1"] = 200;
  EXPECT_EQ(computeSessionInstanceMetrics(scan.objects, scan.snapshots, p).objects_missed, 1);
  // No pass observed it enough alone: the pass that observed it most.
  scan.objects[1].observed_in = {{"t0", 150}, {"t1", 100}};
  EXPECT_EQ(computeSessionInstanceMetrics(scan.objects, scan.snapshots, p).objects_missed, 0);
  scan.objects[1].observed_in = {{"t0", 100}, {"t1", 150}};
  EXPECT_EQ(computeSessionInstanceMetrics(scan.objects, scan.snapshots, p).objects_missed, 1);
}

TEST(SessionInstanceMetrics, ARemovedBooksInstanceANeighbourJoinedLaterIsNoSplitOfTheNeighbour) {
  RemovedBookScan scan;
  // One segment of b joined a's instance in t1 (a side of b seen where a stood), so t1 saw it:
  // its old voxels are where a was, plus the column it shares with b.
  scan.snapshots[1].confirmed[0].last_session = "t1";
  InstanceMetricsParams p;
  const InstanceMetrics m = computeSessionInstanceMetrics(scan.objects, scan.snapshots, p);
  // In t1 it is a's instance, not a second one on b; it is scored in t0, where a was.
  EXPECT_EQ(m.objects_split, 0);
  EXPECT_EQ(m.objects_missed, 0);
  EXPECT_EQ(m.instances_confirmed, 2);
  EXPECT_EQ(m.instances_over_merged, 0);
  ASSERT_EQ(m.evaluated.size(), 2u);
  EXPECT_EQ(m.evaluated[1].covering, (std::vector<int64_t>{2}));
  // Once it holds enough of b that only b explains, it is b's second instance after all.
  for (const auto& v : voxels(Eigen::Vector3d(0.06, 0, 0), Eigen::Vector3d(0.08, 0.2, 0.2)))
    scan.snapshots[1].confirmed[0].voxel_centers.push_back(v);
  const InstanceMetrics joined = computeSessionInstanceMetrics(scan.objects, scan.snapshots, p);
  EXPECT_EQ(joined.objects_split, 1);
  ASSERT_EQ(joined.evaluated.size(), 2u);
  EXPECT_EQ(joined.evaluated[1].covering, (std::vector<int64_t>{1, 2}));
}

TEST(SessionInstanceMetrics, ANewBookWhereARemovedOneStoodKeepsItsInstance) {
  RemovedBookScan scan;
  // c is put where a stood, in t1; t1's map has an instance on it.
  MetricObject c = scan.objects[0];
  c.gt_id = 3;
  c.present_in = {"t1"};
  c.observed_in = {{"t1", 500}};
  scan.objects.push_back(c);
  MetricInstance ic;
  ic.id = 3;
  ic.category = "book";
  ic.voxel_centers = voxels(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.04, 0.2, 0.2));
  ic.last_session = "t1";
  scan.snapshots[1].confirmed.push_back(ic);
  // b's instance keeps to b (the fixture's t1 growth into a's box would now be c's).
  scan.snapshots[1].confirmed[1].voxel_centers = scan.snapshots[0].confirmed[1].voxel_centers;
  InstanceMetricsParams p;
  const InstanceMetrics m = computeSessionInstanceMetrics(scan.objects, scan.snapshots, p);
  ASSERT_EQ(m.evaluated.size(), 3u);
  EXPECT_EQ(m.evaluated[2].gt_id, 3);
  EXPECT_EQ(m.evaluated[2].covering, (std::vector<int64_t>{3}));
  EXPECT_EQ(m.objects_missed, 0);
}

TEST(SessionInstanceMetrics, EachEvaluatedObjectNamesItsIndexInTheObjectsScored) {
  RemovedBookScan scan;
  InstanceMetricsParams p;
  // t1's map is scored against b alone: b is still object 1 of the objects given.
  const InstanceMetrics in_order = computeSessionInstanceMetrics(scan.objects, scan.snapshots, p);
  ASSERT_EQ(in_order.evaluated.size(), 2u);
  EXPECT_EQ(in_order.evaluated[0].object, 0u);
  EXPECT_EQ(in_order.evaluated[1].object, 1u);
  // b first: it is scored in t1, a in t0, so the evaluated list (in pass order) is a, b.
  std::swap(scan.objects[0], scan.objects[1]);
  const InstanceMetrics m = computeSessionInstanceMetrics(scan.objects, scan.snapshots, p);
  ASSERT_EQ(m.evaluated.size(), 2u);
  EXPECT_EQ(m.evaluated[0].gt_id, 1);
  EXPECT_EQ(m.evaluated[0].object, 1u);
  EXPECT_EQ(m.evaluated[1].gt_id, 2);
  EXPECT_EQ(m.evaluated[1].object, 0u);
  // Scored at once, the list is in the objects' order.
  const InstanceMetrics whole =
      computeInstanceMetrics(scan.objects, scan.snapshots[1].confirmed, p);
  ASSERT_EQ(whole.evaluated.size(), 2u);
  EXPECT_EQ(whole.evaluated[0].object, 0u);
  EXPECT_EQ(whole.evaluated[1].object, 1u);
}

TEST(ObservedPointCounter, APointCountsOnlyForObjectsOfItsSession) {
  RemovedBookScan scan;
  for (auto& o : scan.objects) {
    o.observed_points = 0;
    o.observed_in.clear();
  }
  ObservedPointCounter counter(&scan.objects, 0.02);
  // Inside book a, and within one voxel of b's box.
  counter.add(Eigen::Vector3f(0.035f, 0.1f, 0.1f), 1.0, "t0");
  EXPECT_DOUBLE_EQ(scan.objects[0].observed_in["t0"], 1.0);
  // The same place in t1, after a was removed: b's side, not a.
  counter.add(Eigen::Vector3f(0.035f, 0.1f, 0.1f), 1.0, "t1");
  EXPECT_EQ(scan.objects[0].observed_in.count("t1"), 0u);
  EXPECT_DOUBLE_EQ(scan.objects[1].observed_in["t1"], 1.0);
  EXPECT_DOUBLE_EQ(scan.objects[0].observed_points, 1.0);
  EXPECT_DOUBLE_EQ(scan.objects[1].observed_points, 1.0);
}

}  // namespace
}  // namespace changemon
