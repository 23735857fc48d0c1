#pragma once
// Union-find over persistent instance ids with cannot-links (the paper's unpaired set S,
// Figure 3): two groups never merge if any member of one is cannot-linked to any member of the
// other. Cannot-links are kept per root, over roots only (when groups merge, their sets merge
// and every other root's set is re-pointed to the new root), so the check is one lookup in a
// sorted vector instead of a scan of members.
//
// Ids are 1, 2, 3 ... in creation order and never reused (next_id is part of the saved state);
// 0 means "no instance". On a merge the OLDER (smaller) id stays root, so every id already
// announced keeps resolving to a live instance; each merge is recorded.

#include <cstdint>
#include <istream>
#include <ostream>
#include <unordered_map>
#include <vector>

namespace changemon {

struct InstanceMerge {
  uint32_t absorbed = 0;  // id that stopped being a root
  uint32_t root = 0;      // the root it joined (the older id)
  int64_t utime = 0;      // sensor time of the frame that caused the merge
};

class InstanceUnionFind {
 public:
  // A new singleton element with the next id.
  uint32_t makeSet();
  // Root of id's group (path halving). id must be in [1, nextId()).
  uint32_t find(uint32_t id);
  // Same, without modifying the structure.
  uint32_t root(uint32_t id) const;
  bool contains(uint32_t id) const { return id >= 1 && id < parent_.size(); }
  bool isRoot(uint32_t id) const { return contains(id) && parent_[id] == id; }

  // Records that the groups of a and b are distinct objects. False if they are already one
  // group (the link is then meaningless and not recorded).
  bool addCannotLink(uint32_t a, uint32_t b);
  bool cannotLink(uint32_t a, uint32_t b) const;  // are the groups of a and b cannot-linked?
  // The group of id is gone for good (a discarded tentative instance): its cannot-links are
  // dropped from both sides, so the sets hold only groups that can still be met. Without this
  // every fragment ever cannot-linked stays in its neighbours' sets, and over weeks the sets
  // (and the saved state) grow with the frames, not with the map. Returns the links dropped.
  size_t dropCannotLinks(uint32_t id);
  // Merges the groups of a and b unless they are cannot-linked; returns the root afterwards,
  // or 0 when refused. Merging a group with itself returns its root and records nothing.
  uint32_t unite(uint32_t a, uint32_t b, int64_t utime);

  // Roots the group of id must never join (sorted).
  const std::vector<uint32_t>& cannotSet(uint32_t id) const;
  const std::vector<InstanceMerge>& history() const { return history_; }
  uint32_t nextId() const { return static_cast<uint32_t>(parent_.size()); }
  size_t size() const { return parent_.size() - 1; }  // ids created so far

  void writeTo(std::ostream& os) const;
  static InstanceUnionFind readFrom(std::istream& is);  // throws std::runtime_error

 private:
  std::vector<uint32_t> parent_ = {0};  // parent_[0] unused: id 0 is "no instance"
  std::unordered_map<uint32_t, std::vector<uint32_t>> cannot_;  // root -> sorted roots
  std::vector<InstanceMerge> history_;
};

}  // namespace changemon
