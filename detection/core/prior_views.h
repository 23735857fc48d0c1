#pragma once
// Earlier views of the scene, for "was this space seen empty before?" (ADDED): per footprint
// voxel, how the views before a time saw it. Two sources: the mapping's ViewHistory (downsampled
// depth keyframes without labels, see view_history_prior_views.h) and labelled frames
// (FramePriorViews: tests, or any store that keeps labels, so that a table top where a phone
// now lies counts as empty of the phone).

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "mapping/core/frame.h"

namespace changemon {

struct PriorVoxelVotes {
  int32_t empty = 0;        // views that saw through the voxel
  int32_t other_class = 0;  // views with a surface there labelled another (stuff) class
  // Views of an earlier session with a surface there labelled a thing of another class: another
  // object stood there then (in the instance's own session that may be this very object under
  // the segmenter's wrong class, so those views count as occupied).
  int32_t other_thing = 0;
  int32_t own_class = 0;  // views with a surface there labelled the instance's class
  int32_t occupied = 0;   // views with a surface there, class unknown
};

// Views that saw the voxel empty of the instance: through it, or another object there.
inline int32_t seenEmpty(const PriorVoxelVotes& v) {
  return v.empty + v.other_class + v.other_thing;
}

struct PriorViewAnswer {
  std::vector<PriorVoxelVotes> votes;  // one per voxel asked about
  int32_t views_with_evidence = 0;     // views that saw any of the voxels
  int64_t first_empty_utime = 0;       // earliest view that saw one of them empty (0 = none)
};

class PriorViews {
 public:
  virtual ~PriorViews() = default;
  // How the views strictly before `before_utime` saw each of `voxels` (world centres).
  virtual PriorViewAnswer ask(const std::vector<Eigen::Vector3f>& voxels,
                              const std::string& category, double voxel_size,
                              int64_t before_utime) const = 0;
  // The same for a new instance first seen in session `own_session`: views of that session saw
  // the instance's own object before it was confirmed (too far, unsegmented, not yet enough
  // frames), so only what they saw empty (seen through, or a surface of another stuff class)
  // counts from them; a surface of unknown class or of another thing class there counts from
  // the earlier sessions only. Sources that cannot tell sessions apart answer ask().
  virtual PriorViewAnswer askForNew(const std::vector<Eigen::Vector3f>& voxels,
                                    const std::string& category, double voxel_size,
                                    int64_t before_utime,
                                    const std::string& /*own_session*/) const {
    return ask(voxels, category, voxel_size, before_utime);
  }
};

// Labelled frames, judged with the footprint evidence kernel (same tolerances as detection).
class FramePriorViews : public PriorViews {
 public:
  std::vector<DecodedFrame> frames;  // any order
  PriorViewAnswer ask(const std::vector<Eigen::Vector3f>& voxels, const std::string& category,
                      double voxel_size, int64_t before_utime) const override;
};

}  // namespace changemon
