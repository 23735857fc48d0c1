#pragma once
// Ground-truth observation of objects by a pass: which share of an object's surface the pass's
// frames actually saw, and when they first saw it.
//
// An object's surface is sampled deterministically (about one point per cm^2, capped); points
// that touch something else (the board a book stands on, the neighbouring book) are dropped,
// so the denominator is the surface one could ever see. A point counts as observed in a frame
// when it projects into the image, faces the camera, the sensor kept that pixel valid with
// high confidence, and the exact rendered depth there reaches the point within a tolerance.
// For an object absent from the pass (removed, or moved away) its former surface points are
// used and the test is that the line of sight reached them: rendered depth >= point depth - tol.

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "mapping/core/frame.h"
#include "mapping/simulation/scene.h"

namespace changemon::sim {

struct VisibilityOptions {
  double sample_spacing_m = 0.01;     // one point per cm^2 ...
  int max_points = 2500;              // ... capped (the spacing grows for big objects)
  double contact_offset_m = 0.004;    // a point whose outward offset is inside something is hidden
  double depth_tolerance_m = 0.015;   // plus the footprint of a pixel at the point's depth
  int first_observed_min_points = 5;  // a frame "observes" an object when it sees this many
  double first_observed_min_share = 0.02;  // ... and this share of its points
};

// Exposed surface samples of scene.objects[index] (see above).
std::vector<SurfacePoint> sampleExposedSurface(const Scene& scene, int index,
                                               const VisibilityOptions& options);

struct ObjectVisibility {
  double visible_fraction = 0;
  int32_t first_frame = -1;  // index within the pass, -1 if never observed
  int64_t first_utime = 0;
};

// Accumulates observation over the frames of one pass.
class VisibilityAccumulator {
 public:
  explicit VisibilityAccumulator(VisibilityOptions options = {}) : options_(options) {}

  // present: the object is in the pass's scene at these points; otherwise they are its
  // former surface and only the line of sight is tested.
  void addObject(int32_t gt_id, std::vector<SurfacePoint> points, bool present);

  // One frame: true camera pose (OpenCV axes), exact rendered depth, and which pixels the
  // sensor kept usable (valid and high confidence); usable may be empty (all usable).
  void addFrame(int32_t frame_index, int64_t utime, const CameraIntrinsics& k,
                const Eigen::Isometry3d& world_T_camera, const std::vector<float>& true_depth,
                const std::vector<uint8_t>& usable);

  ObjectVisibility result(int32_t gt_id) const;  // zero fraction for an unknown id

 private:
  struct Tracked {
    int32_t gt_id;
    std::vector<SurfacePoint> points;
    bool present;
    Eigen::Vector3d centre;
    double radius;
    std::vector<uint8_t> seen;
    int64_t seen_count = 0;
    ObjectVisibility vis;
  };
  VisibilityOptions options_;
  std::vector<Tracked> objects_;
};

}  // namespace changemon::sim
