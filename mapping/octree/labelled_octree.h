#pragma once
// The labelled OctoMap: occupancy plus a panoptic label per voxel, following OctoMap's
// ColorOcTree pattern (node subclass, tree subclass, a static registration so `.ot` files
// round-trip through octomap::AbstractOcTree::read).
//
// A leaf's label is (class id, instance id) with a weight: a vote for the same label adds one
// (capped), a vote for another label removes one, and at zero the other label takes over, so a
// single wrong segmentation never flips a voxel (majority by weight). Class ids index the
// category table of the instance registry (0 = unlabelled); instance ids are union-find
// elements (0 = none, e.g. stuff such as walls), always to be resolved through find().
//
// prune() only merges eight children with the same occupancy, class and instance, so label
// boundaries survive pruning.

#include <octomap/OcTreeNode.h>
#include <octomap/OccupancyOcTreeBase.h>

#include <cstdint>
#include <functional>
#include <istream>
#include <memory>
#include <ostream>
#include <vector>

namespace changemon {

class LabelledOcTree;

class LabelledOcTreeNode : public octomap::OcTreeNode {
 public:
  friend class LabelledOcTree;

  LabelledOcTreeNode() : octomap::OcTreeNode() {}
  // Shallow like ColorOcTreeNode's: copies data, not children (trees are never copied here).
  LabelledOcTreeNode(const LabelledOcTreeNode& rhs)
      : octomap::OcTreeNode(rhs),
        instance_(rhs.instance_),
        class_id_(rhs.class_id_),
        weight_(rhs.weight_) {}

  bool operator==(const LabelledOcTreeNode& rhs) const {
    return rhs.value == value && sameLabel(rhs) && rhs.weight_ == weight_;
  }
  bool sameLabel(const LabelledOcTreeNode& rhs) const {
    return rhs.instance_ == instance_ && rhs.class_id_ == class_id_;
  }
  void copyData(const LabelledOcTreeNode& from) {
    octomap::OcTreeNode::copyData(from);
    instance_ = from.instance_;
    class_id_ = from.class_id_;
    weight_ = from.weight_;
  }

  uint32_t instance() const { return instance_; }  // raw union-find element; resolve with find()
  uint16_t classId() const { return class_id_; }
  uint16_t labelWeight() const { return weight_; }
  void setLabel(uint16_t class_id, uint32_t instance, uint16_t weight) {
    class_id_ = class_id;
    instance_ = instance;
    weight_ = weight;
  }

  std::istream& readData(std::istream& s);
  std::ostream& writeData(std::ostream& s) const;

 private:
  uint32_t instance_ = 0;
  uint16_t class_id_ = 0;
  uint16_t weight_ = 0;
};

// One voxel's observation in one frame, for LabelledOcTree::integrateBatch.
struct VoxelObservation {
  uint64_t morton = 0;  // mortonCode(key): the batch must be sorted by it
  octomap::OcTreeKey key;
  uint16_t class_id = 0;  // majority class of the voxel's pixels; 0 = no label vote
  uint32_t instance = 0;  // union-find root of that segment's instance, 0 = none
};

// A leaf whose label (class or instance) changed during a batch.
struct LabelChange {
  octomap::OcTreeKey key;
  uint16_t old_class = 0, new_class = 0;
  uint32_t old_instance = 0, new_instance = 0;  // raw ids as stored in the node
};

// Interleaves the key bits (x lowest in each triple) so that sorting by the code visits the
// leaves in the order of OctoMap's child indices: consecutive keys share most of their path.
uint64_t mortonCode(const octomap::OcTreeKey& key);

class LabelledOcTree : public octomap::OccupancyOcTreeBase<LabelledOcTreeNode> {
 public:
  explicit LabelledOcTree(double resolution);
  LabelledOcTree(const LabelledOcTree&) = delete;
  LabelledOcTree& operator=(const LabelledOcTree&) = delete;

  LabelledOcTree* create() const override { return new LabelledOcTree(resolution); }
  std::string getTreeType() const override { return "LabelledOcTree"; }

  bool isNodeCollapsible(const LabelledOcTreeNode* node) const override;
  bool pruneNode(LabelledOcTreeNode* node) override;

  // Weight at which a label saturates: a label at the cap needs this many contrary votes to be
  // replaced.
  void setLabelWeightCap(uint16_t cap) { weight_cap_ = cap < 1 ? 1 : cap; }
  uint16_t labelWeightCap() const { return weight_cap_; }

  // Applies one vote to a leaf; returns true when its label changed. resolve maps a stored
  // instance id to its current union-find root (identity if null).
  bool voteLabel(LabelledOcTreeNode* leaf, uint16_t class_id, uint32_t instance_root,
                 const std::function<uint32_t(uint32_t)>& resolve) const;

  struct BatchStats {
    size_t voxels = 0;         // observations applied
    size_t skipped = 0;        // pruned, saturated leaves the vote would not have changed
    size_t nodes_created = 0;  // tree nodes allocated (new leaves, inner nodes, expansions)
  };
  // One occupancy hit and one label vote per observation, in a single pass down the tree that
  // reuses the path shared with the previous key (the batch must be sorted by morton code, with
  // no duplicate keys). Inner occupancy (max of children) is refreshed for every touched inner
  // node once, and uniform nodes are pruned on the way back up, like updateNode() does.
  // Label changes are appended to *changes when it is not null.
  BatchStats integrateBatch(const std::vector<VoxelObservation>& batch,
                            const std::function<uint32_t(uint32_t)>& resolve,
                            std::vector<LabelChange>* changes);

  // Number of leaves (including pruned ones) and bytes held, for status reports.
  size_t memoryBytes() const { return memoryUsage(); }

 protected:
  // Registers the tree type once so AbstractOcTree::read() can create it from a `.ot` file.
  class StaticMemberInitializer {
   public:
    StaticMemberInitializer() {
      LabelledOcTree* tree = new LabelledOcTree(0.1);
      tree->clearKeyRays();
      octomap::AbstractOcTree::registerTreeType(tree);
    }
    void ensureLinking() {}
  };
  static StaticMemberInitializer labelled_octree_member_init_;

 private:
  uint16_t weight_cap_ = 16;
};

// Reads a `.ot` stream that must hold a LabelledOcTree; throws std::runtime_error naming what
// was found instead (another tree type, garbage, a truncated stream).
std::unique_ptr<LabelledOcTree> readLabelledOcTree(std::istream& is);

}  // namespace changemon
