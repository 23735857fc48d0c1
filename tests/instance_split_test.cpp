// Splitting part of an instance off into an instance of its own (InstanceRegistry::splitOff,
// LabelledMap::splitInstance, PointReservoir::splitOff): the voxels and the sample points in them
// move, the two can never merge again, ids stay unique, and the tree follows.
#include <gtest/gtest.h>

#include <sstream>

#include "mapping/instances/instance_registry.h"
#include "mapping/integration/labelled_map.h"
#include "tests/support/box_frames.h"

namespace changemon {
namespace {

constexpr double kRes = 0.02;

TEST(PointReservoir, SplitOffMovesTheSelectedPointsAndBothSidesFillUpAgain) {
  PointReservoir r(8, 1);
  for (int i = 0; i < 100; ++i) r.offer(Eigen::Vector3f(float(i % 10), 0, 0));
  ASSERT_EQ(r.points().size(), 8u);
  size_t low = 0;
  for (const auto& p : r.points()) low += p.x() < 5 ? 1 : 0;
  PointReservoir part = r.splitOff([](const Eigen::Vector3f& p) { return p.x() < 5; }, 2);
  EXPECT_EQ(part.points().size(), low);
  EXPECT_EQ(r.points().size(), 8u - low);
  for (const auto& p : part.points()) EXPECT_LT(p.x(), 5);
  for (const auto& p : r.points()) EXPECT_GE(p.x(), 5);
  // Not full any more: the next offers are taken until it is.
  const size_t before = r.points().size();
  r.offer(Eigen::Vector3f(42, 0, 0));
  EXPECT_EQ(r.points().size(), before + 1);
  EXPECT_EQ(r.points().back().x(), 42);
}

TEST(InstanceSplit, TheVoxelsAndTheirSamplePointsMoveAndTheTwoNeverMergeAgain) {
  RegistryParams params;
  params.n_discard = 0;
  params.min_frames = 1;
  InstanceRegistry reg(kRes, params);
  const auto keyAt = [&reg](double x, double y, double z) {
    octomap::OcTreeKey key;
    EXPECT_TRUE(reg.keyOf(Eigen::Vector3d(x, y, z), &key));
    return key;
  };
  const uint16_t book = reg.categoryId("book", true);
  const uint32_t a = reg.createInstance(book, 1000, "t0");
  const uint32_t neighbour = reg.createInstance(book, 1000, "t0");
  ASSERT_TRUE(reg.addCannotLink(a, neighbour));
  // Two books under one instance: x 0..0.1 (the one that stays) and 0.2..0.3.
  std::vector<octomap::OcTreeKey> left, right;
  for (int i = 0; i < 5; ++i) {
    left.push_back(keyAt(0.01 + 0.02 * i, 0.01, 0.01));
    right.push_back(keyAt(0.21 + 0.02 * i, 0.01, 0.01));
  }
  for (const auto& k : left) reg.assignVoxel(k, a);
  for (const auto& k : right) reg.assignVoxel(k, a);
  reg.recordObservation(a, 1, 1000, 1000.0, 2000, "t0");
  for (int i = 0; i < 10; ++i)
    reg.sampleOf(a)->offer(Eigen::Vector3f(0.01f + 0.03f * i, 0.01f, 0.01f));
  ASSERT_EQ(reg.instance(a)->state, InstanceState::kPresent);

  EXPECT_EQ(reg.splitOff(a, {}), 0u);
  EXPECT_EQ(reg.splitOff(a,
                         [&] {
                           std::vector<octomap::OcTreeKey> all = left;
                           all.insert(all.end(), right.begin(), right.end());
                           return all;
                         }()),
            0u)
      << "all of an instance is no part of it";
  const uint32_t next = reg.unionFind().nextId();
  const uint32_t b = reg.splitOff(a, right);
  ASSERT_EQ(b, next);
  for (const auto& k : right) EXPECT_EQ(reg.instanceAt(k), b);
  for (const auto& k : left) EXPECT_EQ(reg.instanceAt(k), a);
  const InstanceRecord* ra = reg.instance(a);
  const InstanceRecord* rb = reg.instance(b);
  ASSERT_TRUE(ra && rb);
  EXPECT_EQ(ra->footprint.size(), 5u);
  EXPECT_EQ(rb->footprint.size(), 5u);
  EXPECT_EQ(rb->class_id, book);
  EXPECT_EQ(rb->state, InstanceState::kPresent);
  EXPECT_EQ(rb->first_seen_utime, 1000);
  EXPECT_EQ(rb->last_seen_utime, 2000);
  EXPECT_EQ(rb->first_session, "t0");
  EXPECT_EQ(ra->points_seen + rb->points_seen, 1000);
  EXPECT_EQ(rb->points_seen, 500);
  for (const auto& p : rb->sample.points()) EXPECT_GE(p.x(), 0.2f);
  for (const auto& p : ra->sample.points()) EXPECT_LT(p.x(), 0.2f);
  EXPECT_FALSE(rb->sample.points().empty());
  EXPECT_TRUE(reg.cannotLink(a, b));
  EXPECT_EQ(reg.merge(a, b, 3000), 0u);
  EXPECT_TRUE(reg.cannotLink(b, neighbour)) << "distinct from what the instance was distinct from";
  // The box index knows the new instance.
  std::vector<uint32_t> near;
  reg.rootsNear(Eigen::AlignedBox3d(Eigen::Vector3d(0.19, -1, -1), Eigen::Vector3d(0.4, 1, 1)),
                &near);
  EXPECT_NE(std::find(near.begin(), near.end(), b), near.end());

  // It all survives a save and load.
  std::stringstream s;
  reg.writeTo(s);
  InstanceRegistry back = InstanceRegistry::readFrom(s);
  EXPECT_EQ(back.instanceAt(right[0]), b);
  EXPECT_TRUE(back.cannotLink(a, b));
  EXPECT_EQ(back.unionFind().nextId(), b + 1);
}

TEST(InstanceSplit, TheMapRelabelsTheSplitVoxelsInTheTree) {
  LabelledMap map(test::everyPixelConfig());
  const test::Box row{Eigen::Vector3d(0, -0.2, 0.7), Eigen::Vector3d(0.15, 0.2, 0.9), "book"};
  for (int i = 0; i < 3; ++i)
    map.integrate(
        test::renderBoxes({test::tableBox(), row}, test::frontView(i), i, i * 1000, "t0"));
  uint32_t id = 0;
  for (const auto& [root, rec] : map.registry().records())
    if (map.registry().category(rec.class_id).name == "book") id = root;
  ASSERT_NE(id, 0u);
  std::vector<octomap::OcTreeKey> part;
  for (const auto& k : map.registry().instance(id)->footprint)
    if (map.registry().voxelCenter(k).y() > 0.1) part.push_back(k);
  ASSERT_FALSE(part.empty());
  const uint32_t split = map.splitInstance(id, part);
  ASSERT_NE(split, 0u);
  for (const auto& k : part) {
    const LabelledOcTreeNode* node = map.tree().search(k);
    ASSERT_TRUE(node);
    EXPECT_EQ(node->instance(), split);
    EXPECT_EQ(map.registry().category(node->classId()).name, "book");
  }
  for (const auto& k : map.registry().instance(id)->footprint)
    EXPECT_EQ(map.tree().search(k)->instance(), id);
  EXPECT_EQ(map.splitInstance(id, {}), 0u);
}

}  // namespace
}  // namespace changemon
