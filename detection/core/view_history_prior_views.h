#pragma once
// The mapping's ViewHistory as PriorViews. Its keyframes keep depth only, so a surface at a
// voxel counts as `occupied` (class unknown): space seen through is the only "empty" evidence.

#include "detection/core/prior_views.h"
#include "mapping/core/view_history.h"

namespace changemon {

class ViewHistoryPriorViews : public PriorViews {
 public:
  explicit ViewHistoryPriorViews(const ViewHistory& history) : history_(history) {}
  PriorViewAnswer ask(const std::vector<Eigen::Vector3f>& voxels, const std::string& category,
                      double voxel_size, int64_t before_utime) const override;

 private:
  const ViewHistory& history_;
};

}  // namespace changemon
