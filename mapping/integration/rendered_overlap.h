#pragma once
// How much of each map instance's surface, as the camera sees it in this frame, lies in each of
// the frame's segments: panoptic_mapping's association by rendered overlap, in voxels.
//
// Association by 3-D proximity compares the frame's sampled voxels with the voxels an instance
// collected before, both sparse at n_sample 5000 (a book across the room gets a handful of
// samples per frame, each in another voxel), so a small or young instance is often not found
// again and the object ends up as several tentative instances, none confirmed. Here every
// footprint voxel of an instance in view is projected into the image and, where the frame's
// depth at that pixel agrees with the voxel's (so it is visible, not occluded and not gone),
// counted for the segment labelling that pixel (the full label image, not the sample). An
// instance most of whose visible voxels fall in one segment is that segment's object, however
// few of the segment's samples touched its voxels.
//
// Cost: one transform and one depth lookup per footprint voxel of the instances whose key box
// is in front of the camera and of a wanted class; nothing per pixel.

#include <cstdint>
#include <vector>

#include "mapping/core/frame.h"
#include "mapping/instances/instance_registry.h"

namespace changemon {

struct RenderedOverlapParams {
  double min_range = 0.1, max_range = 5.0;
  // A voxel is visible when the frame's depth at its pixel is within this of the voxel
  // centre's depth: half a voxel diagonal plus depth noise that grows with range.
  double depth_tolerance = 0.03;      // m
  double depth_tolerance_rel = 0.02;  // share of the depth added to it
  // The association (segment_association.cpp, step 2c) takes an instance for a segment when at
  // least min_hits of its visible voxels and min_share of them fall in the segment
  // (mapping.association_rendered_share). Measured with the view bridge on the default-noise,
  // validation and all benchmark scenes: 0.8 beat 0.5 (the split-free and over-merge figures of
  // all three sets, removed precision) and was about as good as 0.9 and 0.95 for the map but
  // better for the detector; 3 hits beat 2 and 4 (measured earlier).
  int min_hits = 3;
  double min_share = 0.8;
  // ... and refuses a match by voxels (steps 2, 2b) or a union (step 4) with an instance with
  // at least veto_min_visible visible voxels of which less than veto_share fall in the segment.
  // Measured (default scenes): 0.2 beat 0.1, 0.15, 0.25, 0.3; 5, 10, 20 visible about equal.
  int veto_min_visible = 5;
  double veto_share = 0.2;
};

struct RenderedOverlap {
  uint32_t root = 0;     // instance
  int16_t segment = -1;  // frame segment index
  int hits = 0;          // visible footprint voxels whose pixel the segment labels
  int visible = 0;       // all visible footprint voxels of the instance in this frame
};

// For every instance whose class has wanted_class[class_id] != 0, one entry per segment (of any
// class) holding at least one of its visible voxels, with the instance's visible count. Entries
// ordered by root, then segment (deterministic); an instance none of whose visible voxels is
// labelled has none. `candidates`, when given: the only roots to consider, ascending (those
// whose box meets renderedOverlapRegion(), from InstanceRegistry::rootsNear; the others
// cannot be visible); null: every record.
void renderedOverlaps(const DecodedFrame& frame, const InstanceRegistry& registry,
                      const std::vector<uint8_t>& wanted_class, const RenderedOverlapParams& params,
                      std::vector<RenderedOverlap>* out,
                      const std::vector<uint32_t>* candidates = nullptr);

// The world box holding every voxel renderedOverlaps can count as visible in `frame`: the
// view out to max_range plus the depth tolerance there.
Eigen::AlignedBox3d renderedOverlapRegion(const DecodedFrame& frame,
                                          const RenderedOverlapParams& params);

}  // namespace changemon
