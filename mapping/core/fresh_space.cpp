#include "mapping/core/fresh_space.h"

#include <algorithm>

namespace changemon {

FreshSpaceAnswer earlierSessionsSawEmpty(const ViewHistory& history,
                                         const std::vector<Eigen::Vector3d>& voxel_centres,
                                         const std::string& category, int64_t before_utime,
                                         const std::string& own_session,
                                         const FreshSpaceParams& params) {
  FreshSpaceAnswer a;
  const size_t n = voxel_centres.size();
  if (n == 0) return a;
  ViewQuery q;
  q.max_utime = before_utime - 1;
  q.exclude_session = own_session;
  q.category = category;
  const size_t step =
      (n + std::max<size_t>(1, params.max_voxels) - 1) / std::max<size_t>(1, params.max_voxels);
  for (size_t i = 0; i < n; i += step) {
    ++a.asked;
    const ViewCounts c = history.query(voxel_centres[i], q);
    const int empty = c.empty + c.other_class + c.other_thing;
    const int occupied = c.occupied - c.other_class - c.other_thing;  // the class, or unknown
    if (empty + occupied == 0) continue;
    ++a.observed;
    if (empty > 0 && empty >= 2 * occupied) ++a.empty;
  }
  a.fresh = a.empty >= params.min_empty_voxels &&
            double(a.observed) >= params.min_observed_share * double(a.asked) &&
            double(a.empty) >= params.min_empty_share * double(a.observed);
  return a;
}

}  // namespace changemon
