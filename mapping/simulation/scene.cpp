#include "mapping/simulation/scene.h"

#include <algorithm>
#include <limits>

namespace changemon::sim {

namespace {
constexpr int kLeafSize = 2;

// Slab test of a ray against a node box; inv = 1 / dir per axis (may be inf).
template <class Node>
inline bool hitsNode(const Node& n, const Eigen::Vector3d& o, const Eigen::Vector3d& inv,
                     double t_max, double* t_enter) {
  double t0 = 0.0, t1 = t_max;
  for (int a = 0; a < 3; ++a) {
    double ta = (n.lo[a] - o[a]) * inv[a];
    double tb = (n.hi[a] - o[a]) * inv[a];
    if (ta > tb) std::swap(ta, tb);
    // NaN (0 * inf) when the origin lies on a slab plane of a parallel ray: treat as inside.
    if (ta == ta) t0 = std::max(t0, ta);
    if (tb == tb) t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  *t_enter = t0;
  return true;
}
}  // namespace

void Scene::build() {
  prims_.clear();
  prim_object_.clear();
  for (int i = 0; i < static_cast<int>(objects.size()); ++i)
    for (const auto& p : objects[i].parts) {
      prims_.push_back(p);
      prim_object_.push_back(i);
    }
  prim_box_.resize(prims_.size());
  for (size_t i = 0; i < prims_.size(); ++i) prim_box_[i] = prims_[i].worldAabb();
  prim_order_.resize(prims_.size());
  for (size_t i = 0; i < prims_.size(); ++i) prim_order_[i] = static_cast<int>(i);
  nodes_.clear();
  nodes_.reserve(2 * prims_.size() + 1);
  if (!prims_.empty()) buildNode(0, static_cast<int>(prims_.size()));
}

int Scene::buildNode(int first, int count) {
  Node node;
  Eigen::AlignedBox3d box, centres;
  for (int i = first; i < first + count; ++i) {
    box.extend(prim_box_[prim_order_[i]]);
    centres.extend(prim_box_[prim_order_[i]].center());
  }
  for (int a = 0; a < 3; ++a) {
    node.lo[a] = box.min()[a];
    node.hi[a] = box.max()[a];
  }
  const int index = static_cast<int>(nodes_.size());
  nodes_.push_back(node);
  if (count <= kLeafSize) {
    nodes_[index].first = first;
    nodes_[index].count = count;
    return index;
  }
  // Surface area heuristic over 16 bins of the primitive centres along each axis: rooms mix
  // 2 m shelf panels with 2 cm books, where a median split makes boxes that overlap a lot.
  constexpr int kBins = 16;
  auto area = [](const Eigen::AlignedBox3d& b) {
    if (b.isEmpty()) return 0.0;
    const Eigen::Vector3d d = b.sizes();
    return d.x() * d.y() + d.y() * d.z() + d.x() * d.z();
  };
  int best_axis = -1;
  double best_cost = std::numeric_limits<double>::infinity(), best_split = 0;
  for (int axis = 0; axis < 3; ++axis) {
    const double lo = centres.min()[axis], extent = centres.max()[axis] - lo;
    if (extent < 1e-9) continue;
    Eigen::AlignedBox3d bin_box[kBins];
    int bin_count[kBins] = {};
    auto binOf = [&](int p) {
      const int b = static_cast<int>(kBins * (prim_box_[p].center()[axis] - lo) / extent);
      return std::min(kBins - 1, std::max(0, b));
    };
    for (int i = first; i < first + count; ++i) {
      const int b = binOf(prim_order_[i]);
      bin_box[b].extend(prim_box_[prim_order_[i]]);
      ++bin_count[b];
    }
    for (int split = 1; split < kBins; ++split) {
      Eigen::AlignedBox3d left_box, right_box;
      int nl = 0, nr = 0;
      for (int b = 0; b < split; ++b) {
        if (bin_count[b]) left_box.extend(bin_box[b]);
        nl += bin_count[b];
      }
      for (int b = split; b < kBins; ++b) {
        if (bin_count[b]) right_box.extend(bin_box[b]);
        nr += bin_count[b];
      }
      if (nl == 0 || nr == 0) continue;
      const double cost = area(left_box) * nl + area(right_box) * nr;
      if (cost < best_cost) {
        best_cost = cost;
        best_axis = axis;
        best_split = lo + extent * split / kBins;
      }
    }
  }
  int mid = first + count / 2;
  if (best_axis >= 0) {
    auto* begin = prim_order_.data() + first;
    auto* end = begin + count;
    auto* m = std::partition(begin, end, [&](int p) {
      const double lo = centres.min()[best_axis], extent = centres.max()[best_axis] - lo;
      const int b = std::min(
          kBins - 1,
          std::max(0, static_cast<int>(kBins * (prim_box_[p].center()[best_axis] - lo) / extent)));
      return lo + extent * b / kBins < best_split;
    });
    mid = static_cast<int>(m - prim_order_.data());
  }
  if (mid == first || mid == first + count) {
    // All centres coincide along every axis: split by order.
    mid = first + count / 2;
  }
  const int left = buildNode(first, mid - first);
  const int right = buildNode(mid, first + count - mid);
  nodes_[index].left = left;
  nodes_[index].right = right;
  return index;
}

bool Scene::castRay(const Eigen::Vector3d& o, const Eigen::Vector3d& dir, double t_min, RayHit* hit,
                    int hint_primitive) const {
  double best = std::numeric_limits<double>::infinity();
  bool found = false;
  // Room shell from inside: the exit of the interior box bounds everything else.
  if (room.contains(o)) {
    for (int a = 0; a < 3; ++a) {
      if (dir[a] == 0) continue;
      const bool positive = dir[a] > 0;
      const double t = ((positive ? room.max()[a] : room.min()[a]) - o[a]) / dir[a];
      if (t > t_min && t < best) {
        best = t;
        hit->object = room_face_object[2 * a + (positive ? 1 : 0)];
        hit->primitive = -1;
        hit->normal = Eigen::Vector3d::Zero();
        hit->normal[a] = positive ? -1.0 : 1.0;
        found = true;
      }
    }
  }
  if (nodes_.empty()) {
    if (found) hit->t = best;
    return found;
  }
  auto test = [&](int p) {
    double t;
    Eigen::Vector3d n;
    if (prims_[p].intersect(o, dir, t_min, best, &t, &n)) {
      best = t;
      hit->object = prim_object_[p];
      hit->primitive = p;
      hit->normal = n;
      found = true;
    }
  };
  if (hint_primitive >= 0 && hint_primitive < static_cast<int>(prims_.size())) test(hint_primitive);
  const Eigen::Vector3d inv(1.0 / dir.x(), 1.0 / dir.y(), 1.0 / dir.z());
  struct Entry {
    int node;
    double t_enter;
  };
  Entry stack[64];
  int top = 0;
  double t_root;
  if (hitsNode(nodes_[0], o, inv, best, &t_root)) stack[top++] = {0, t_root};
  while (top > 0) {
    const Entry e = stack[--top];
    if (e.t_enter > best) continue;  // a nearer hit was found since it was pushed
    const Node& node = nodes_[e.node];
    if (node.left < 0) {
      for (int i = node.first; i < node.first + node.count; ++i)
        if (prim_order_[i] != hint_primitive) test(prim_order_[i]);
      continue;
    }
    double tl = 0, tr = 0;
    const bool hl = hitsNode(nodes_[node.left], o, inv, best, &tl);
    const bool hr = hitsNode(nodes_[node.right], o, inv, best, &tr);
    // Visit the nearer child first (pushed last).
    if (hl && hr) {
      if (tl < tr) {
        stack[top++] = {node.right, tr};
        stack[top++] = {node.left, tl};
      } else {
        stack[top++] = {node.left, tl};
        stack[top++] = {node.right, tr};
      }
    } else if (hl) {
      stack[top++] = {node.left, tl};
    } else if (hr) {
      stack[top++] = {node.right, tr};
    }
  }
  if (found) hit->t = best;
  return found;
}

bool Scene::occupied(const Eigen::Vector3d& p, int exclude_object) const {
  if (!room.contains(p)) return true;
  if (nodes_.empty()) return false;
  int stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    bool inside = true;
    for (int a = 0; a < 3; ++a) inside = inside && p[a] >= node.lo[a] && p[a] <= node.hi[a];
    if (!inside) continue;
    if (node.left < 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        const int q = prim_order_[i];
        if (prim_object_[q] != exclude_object && prims_[q].contains(p)) return true;
      }
      continue;
    }
    stack[top++] = node.left;
    stack[top++] = node.right;
  }
  return false;
}

int Scene::indexOf(int32_t gt_id) const {
  for (int i = 0; i < static_cast<int>(objects.size()); ++i)
    if (objects[i].gt_id == gt_id) return i;
  return -1;
}

}  // namespace changemon::sim
