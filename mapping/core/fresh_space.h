#pragma once
// "Did earlier sessions see this place empty of the class?", asked of the view history for a
// tentative instance's footprint: the mapping's counterpart of what ADDED needs
// (detection/core/view_history_prior_views.h), used to confirm a new object with less of its own
// evidence (instance_registry.h, the fresh-space rule).
//
// Only keyframes of other sessions, before the given time, count: the instance's own session saw
// the object itself. A voxel is seen empty when such keyframes saw through it, or saw there a
// surface labelled another class (a desk top where a phone now lies, or another thing that stood
// there then), at least twice as often as a surface of the class or of no known class. The place
// is fresh when the keyframes observed at least min_observed_share of the voxels asked about and
// saw at least min_empty_share of those (and min_empty_voxels) empty: the object's underside and
// the band where it touches its support or a neighbour read occupied from any side.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "mapping/core/view_history.h"

namespace changemon {

struct FreshSpaceParams {
  double min_observed_share = 0.25;  // of the voxels asked about
  double min_empty_share = 0.75;     // of the voxels observed
  int min_empty_voxels = 3;
  size_t max_voxels = 64;  // voxels asked about: an even stride over the footprint beyond this
};

struct FreshSpaceAnswer {
  int asked = 0, observed = 0, empty = 0;
  bool fresh = false;
};

FreshSpaceAnswer earlierSessionsSawEmpty(const ViewHistory& history,
                                         const std::vector<Eigen::Vector3d>& voxel_centres,
                                         const std::string& category, int64_t before_utime,
                                         const std::string& own_session,
                                         const FreshSpaceParams& params = {});

}  // namespace changemon
