// InstanceRegistry::rootsNear: the grid of the instances' key boxes follows every way a record
// changes (voxels assigned, a merge, a discard, a save and load), and answers what a scan of
// all records would.
#include <gtest/gtest.h>

#include <random>
#include <sstream>

#include "mapping/instances/instance_registry.h"

namespace changemon {
namespace {

constexpr double kRes = 0.02;

octomap::OcTreeKey keyAt(double x, double y, double z) {
  const auto k = [](double v) { return uint16_t(std::floor(v / kRes) + 32768); };
  return octomap::OcTreeKey(k(x), k(y), k(z));
}

std::vector<uint32_t> scanNear(const InstanceRegistry& reg, const Eigen::AlignedBox3d& region) {
  std::vector<uint32_t> roots;
  for (const auto& [root, rec] : reg.records()) {
    const Eigen::AlignedBox3d b = reg.keyBoundsBox(rec);
    if (!b.isEmpty() && b.intersects(region)) roots.push_back(root);
  }
  return roots;
}

Eigen::AlignedBox3d region(double x0, double x1) {
  return Eigen::AlignedBox3d(Eigen::Vector3d(x0, -1, -1), Eigen::Vector3d(x1, 1, 1));
}

TEST(InstanceRegistryIndex, RootsNearFollowsVoxelsMergesDiscardsAndALoad) {
  InstanceRegistry reg(kRes);
  const uint16_t cls = reg.categoryId("book", true);
  // Instances 1 m apart along x, two voxels each.
  std::vector<uint32_t> ids;
  for (int i = 0; i < 20; ++i) {
    const uint32_t id = reg.createInstance(cls, 0, "t0");
    reg.assignVoxel(keyAt(i, 0, 0), id);
    reg.assignVoxel(keyAt(i + 0.02, 0, 0), id);
    ids.push_back(id);
  }
  const uint32_t empty = reg.createInstance(cls, 0, "t0");  // no voxels: no box, never near
  std::vector<uint32_t> got;
  reg.rootsNear(region(2.5, 4.5), &got);
  EXPECT_EQ(got, (std::vector<uint32_t>{ids[3], ids[4]}));
  // A voxel far off grows a box: it is found there from now on.
  reg.assignVoxel(keyAt(30.5, 0, 0), ids[7]);
  reg.rootsNear(region(30, 31), &got);
  EXPECT_EQ(got, (std::vector<uint32_t>{ids[7]}));
  // A merge: the absorbed root is gone, the survivor spans both places (and instance 7's box
  // now spans 7 to 30.5 m).
  ASSERT_EQ(reg.merge(ids[3], ids[10], 5), ids[3]);
  reg.rootsNear(region(9.5, 10.5), &got);
  EXPECT_EQ(got, (std::vector<uint32_t>{ids[3], ids[7]}));
  // A discard of stale tentative instances (all of them are tentative here).
  const uint64_t erased = reg.recordsErased();
  EXPECT_EQ(erased, 1u);  // the merge
  for (uint32_t id : ids) reg.recordObservation(id, 0, 1, 1.0, 0, "t0");
  const uint32_t fresh = ids[15];
  reg.recordObservation(fresh, 100, 1, 1.0, 0, "t0");
  EXPECT_GT(reg.discardStaleTentative(100, 50), 0u);
  EXPECT_GT(reg.recordsErased(), erased);
  reg.rootsNear(region(-1, 40), &got);
  EXPECT_EQ(got, scanNear(reg, region(-1, 40)));
  EXPECT_NE(std::find(got.begin(), got.end(), fresh), got.end());
  EXPECT_EQ(std::find(got.begin(), got.end(), ids[4]), got.end());

  // A loaded registry answers the same (the grid is rebuilt, not saved).
  std::stringstream ss;
  reg.writeTo(ss);
  InstanceRegistry back = InstanceRegistry::readFrom(ss);
  std::vector<uint32_t> got_back;
  back.rootsNear(region(-1, 40), &got_back);
  EXPECT_EQ(got_back, got);
  (void)empty;
}

TEST(InstanceRegistryIndex, RandomChangesAnswerAsAScanWould) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pos(-8, 8);
  std::uniform_int_distribution<int> pick(0, 99);
  InstanceRegistry reg(kRes);
  const uint16_t cls = reg.categoryId("cup", true);
  std::vector<uint32_t> ids;
  for (int i = 0; i < 100; ++i) ids.push_back(reg.createInstance(cls, 0, "t0"));
  std::vector<uint32_t> got;
  for (int step = 0; step < 3000; ++step) {
    const uint32_t id = ids[size_t(pick(rng))];
    if (step % 97 == 0) {
      reg.merge(id, ids[size_t(pick(rng))], step);  // refused or not, the grid follows
    } else {
      reg.assignVoxel(keyAt(pos(rng), pos(rng), pos(rng) * 0.2), id);
    }
    if (step % 50 == 0) {
      const double x = pos(rng);
      const Eigen::AlignedBox3d r(Eigen::Vector3d(x, x - 2, -1), Eigen::Vector3d(x + 1.5, x, 1));
      reg.rootsNear(r, &got);
      ASSERT_EQ(got, scanNear(reg, r)) << "step " << step;
    }
  }
}

}  // namespace
}  // namespace changemon
