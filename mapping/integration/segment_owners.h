#pragma once
// Which map instance a frame's segment shows, for segments the association left without one.
//
// Association works on the frame's sampled pixels (n_sample, default 5000 of ~49k), so a thing
// a few dozen pixels large (a book's spine across the room) often has fewer than
// association_min_voxels sampled voxels and no instance. Its pixels still reach the detector,
// which takes every pixel of the instance's class at a footprint voxel as support. When a
// book is removed from a row, its neighbours' sides show exactly where it stood: without an
// owner those small segments would keep supporting the removed book. This looks the
// segment's pixels up in the map (every pixel, not the sample; nothing is created, merged or
// cannot-linked) and names the instance owning most of the voxels they fall in.

#include <cstdint>
#include <vector>

#include "mapping/core/frame.h"
#include "mapping/instances/instance_registry.h"

namespace changemon {

struct SegmentOwnerParams {
  double min_range = 0.1, max_range = 5.0;
  int max_pixels = 256;    // pixels looked up per segment (evenly strided)
  int min_hits = 2;        // pixels in the owner's voxels
  double min_share = 0.6;  // owner's share of the pixels that fell in same-class instances
};

// `owners` has one entry per segment of `frame`: on entry the association's instance (0 =
// none); on return, every segment with 0 whose `wanted` byte is 1 gets the root of the
// same-class instance most of its pixels fall in, when that is clear (min_hits, min_share);
// the others keep 0.
void assignSegmentOwners(const DecodedFrame& frame, const InstanceRegistry& registry,
                         const std::vector<uint8_t>& wanted, const SegmentOwnerParams& params,
                         std::vector<uint32_t>* owners);

}  // namespace changemon
