#include "mapping/octree/labelled_octree.h"

#include <octomap/AbstractOcTree.h>

#include <algorithm>
#include <memory>
#include <stdexcept>
#include <string>

namespace changemon {

std::istream& LabelledOcTreeNode::readData(std::istream& s) {
  s.read(reinterpret_cast<char*>(&value), sizeof(value));
  s.read(reinterpret_cast<char*>(&instance_), sizeof(instance_));
  s.read(reinterpret_cast<char*>(&class_id_), sizeof(class_id_));
  s.read(reinterpret_cast<char*>(&weight_), sizeof(weight_));
  return s;
}

std::ostream& LabelledOcTreeNode::writeData(std::ostream& s) const {
  s.write(reinterpret_cast<const char*>(&value), sizeof(value));
  s.write(reinterpret_cast<const char*>(&instance_), sizeof(instance_));
  s.write(reinterpret_cast<const char*>(&class_id_), sizeof(class_id_));
  s.write(reinterpret_cast<const char*>(&weight_), sizeof(weight_));
  return s;
}

namespace {
// Spreads the 16 bits of v to every third bit of a 48-bit word.
inline uint64_t spread3(uint64_t v) {
  v &= 0xFFFF;
  v = (v | (v << 32)) & 0x00FF00000000FFFFull;
  v = (v | (v << 16)) & 0x00FF0000FF0000FFull;
  v = (v | (v << 8)) & 0xF00F00F00F00F00Full;
  v = (v | (v << 4)) & 0x30C30C30C30C30C3ull;
  v = (v | (v << 2)) & 0x9249249249249249ull;
  return v;
}
}  // namespace

uint64_t mortonCode(const octomap::OcTreeKey& key) {
  return spread3(key[0]) | (spread3(key[1]) << 1) | (spread3(key[2]) << 2);
}

LabelledOcTree::LabelledOcTree(double resolution)
    : octomap::OccupancyOcTreeBase<LabelledOcTreeNode>(resolution) {
  labelled_octree_member_init_.ensureLinking();
}

LabelledOcTree::StaticMemberInitializer LabelledOcTree::labelled_octree_member_init_;

bool LabelledOcTree::isNodeCollapsible(const LabelledOcTreeNode* node) const {
  if (!nodeChildExists(node, 0)) return false;
  const LabelledOcTreeNode* first = getNodeChild(node, 0);
  if (nodeHasChildren(first)) return false;
  for (unsigned i = 1; i < 8; ++i) {
    if (!nodeChildExists(node, i)) return false;
    const LabelledOcTreeNode* child = getNodeChild(node, i);
    if (nodeHasChildren(child) || child->getValue() != first->getValue() ||
        !child->sameLabel(*first))
      return false;
  }
  return true;
}

bool LabelledOcTree::pruneNode(LabelledOcTreeNode* node) {
  if (!isNodeCollapsible(node)) return false;
  // Same occupancy and label in all children; the collapsed node keeps the weakest weight.
  uint16_t weight = getNodeChild(node, 0)->weight_;
  for (unsigned i = 1; i < 8; ++i) weight = std::min(weight, getNodeChild(node, i)->weight_);
  node->copyData(*getNodeChild(node, 0));
  node->weight_ = weight;
  for (unsigned i = 0; i < 8; ++i) deleteNodeChild(node, i);
  delete[] node->children;
  node->children = nullptr;
  return true;
}

bool LabelledOcTree::voteLabel(LabelledOcTreeNode* leaf, uint16_t class_id, uint32_t instance_root,
                               const std::function<uint32_t(uint32_t)>& resolve) const {
  if (class_id == 0) return false;  // unlabelled pixels vote for nothing
  if (leaf->class_id_ == 0 || leaf->weight_ == 0) {
    const bool changed = leaf->class_id_ != class_id || leaf->instance_ != instance_root;
    leaf->setLabel(class_id, instance_root, 1);
    return changed;
  }
  bool agrees = leaf->class_id_ == class_id;
  if (agrees && instance_root != 0 && leaf->instance_ != 0 && leaf->instance_ != instance_root) {
    const uint32_t stored_root = resolve ? resolve(leaf->instance_) : leaf->instance_;
    agrees = stored_root == instance_root;
  }
  if (agrees) {
    if (leaf->weight_ < weight_cap_) ++leaf->weight_;
    if (leaf->instance_ == 0 && instance_root != 0) {  // the class was known, now its instance
      leaf->instance_ = instance_root;
      return true;
    }
    return false;
  }
  if (--leaf->weight_ > 0) return false;
  leaf->setLabel(class_id, instance_root, 1);
  return true;
}

LabelledOcTree::BatchStats LabelledOcTree::integrateBatch(
    const std::vector<VoxelObservation>& batch, const std::function<uint32_t(uint32_t)>& resolve,
    std::vector<LabelChange>* changes) {
  BatchStats stats;
  if (batch.empty()) return stats;
  constexpr unsigned kDepth = 16;
  const float hit = prob_hit_log;
  const float clamp_max = clamping_thres_max;

  // fresh[d]: path[d] was created during this descent (childless because new, not pruned).
  bool fresh[kDepth + 1] = {};
  if (root == nullptr) {
    root = new LabelledOcTreeNode();
    ++tree_size;
    ++stats.nodes_created;
    fresh[0] = true;
  }
  // path[d] is the node at depth d on the current key's path; valid for d <= valid_depth.
  LabelledOcTreeNode* path[kDepth + 1];
  path[0] = root;
  unsigned valid_depth = 0;
  // Inner nodes on the path below `depth` are done: refresh their occupancy, try to prune.
  auto finishBelow = [&](unsigned depth) {
    for (unsigned d = std::min(valid_depth, kDepth - 1); d > depth; --d) {
      LabelledOcTreeNode* n = path[d];
      if (nodeHasChildren(n)) {
        n->updateOccupancyChildren();
        pruneNode(n);
      }
    }
    valid_depth = std::min(valid_depth, depth);
  };

  uint64_t previous = 0;
  bool first = true;
  for (const VoxelObservation& obs : batch) {
    unsigned shared = 0;  // depth of the deepest node shared with the previous key
    if (!first) {
      const uint64_t diff = obs.morton ^ previous;
      shared = diff == 0 ? kDepth : kDepth - 1 - (63 - __builtin_clzll(diff)) / 3;
    }
    first = false;
    previous = obs.morton;
    finishBelow(shared);

    unsigned d = valid_depth;
    bool skipped = false;
    while (d < kDepth) {
      LabelledOcTreeNode* node = path[d];
      const unsigned level = kDepth - 1 - d;  // bit of the key that selects the child
      const unsigned child = ((obs.key[0] >> level) & 1u) | (((obs.key[1] >> level) & 1u) << 1) |
                             (((obs.key[2] >> level) & 1u) << 2);
      if (!nodeChildExists(node, child)) {
        if (!nodeHasChildren(node) && !fresh[d]) {
          // A pruned leaf standing for 8^(16-d) voxels: leave it if the update changes nothing.
          const bool saturated = node->getValue() >= clamp_max;
          const bool same_label =
              obs.class_id == 0 ||
              (node->class_id_ == obs.class_id && node->weight_ >= weight_cap_ &&
               (obs.instance == 0 || node->instance_ == obs.instance ||
                (resolve && resolve(node->instance_) == obs.instance)));
          if (saturated && same_label) {
            skipped = true;
            break;
          }
          expandNode(node);
          stats.nodes_created += 8;
          fresh[d + 1] = false;
        } else {
          createNodeChild(node, child);
          ++stats.nodes_created;
          fresh[d + 1] = true;
        }
      } else {
        fresh[d + 1] = false;
      }
      path[d + 1] = getNodeChild(node, child);
      ++d;
    }
    valid_depth = d;
    if (skipped) {
      ++stats.skipped;
      continue;
    }
    LabelledOcTreeNode* leaf = path[kDepth];
    const float v = leaf->getValue() + hit;
    leaf->setValue(v > clamp_max ? clamp_max : v);
    const uint16_t old_class = leaf->class_id_;
    const uint32_t old_instance = leaf->instance_;
    if (voteLabel(leaf, obs.class_id, obs.instance, resolve) && changes)
      changes->push_back({obs.key, old_class, leaf->class_id_, old_instance, leaf->instance_});
    ++stats.voxels;
  }
  finishBelow(0);
  if (nodeHasChildren(root)) root->updateOccupancyChildren();
  if (stats.nodes_created > 0) size_changed = true;
  return stats;
}

std::unique_ptr<LabelledOcTree> readLabelledOcTree(std::istream& is) {
  std::unique_ptr<octomap::AbstractOcTree> tree(octomap::AbstractOcTree::read(is));
  if (!tree) throw std::runtime_error("not a readable OctoMap .ot stream");
  if (tree->getTreeType() != "LabelledOcTree")
    throw std::runtime_error("octree is a " + tree->getTreeType() + ", not a LabelledOcTree");
  if (!is && !is.eof()) throw std::runtime_error("octree stream truncated");
  return std::unique_ptr<LabelledOcTree>(static_cast<LabelledOcTree*>(tree.release()));
}

}  // namespace changemon
