#include "mapping/instances/instance_union_find.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "mapping/io/binary_stream.h"

namespace changemon {

namespace {
const std::vector<uint32_t> kEmpty;

void insertSorted(std::vector<uint32_t>& v, uint32_t x) {
  auto it = std::lower_bound(v.begin(), v.end(), x);
  if (it == v.end() || *it != x) v.insert(it, x);
}
void eraseSorted(std::vector<uint32_t>& v, uint32_t x) {
  auto it = std::lower_bound(v.begin(), v.end(), x);
  if (it != v.end() && *it == x) v.erase(it);
}
}  // namespace

uint32_t InstanceUnionFind::makeSet() {
  if (parent_.size() >= 0xFFFFFFFFull) throw std::runtime_error("instance ids exhausted");
  const uint32_t id = static_cast<uint32_t>(parent_.size());
  parent_.push_back(id);
  return id;
}

uint32_t InstanceUnionFind::find(uint32_t id) {
  if (!contains(id)) return 0;
  while (parent_[id] != id) {
    parent_[id] = parent_[parent_[id]];
    id = parent_[id];
  }
  return id;
}

uint32_t InstanceUnionFind::root(uint32_t id) const {
  if (!contains(id)) return 0;
  while (parent_[id] != id) id = parent_[id];
  return id;
}

const std::vector<uint32_t>& InstanceUnionFind::cannotSet(uint32_t id) const {
  auto it = cannot_.find(root(id));
  return it == cannot_.end() ? kEmpty : it->second;
}

bool InstanceUnionFind::cannotLink(uint32_t a, uint32_t b) const {
  const uint32_t ra = root(a), rb = root(b);
  if (ra == 0 || rb == 0 || ra == rb) return false;
  const auto& set = cannotSet(ra);
  return std::binary_search(set.begin(), set.end(), rb);
}

bool InstanceUnionFind::addCannotLink(uint32_t a, uint32_t b) {
  const uint32_t ra = find(a), rb = find(b);
  if (ra == 0 || rb == 0 || ra == rb) return false;
  insertSorted(cannot_[ra], rb);
  insertSorted(cannot_[rb], ra);
  return true;
}

size_t InstanceUnionFind::dropCannotLinks(uint32_t id) {
  auto it = cannot_.find(root(id));
  if (it == cannot_.end()) return 0;
  const uint32_t gone = it->first;
  const std::vector<uint32_t> others = std::move(it->second);
  cannot_.erase(it);
  for (uint32_t other : others) {
    auto o = cannot_.find(other);
    if (o == cannot_.end()) continue;
    eraseSorted(o->second, gone);
    if (o->second.empty()) cannot_.erase(o);
  }
  return others.size();
}

uint32_t InstanceUnionFind::unite(uint32_t a, uint32_t b, int64_t utime) {
  const uint32_t ra = find(a), rb = find(b);
  if (ra == 0 || rb == 0) return 0;
  if (ra == rb) return ra;
  if (cannotLink(ra, rb)) return 0;
  const uint32_t root = std::min(ra, rb), absorbed = std::max(ra, rb);
  parent_[absorbed] = root;
  auto it = cannot_.find(absorbed);
  if (it != cannot_.end()) {
    std::vector<uint32_t> moved = std::move(it->second);
    cannot_.erase(it);
    auto& root_set = cannot_[root];
    for (uint32_t other : moved) {
      // Keep every set over roots only: the other root now points at the surviving root.
      auto& other_set = cannot_[other];
      eraseSorted(other_set, absorbed);
      insertSorted(other_set, root);
      insertSorted(root_set, other);
    }
  }
  history_.push_back({absorbed, root, utime});
  return root;
}

namespace {
constexpr char kTag[4] = {'C', 'M', 'U', 'F'};
constexpr uint32_t kVersion = 1;
}  // namespace

void InstanceUnionFind::writeTo(std::ostream& os) const {
  binio::putHeader(os, kTag, kVersion);
  binio::putVector(os, parent_);
  // Deterministic order: sorted by root.
  std::vector<uint32_t> roots;
  roots.reserve(cannot_.size());
  for (const auto& [r, set] : cannot_)
    if (!set.empty()) roots.push_back(r);
  std::sort(roots.begin(), roots.end());
  binio::put<uint64_t>(os, roots.size());
  for (uint32_t r : roots) {
    binio::put<uint32_t>(os, r);
    binio::putVector(os, cannot_.at(r));
  }
  binio::put<uint64_t>(os, history_.size());
  for (const auto& m : history_) {
    binio::put<uint32_t>(os, m.absorbed);
    binio::put<uint32_t>(os, m.root);
    binio::put<int64_t>(os, m.utime);
  }
}

InstanceUnionFind InstanceUnionFind::readFrom(std::istream& is) {
  binio::getHeader(is, kTag, kVersion, "instance union-find");
  InstanceUnionFind uf;
  uf.parent_ = binio::getVector<uint32_t>(is, "union-find parents");
  if (uf.parent_.empty() || uf.parent_[0] != 0)
    throw std::runtime_error("union-find: element 0 must be the unused 'no instance' slot");
  for (size_t i = 1; i < uf.parent_.size(); ++i)
    if (uf.parent_[i] == 0 || uf.parent_[i] > i)
      throw std::runtime_error("union-find: parent of id " + std::to_string(i) + " is invalid (" +
                               std::to_string(uf.parent_[i]) + ")");
  const uint64_t n_sets = binio::get<uint64_t>(is, "cannot-set count");
  if (n_sets > uf.parent_.size()) throw std::runtime_error("union-find: too many cannot-sets");
  for (uint64_t k = 0; k < n_sets; ++k) {
    const uint32_t r = binio::get<uint32_t>(is, "cannot-set root");
    auto set = binio::getVector<uint32_t>(is, "cannot-set", uf.parent_.size());
    if (!uf.isRoot(r)) throw std::runtime_error("union-find: cannot-set of a non-root id");
    for (uint32_t x : set)
      if (!uf.isRoot(x)) throw std::runtime_error("union-find: cannot-set names a non-root id");
    if (!std::is_sorted(set.begin(), set.end()))
      throw std::runtime_error("union-find: cannot-set not sorted");
    uf.cannot_[r] = std::move(set);
  }
  const uint64_t n_hist = binio::get<uint64_t>(is, "merge history count");
  if (n_hist > uf.parent_.size()) throw std::runtime_error("union-find: history too long");
  uf.history_.resize(n_hist);
  for (auto& m : uf.history_) {
    m.absorbed = binio::get<uint32_t>(is, "merge absorbed id");
    m.root = binio::get<uint32_t>(is, "merge root id");
    m.utime = binio::get<int64_t>(is, "merge utime");
  }
  return uf;
}

}  // namespace changemon
