#pragma once
// The per-frame evidence kernel of the visibility detector: projects an instance's footprint
// (world voxel centres) into one depth image and sorts every voxel into support, contradiction
// (seen through, or the surface is there but belongs to another class), occluded or unobserved.
// Only support and contradiction are evidence; occluded and unobserved voxels say nothing.
//
// Plain inputs (a DecodedFrame, a category, voxel centres) so it can be tested on hand-built
// geometry. Cost: a fixed number of pixel reads per voxel; the caller bounds the voxel count.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "detection/detection_config.h"
#include "mapping/core/frame.h"

namespace changemon {

enum class VoxelEvidence : uint8_t {
  kUnobserved = 0,  // outside the image, behind the camera, out of range, bad depth
  kOccluded,        // something is clearly in front of the voxel
  kSupport,         // surface at the voxel, labelled with the instance's class
  kSeenThrough,     // the measured surface is clearly behind the voxel: the voxel is empty
  kOtherClass,      // surface at the voxel, but labelled with another class
  // Surface at the voxel without a usable label: none (a segmenter miss), or another class too
  // far away for the depth to tell the object from what is behind it. No evidence.
  kUnlabelledSurface,
  // Surface at the voxel, of the instance's class, but of an object known to be another one (its
  // segment's instance is cannot-linked with ours): the neighbour's side where a removed book
  // stood, or a sliver of an instance wedged between two books that have instances of their
  // own. No evidence, and it does not count for coverage either: the voxel shows the
  // neighbour, so it says nothing about whether our object is there, and a sliver whose only
  // evidence is the gap beside it must not reach min_coverage on its neighbours' surfaces.
  kOtherObject,
};

// Geometry and sensor tolerances of the kernel (from DetectionConfig, see fromConfig()).
struct FootprintEvidenceParams {
  double depth_noise_sigmas = 2.5;  // tolerance in units of the depth noise sigma
  double depth_noise_base = 0.001;  // m: sigma(d) = base + quadratic * d^2
  double depth_noise_quadratic = 0.0025;
  double registration_tolerance = 0.015;  // m: pose error between passes
  int min_confidence = 2;                 // lowest ARKit confidence used as evidence (high)
  double min_range = 0.1;                 // m
  double max_range = 5.0;                 // m
  int max_neighbourhood_px = 1;           // pixel radius searched around each projection
  // Another class's surface within the depth tolerance contradicts the instance only where the
  // tolerance is at most this (3.8 m away with the defaults): at 4-5 m it spans 13-17 cm, the
  // shelf's back or the wall behind a book lies within it, and a book is one pixel wide, so
  // "another class at the voxel" would be mask noise.
  double other_class_max_tolerance = 0.12;  // m
  // Another class's surface in front of the voxel by more than this share of the tolerance is
  // an occluder, not a contradiction. Where an object was, the surface seen is what stood
  // behind or under it (the table top, the shelf's back): at or behind the voxel, up to depth
  // noise. At 3 m the tolerance is about 9 cm, and the side panel of a shelf 5-9 cm in front of
  // a bottle standing inside it read as "another class at the voxel" (lab-heavy bottle 85,
  // README "Change detection", session 40).
  double other_class_front_share = 0.3;
  // Another class's surface at the voxel, with pixels clearly in front of it in the same
  // neighbourhood (at least this many per other-class pixel), is an occluder's edge: mixed pixels
  // between the occluder and what lies behind it, and the occluder's mask bleeding over its
  // outline, carry a depth at the voxel and another class's label there. It occludes the voxel.
  // Traced on dense_shelf-heavy: present bottle 441, behind another object in the last ten frames
  // of the later pass, read 11-41 of its 167 positions per frame as another class (the rest
  // occluded), until it was nearly reported removed. 0: off.
  double other_class_edge_share = 0.5;
  // A supported voxel whose pixels of the instance's class lie on average more than
  // this (or support_behind_sigmas of the depth noise, where that is more) behind it sees what
  // lay under or behind the instance, within the tolerance: the next book of a stack, 2 cm
  // below the top one that was taken (lab-default book 67: 180 of its 256 positions read as
  // support). When more than support_behind_share of a frame's supported voxels are so, the
  // frame shows that layer, and they count as seen through; fewer are the mixed pixels and
  // noise along the instance's edges. The limit is above what the pass aligner leaves (2-11 mm
  // on the benchmark) and grows with the sensor's noise. A pass misregistered by more (a
  // rotation left over, at range) reads as a layer too: see README "Session 49". 0: off.
  double support_behind_shift = 0.015;  // m
  double support_behind_sigmas = 1.0;
  double support_behind_share = 0.5;

  static FootprintEvidenceParams fromConfig(const DetectionConfig& config);
};

struct FootprintEvidence {
  int32_t support = 0;
  int32_t seen_through = 0;
  int32_t other_class = 0;
  int32_t unlabelled_surface = 0;
  int32_t other_object = 0;
  int32_t occluded = 0;
  int32_t unobserved = 0;

  // Voxels whose state the frame revealed (present or absent), i.e. that count for coverage.
  int32_t observed() const { return support + seen_through + other_class + unlabelled_surface; }
  int32_t contradicted() const { return seen_through + other_class; }
  int32_t total() const { return observed() + other_object + occluded + unobserved; }
};

// Per-frame data shared by every instance checked against one frame: the inverse pose and,
// per category, which of the frame's segments carry it.
class EvidenceFrame {
 public:
  // `segment_instances`, when given: per segment of the frame, the map instance it was
  // associated with (LabelledMap::lastSegmentInstances; 0 = none).
  // `distinct(a, b)`: whether two instances are known to be different objects (cannot-linked:
  // seen apart in one frame); only those make a segment "another object's".
  EvidenceFrame(const DecodedFrame& frame, const FootprintEvidenceParams& params,
                const std::vector<uint32_t>* segment_instances = nullptr,
                std::function<bool(uint32_t, uint32_t)> distinct = nullptr);

  const DecodedFrame& frame() const { return frame_; }
  const FootprintEvidenceParams& params() const { return params_; }
  const Eigen::Isometry3d& cameraTWorld() const { return camera_T_world_; }
  // The instance a segment was associated with (0 = none or unknown).
  uint32_t segmentInstance(int segment) const {
    return segment_instances_ && segment >= 0 && size_t(segment) < segment_instances_->size()
               ? (*segment_instances_)[size_t(segment)]
               : 0;
  }
  // Whether the segment belongs to an object known to differ from `instance`.
  bool segmentIsOtherObject(int segment, uint32_t instance) const {
    const uint32_t owner = segmentInstance(segment);
    return owner != 0 && owner != instance && distinct_ && distinct_(owner, instance);
  }
  // One byte per segment of the frame: 1 where the segment's category equals `category`.
  const std::vector<uint8_t>& categoryMask(const std::string& category) const;
  // Conservative frustum test: false only when no part of the box can be in the image within
  // the range limits (used to skip instances before any per-voxel work).
  bool boxMayBeInView(const Eigen::AlignedBox3d& world_box) const;
  // Cheaper and looser: false only when no part of the sphere can be in view.
  bool sphereMayBeInView(const Eigen::Vector3d& world_centre, double radius) const;

 private:
  const DecodedFrame& frame_;
  FootprintEvidenceParams params_;
  Eigen::Isometry3d camera_T_world_;
  const std::vector<uint32_t>* segment_instances_;
  std::function<bool(uint32_t, uint32_t)> distinct_;
  std::vector<Eigen::Vector3d> side_normals_;  // inward normals of the frustum's side planes
  mutable std::vector<std::pair<std::string, std::vector<uint8_t>>> masks_;
};

// Depth tolerance used for "the surface is at the voxel" at measured depth `depth` (m).
double surfaceTolerance(const FootprintEvidenceParams& params, double depth, double voxel_size);

// Sorts every voxel of `voxels` (world centres) into its evidence class for one frame.
// `per_voxel`, when given, receives one VoxelEvidence per voxel (same order).
// `instance_id` (when not 0, with an EvidenceFrame that knows the segments' instances): a pixel
// of the instance's class whose segment the map associated with another instance known to be a
// different object is no support: it is the neighbour (a book next to a removed one shows its
// side where the removed one stood). It is kOtherObject, not a contradiction, because the
// association itself can be wrong between touching objects.
FootprintEvidence evaluateFootprint(const EvidenceFrame& frame, const std::string& category,
                                    const std::vector<Eigen::Vector3f>& voxels, double voxel_size,
                                    std::vector<VoxelEvidence>* per_voxel = nullptr,
                                    uint32_t instance_id = 0);

}  // namespace changemon
