#pragma once
// Frame integration into the labelled map: back-projection, per-voxel de-duplication, instance
// association with persistent union-find ids, one octree update per voxel, the instance
// registry's bookkeeping and the view history (free space), in that order, once per frame.
//
// Hot path (no ray casting): valid pixels (confidence >= min_confidence, depth within
// [min_range, max_range]; with n_sample > 0 that many drawn with replacement by a generator
// seeded from the frame's rig, seq and utime, so replays repeat) become world points and keys;
// one radix sort of (Morton code, segment) gives the unique voxels in tree order, each voxel's
// majority segment and each segment's voxels; the octree is then updated in one descent that
// reuses the shared path between consecutive voxels.
//
// A thing pixel on the seam between two same-class masks (label_seam.h: books in a row, one
// mask bleeding onto the next) keeps its segment for association and the instance's counts
// but casts no vote on its voxel's label: sampled sparsely, a seam voxel often holds one or
// two points, and a bleeding neighbour's point then relabels it, frame after frame, until that
// neighbour's instance covers the book beside it.
//
// Association, per monitored thing segment with at least association_min_voxels voxels
// (largest first): up to association_max_samples of its voxels are checked against the
// registry's footprint index within d_merge (one voxel ring at 2 cm); an instance of the same
// class is a candidate when at least max(3, association_min_overlap * sampled) of them are near
// it. No candidate: a new instance. Otherwise the segment joins the candidate with most exact
// voxel hits (then most near hits, then oldest id) and unions it with every other candidate it
// is not cannot-linked to (the older id stays root, the merge is recorded). Each segment's
// instance is cannot-linked to the instances of the segments of the same frame before it, so
// two objects seen side by side in one frame never merge later.
//
// A segment that finds no instance that way is checked against the instances rendered into the
// frame (rendered_overlap.h, panoptic_mapping's overlap test): when most of an unclaimed
// same-class instance's visible voxels project into the segment's pixels, the segment is that
// instance. Sparse samples of a small or young object rarely touch the few voxels it has, so
// without this each pass over it started a new tentative instance and none was confirmed. The
// same rendering refuses a match by voxels with an instance that is in view but shows almost
// none of its visible surface in the segment (its object is elsewhere in the image: the
// segment only met a strip of it, typically a neighbour's instance that took over part of this
// book while its mask was missed). The rendered overlap only matches and vetoes; it never
// unions two instances (measured: unions on it merged neighbouring books more often than they
// joined fragments). Every instance the rendering shows on labelled pixels counts the frame as
// one that showed it (InstanceRegistry::recordInView), for confirmation on consistent evidence.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <istream>
#include <memory>
#include <ostream>
#include <vector>

#include "mapping/core/frame.h"
#include "mapping/core/mapping_config.h"
#include "mapping/core/view_history.h"
#include "mapping/instances/instance_registry.h"
#include "mapping/integration/rendered_overlap.h"
#include "mapping/integration/segment_owners.h"
#include "mapping/octree/labelled_octree.h"
#include "mapping/registration/session_aligner.h"

namespace changemon {

struct IntegrationTiming {
  int64_t backproject_us = 0;  // pixel selection, back-projection, keys
  int64_t dedup_us = 0;        // radix sort and per-voxel runs
  int64_t associate_us = 0;    // segment -> instance
  int64_t tree_us = 0;         // octree update
  int64_t registry_us = 0;     // footprints, counts, samples
  int64_t views_us = 0;        // view history
  int64_t total_us = 0;
};

struct IntegrationResult {
  int64_t points = 0;  // pixels used
  size_t unique_voxels = 0;
  int segments_associated = 0;
  size_t tentative_discarded = 0;  // stale tentative instances forgotten with this frame
  int new_instances = 0;
  int merges = 0;
  size_t label_changes = 0;
  bool keyframe = false;
  IntegrationTiming timing;
};

// One used pixel of the last frame, in the world.
struct FramePoint {
  Eigen::Vector3f position;
  int16_t segment = -1;  // index into the frame's segments, -1 unlabelled
};

class LabelledMap {
 public:
  explicit LabelledMap(const MappingConfig& config);
  // Restores a saved map (tree and registry must have the config's resolution).
  LabelledMap(const MappingConfig& config, std::unique_ptr<LabelledOcTree> tree,
              InstanceRegistry registry, ViewHistory views);

  IntegrationResult integrate(const DecodedFrame& frame);
  // Splits the voxels `keys` off instance `id` into a new instance (InstanceRegistry::splitOff),
  // relabelling them in the tree too. Returns the new id, 0 when nothing was split.
  uint32_t splitInstance(uint32_t id, const std::vector<octomap::OcTreeKey>& keys);
  // Corrects the frame's pose for its pass's registration error against the map as it is
  // (SessionAligner). Call before integrate() and before anything else uses the pose.
  AlignmentStep alignToMap(DecodedFrame* frame) { return aligner_.align(frame, *tree_); }
  const SessionAligner& aligner() const { return aligner_; }
  SessionAligner& aligner() { return aligner_; }

  LabelledOcTree& tree() { return *tree_; }
  const LabelledOcTree& tree() const { return *tree_; }
  InstanceRegistry& registry() { return registry_; }
  const InstanceRegistry& registry() const { return registry_; }
  ViewHistory& viewHistory() { return views_; }
  const ViewHistory& viewHistory() const { return views_; }
  const MappingConfig& config() const { return config_; }
  int64_t framesIntegrated() const { return frames_; }
  // A restored map continues the count (mapping/io/map_state.cpp), so frame indices stay ordered.
  void restoreFramesIntegrated(int64_t frames) { frames_ = frames; }

  // The last integrated frame: its used points and, per segment, the instance root it was
  // associated with (0 = none). For evaluation and the detection loop.
  const std::vector<FramePoint>& lastPoints() const { return points_; }
  const std::vector<uint32_t>& lastSegmentInstances() const { return segment_instance_; }
  // Per segment, the instance it shows: its association, or for a monitored thing segment too
  // small to associate, the instance most of its pixels fall in (segment_owners.h). For the
  // detector's evidence; the map itself uses only the association.
  const std::vector<uint32_t>& lastSegmentOwners() const { return segment_owner_; }

  // The view-history parameters a MappingConfig implies.
  static ViewHistoryParams viewHistoryParams(const MappingConfig& config);
  static RegistryParams registryParams(const MappingConfig& config);
  static SessionAlignerParams alignerParams(const MappingConfig& config);
  static SegmentOwnerParams segmentOwnerParams(const MappingConfig& config);
  static RenderedOverlapParams renderedOverlapParams(const MappingConfig& config);

 private:
  void selectPixels(const DecodedFrame& frame);
  void backProject(const DecodedFrame& frame);
  void sortAndGroup(const DecodedFrame& frame);
  void associate(const DecodedFrame& frame, IntegrationResult* result);
  // The fresh-space rule (instance_registry.h) for the instances this frame saw, asked of the
  // view history before the frame joins it.
  void confirmOnFreshSpace(const DecodedFrame& frame);

  MappingConfig config_;
  std::unique_ptr<LabelledOcTree> tree_;
  InstanceRegistry registry_;
  ViewHistory views_;
  SessionAligner aligner_;
  SegmentOwnerParams owner_params_;
  RenderedOverlapParams render_params_;
  int64_t frames_ = 0;

  // Per-frame scratch, kept to avoid allocations.
  std::vector<float> ray_x_, ray_y_;  // (u - cx) / fx, (v - cy) / fy
  CameraIntrinsics ray_camera_;
  std::vector<uint32_t> pixels_;  // used pixel indices
  std::vector<uint32_t> valid_;   // valid pixel indices (sampling)
  std::vector<FramePoint> points_;
  std::vector<uint64_t> codes_, codes_tmp_;  // (morton << 16) | (segment + 1)
  std::vector<VoxelObservation> voxels_;
  std::vector<int16_t> voxel_segment_;                 // majority segment per unique voxel
  std::vector<std::vector<uint32_t>> segment_voxels_;  // unique voxel indices per segment
  std::vector<Eigen::AlignedBox3d> segment_reach_;     // its voxels' box grown by d_merge
  std::vector<int64_t> segment_points_;
  std::vector<uint16_t> segment_class_;
  std::vector<uint8_t> segment_monitored_;  // monitored thing segments, sampled or not
  std::vector<uint32_t> segment_instance_;
  std::vector<uint32_t> segment_owner_;
  std::vector<LabelChange> changes_;
  std::vector<RenderedOverlap> rendered_;
  std::vector<uint32_t> render_candidates_;  // roots near the view (InstanceRegistry::rootsNear)
};

}  // namespace changemon
