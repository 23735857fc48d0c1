#include "mapping/octree/labelled_octree.h"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <sstream>

namespace changemon {
namespace {

using octomap::OcTreeKey;

VoxelObservation obs(const OcTreeKey& k, uint16_t cls, uint32_t inst) {
  VoxelObservation o;
  o.key = k;
  o.morton = mortonCode(k);
  o.class_id = cls;
  o.instance = inst;
  return o;
}

void integrateSorted(LabelledOcTree& tree, std::vector<VoxelObservation> batch,
                     std::vector<LabelChange>* changes = nullptr) {
  std::sort(batch.begin(), batch.end(), [](const VoxelObservation& a, const VoxelObservation& b) {
    return a.morton < b.morton;
  });
  tree.integrateBatch(batch, nullptr, changes);
}

TEST(LabelledOcTree, NodeStaysSmall) { EXPECT_LE(sizeof(LabelledOcTreeNode), 24u); }

TEST(LabelledOcTree, MortonOrderFollowsChildIndices) {
  // Keys differing only in the lowest bit of x, y, z map to codes 0..7 = OctoMap child index.
  const OcTreeKey base(32768, 32768, 32768);
  for (unsigned i = 0; i < 8; ++i) {
    OcTreeKey k(base[0] + (i & 1), base[1] + ((i >> 1) & 1), base[2] + ((i >> 2) & 1));
    EXPECT_EQ(mortonCode(k) - mortonCode(base), i);
  }
}

TEST(LabelledOcTree, BatchUpdateMatchesOctomapUpdateNode) {
  LabelledOcTree tree(0.02);
  octomap::OcTree reference(0.02);
  std::vector<VoxelObservation> batch;
  for (int x = -20; x < 20; x += 3)
    for (int y = -5; y < 7; y += 2)
      for (int z = 0; z < 4; ++z) {
        const OcTreeKey k(32768 + x, 32768 + y, 32768 + z);
        batch.push_back(obs(k, 0, 0));
      }
  for (int frame = 0; frame < 3; ++frame) {
    integrateSorted(tree, batch);
    for (const auto& o : batch) reference.updateNode(o.key, true);
  }
  EXPECT_EQ(tree.size(), reference.size());
  for (const auto& o : batch) {
    auto* a = tree.search(o.key);
    auto* b = reference.search(o.key);
    ASSERT_NE(a, nullptr);
    ASSERT_NE(b, nullptr);
    EXPECT_FLOAT_EQ(a->getLogOdds(), b->getLogOdds());
  }
  // Inner nodes hold the maximum of their children, as in OctoMap.
  EXPECT_FLOAT_EQ(tree.getRoot()->getLogOdds(), reference.getRoot()->getLogOdds());
  EXPECT_EQ(tree.search(OcTreeKey(32768 + 1, 32768, 32768)), nullptr);
}

TEST(LabelledOcTree, OneWrongLabelDoesNotFlipSustainedOtherClassRelabels) {
  LabelledOcTree tree(0.02);
  const OcTreeKey k(40000, 40000, 40000);
  const uint16_t book = 3, cup = 4;
  for (int i = 0; i < 5; ++i) integrateSorted(tree, {obs(k, book, 7)});
  EXPECT_EQ(tree.search(k)->labelWeight(), 5);
  std::vector<LabelChange> changes;
  integrateSorted(tree, {obs(k, cup, 9)}, &changes);
  EXPECT_EQ(tree.search(k)->classId(), book);
  EXPECT_EQ(tree.search(k)->instance(), 7u);
  EXPECT_EQ(tree.search(k)->labelWeight(), 4);
  EXPECT_TRUE(changes.empty());
  // Four more contrary votes bring the weight to zero: the other class takes over.
  for (int i = 0; i < 3; ++i) integrateSorted(tree, {obs(k, cup, 9)}, &changes);
  EXPECT_EQ(tree.search(k)->classId(), book);
  integrateSorted(tree, {obs(k, cup, 9)}, &changes);
  EXPECT_EQ(tree.search(k)->classId(), cup);
  EXPECT_EQ(tree.search(k)->instance(), 9u);
  ASSERT_EQ(changes.size(), 1u);
  EXPECT_EQ(changes[0].old_class, book);
  EXPECT_EQ(changes[0].new_instance, 9u);
}

TEST(LabelledOcTree, WeightIsCappedAndInstanceResolvedThroughRoot) {
  LabelledOcTree tree(0.02);
  tree.setLabelWeightCap(4);
  const OcTreeKey k(40000, 40000, 40000);
  for (int i = 0; i < 10; ++i) integrateSorted(tree, {obs(k, 2, 5)});
  EXPECT_EQ(tree.search(k)->labelWeight(), 4);
  // Instance 5 was merged into 3: a vote for root 3 agrees with the stored 5.
  auto resolve = [](uint32_t id) { return id == 5 ? 3u : id; };
  VoxelObservation o = obs(k, 2, 3);
  std::vector<LabelChange> changes;
  tree.integrateBatch({o}, resolve, &changes);
  EXPECT_TRUE(changes.empty());
  EXPECT_EQ(tree.search(k)->labelWeight(), 4);
  // Without resolution, 3 is another instance and costs weight.
  tree.integrateBatch({o}, nullptr, &changes);
  EXPECT_EQ(tree.search(k)->labelWeight(), 3);
}

TEST(LabelledOcTree, PruneKeepsLabelBoundariesAndPrunesUniformRegions) {
  LabelledOcTree tree(0.02);
  // Block A: 4x4x4 voxels of one label; block B next to it: half class 1, half class 2.
  std::vector<VoxelObservation> batch;
  for (int x = 0; x < 4; ++x)
    for (int y = 0; y < 4; ++y)
      for (int z = 0; z < 4; ++z) {
        batch.push_back(obs(OcTreeKey(32768 + x, 32768 + y, 32768 + z), 1, 11));
        const uint16_t cls = x < 2 ? 1 : 2;
        batch.push_back(
            obs(OcTreeKey(32768 + 8 + x, 32768 + y, 32768 + z), cls, cls == 1 ? 12 : 0));
      }
  for (int i = 0; i < 20; ++i) integrateSorted(tree, batch);  // saturate occupancy
  tree.prune();
  // Block A collapsed to a single node at depth 14 (4^3 voxels); block B into 2x(2x4x4)...
  EXPECT_LT(tree.getNumLeafNodes(), 2u * 64u / 4u);
  const auto* a = tree.search(OcTreeKey(32768 + 1, 32768 + 2, 32768 + 3));
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->classId(), 1);
  EXPECT_EQ(a->instance(), 11u);
  for (int x = 0; x < 4; ++x)
    for (int y = 0; y < 4; ++y) {
      const auto* b = tree.search(OcTreeKey(32768 + 8 + x, 32768 + y, 32768 + 1));
      ASSERT_NE(b, nullptr);
      EXPECT_EQ(b->classId(), x < 2 ? 1 : 2) << x << "," << y;
      EXPECT_EQ(b->instance(), x < 2 ? 12u : 0u);
    }
  // The block with two labels may not collapse into a single node above the boundary.
  unsigned deepest_boundary = 0;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it)
    if (it.getX() > 8 * 0.02) deepest_boundary = std::max(deepest_boundary, it.getDepth());
  EXPECT_EQ(deepest_boundary, 15u);  // 2x2x2 blocks of one class each, at depth 15

  // A later vote inside a pruned region expands it and changes only that voxel.
  std::vector<LabelChange> changes;
  for (int i = 0; i < 20; ++i)
    integrateSorted(tree, {obs(OcTreeKey(32768, 32768, 32768), 5, 0)}, &changes);
  EXPECT_EQ(tree.search(OcTreeKey(32768, 32768, 32768))->classId(), 5);
  EXPECT_EQ(tree.search(OcTreeKey(32769, 32768, 32768))->classId(), 1);
  EXPECT_EQ(changes.size(), 1u);
}

TEST(LabelledOcTree, OtRoundTripThroughAbstractOcTreeReadKeepsLabels) {
  LabelledOcTree tree(0.05);
  std::vector<VoxelObservation> batch;
  for (int x = 0; x < 10; ++x)
    batch.push_back(obs(OcTreeKey(32768 + x, 32760, 32770 - x), uint16_t(1 + x % 3), 100u + x));
  integrateSorted(tree, batch);
  integrateSorted(tree, batch);
  std::stringstream ss;
  ASSERT_TRUE(tree.write(ss));
  std::unique_ptr<octomap::AbstractOcTree> generic(octomap::AbstractOcTree::read(ss));
  ASSERT_NE(generic, nullptr);
  EXPECT_EQ(generic->getTreeType(), "LabelledOcTree");
  auto* back = dynamic_cast<LabelledOcTree*>(generic.get());
  ASSERT_NE(back, nullptr);
  EXPECT_DOUBLE_EQ(back->getResolution(), 0.05);
  EXPECT_EQ(back->size(), tree.size());
  for (const auto& o : batch) {
    const auto* n = back->search(o.key);
    ASSERT_NE(n, nullptr);
    EXPECT_EQ(n->classId(), o.class_id);
    EXPECT_EQ(n->instance(), o.instance);
    EXPECT_EQ(n->labelWeight(), 2);
    EXPECT_FLOAT_EQ(n->getLogOdds(), tree.search(o.key)->getLogOdds());
  }
  std::stringstream again;
  tree.write(again);
  EXPECT_NO_THROW(readLabelledOcTree(again));
}

TEST(LabelledOcTree, ReadRejectsOtherTreeTypesAndGarbage) {
  octomap::OcTree plain(0.05);
  plain.updateNode(octomap::point3d(0, 0, 0), true);
  std::stringstream ss;
  plain.write(ss);
  EXPECT_THROW(readLabelledOcTree(ss), std::runtime_error);
  std::stringstream garbage("not an octree at all");
  EXPECT_THROW(readLabelledOcTree(garbage), std::runtime_error);
}

}  // namespace
}  // namespace changemon
