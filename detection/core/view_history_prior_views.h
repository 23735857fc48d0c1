#pragma once
// The mapping's ViewHistory as PriorViews. A keyframe cell that saw through a voxel votes
// `empty`; one with a surface at the voxel votes `own_class` or `other_class` when the cell's
// pixels agreed on a stuff class (a desk top where a phone now lies: other class),
// `other_thing` when they agreed on another thing class, else `occupied`.
// askForNew: at voxels an earlier session saw, the new instance's own session adds only its
// `empty` and `other_class` votes (its keyframes before the confirmation saw the object itself,
// perhaps under a wrong class); where no earlier session saw it, all of its own, with another
// thing class there counted as `occupied`.

#include "detection/core/prior_views.h"
#include "mapping/core/view_history.h"

namespace changemon {

class ViewHistoryPriorViews : public PriorViews {
 public:
  explicit ViewHistoryPriorViews(const ViewHistory& history) : history_(history) {}
  PriorViewAnswer ask(const std::vector<Eigen::Vector3f>& voxels, const std::string& category,
                      double voxel_size, int64_t before_utime) const override;
  PriorViewAnswer askForNew(const std::vector<Eigen::Vector3f>& voxels, const std::string& category,
                            double voxel_size, int64_t before_utime,
                            const std::string& own_session) const override;

 private:
  const ViewHistory& history_;
};

}  // namespace changemon
