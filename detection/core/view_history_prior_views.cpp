#include "detection/core/view_history_prior_views.h"

#include <algorithm>

namespace changemon {

PriorViewAnswer ViewHistoryPriorViews::ask(const std::vector<Eigen::Vector3f>& voxels,
                                           const std::string& /*category*/, double /*voxel_size*/,
                                           int64_t before_utime) const {
  PriorViewAnswer a;
  a.votes.assign(voxels.size(), PriorVoxelVotes{});
  ViewQuery q;
  q.max_utime = before_utime - 1;
  size_t best = voxels.size();
  for (size_t i = 0; i < voxels.size(); ++i) {
    ViewCounts c = history_.query(voxels[i].cast<double>(), q);
    a.votes[i].empty = c.empty;
    a.votes[i].occupied = c.occupied;
    a.views_with_evidence = std::max(a.views_with_evidence, c.empty + c.occupied);
    if (c.empty > 0 && (best == voxels.size() || c.empty > a.votes[best].empty)) best = i;
  }
  if (best == voxels.size()) return a;
  // The earliest keyframe that saw the most-seen-through voxel empty: binary search over the
  // keyframes' times (a query counts keyframes up to a time).
  std::vector<int64_t> times;
  for (const Keyframe& k : history_.keyframes())
    if (k.utime < before_utime) times.push_back(k.utime);
  std::sort(times.begin(), times.end());
  size_t lo = 0, hi = times.size();  // first index whose prefix contains an "empty"
  const Eigen::Vector3d p = voxels[best].cast<double>();
  while (lo < hi) {
    size_t mid = (lo + hi) / 2;
    ViewQuery prefix = q;
    prefix.max_utime = times[mid];
    if (history_.query(p, prefix).empty > 0)
      hi = mid;
    else
      lo = mid + 1;
  }
  if (lo < times.size()) a.first_empty_utime = times[lo];
  return a;
}

}  // namespace changemon
