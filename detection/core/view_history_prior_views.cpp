#include "detection/core/view_history_prior_views.h"

#include <algorithm>

namespace changemon {

PriorViewAnswer ViewHistoryPriorViews::ask(const std::vector<Eigen::Vector3f>& voxels,
                                           const std::string& category, double voxel_size,
                                           int64_t before_utime) const {
  return askForNew(voxels, category, voxel_size, before_utime, "");
}

PriorViewAnswer ViewHistoryPriorViews::askForNew(const std::vector<Eigen::Vector3f>& voxels,
                                                 const std::string& category, double /*voxel_size*/,
                                                 int64_t before_utime,
                                                 const std::string& own_session) const {
  PriorViewAnswer a;
  a.votes.assign(voxels.size(), PriorVoxelVotes{});
  ViewQuery q;
  q.max_utime = before_utime - 1;
  q.category = category;
  // With `own_session`: every vote of the other sessions, and only the "empty" votes of its own.
  ViewQuery earlier = q, own = q;
  earlier.exclude_session = own.only_session = own_session;
  size_t best = voxels.size();
  for (size_t i = 0; i < voxels.size(); ++i) {
    const Eigen::Vector3d p = voxels[i].cast<double>();
    ViewCounts c = history_.query(p, own_session.empty() ? q : earlier);
    if (!own_session.empty()) {
      const ViewCounts o = history_.query(p, own);
      if (c.empty + c.occupied > 0) {
        c.empty += o.empty;
        c.occupied += o.other_class;
        c.other_class += o.other_class;
      } else {
        c = o;              // no earlier session saw it: its own session's views are all there is
        c.other_thing = 0;  // ... and another thing class there may be this object
      }
    }
    PriorVoxelVotes& v = a.votes[i];
    v.empty = c.empty;
    v.own_class = c.own_class;
    v.other_class = c.other_class;
    v.other_thing = c.other_thing;
    v.occupied = c.occupied - c.own_class - c.other_class - c.other_thing;
    a.views_with_evidence = std::max(a.views_with_evidence, c.empty + c.occupied);
    if (seenEmpty(v) > 0 && (best == voxels.size() || seenEmpty(v) > seenEmpty(a.votes[best])))
      best = i;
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
    const ViewCounts c = history_.query(p, prefix);
    if (c.empty + c.other_class + c.other_thing > 0)
      hi = mid;
    else
      lo = mid + 1;
  }
  if (lo < times.size()) a.first_empty_utime = times[lo];
  return a;
}

}  // namespace changemon
