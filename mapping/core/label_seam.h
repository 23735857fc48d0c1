#pragma once
// Which labelled pixels lie on the seam between two masks of the same class. A segmenter's mask
// bleeds a pixel or two over its outline (Detectron2's masks do, and so does the simulator's
// segmenter model); between two touching objects of one class (books in a row, phones side by
// side) the bleed lands on the neighbour's surface, at its own depth, so the occluding-edge
// guard (occlusion_edge.h) cannot tell it. A pixel with another segment of the same class
// within radius_px is ambiguous: which of the two objects it shows depends on which mask bled.
// Its point still counts for its segment (association, evidence, the instance's sample); it
// only casts no vote on its voxel's label, so the votes of the pixels clear of the seam decide
// which instance a voxel at the boundary belongs to and an instance does not creep over its
// neighbour one bleed at a time.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "mapping/core/frame.h"

namespace changemon {

// True when a pixel within radius_px of (u, v) (the square around it, diagonals included: a
// bleed runs along the outline in every direction) has another segment of the same category.
// labels: width * height segment indices into segments, -1 unlabelled.
inline bool onSameClassSeam(const std::vector<int16_t>& labels,
                            const std::vector<Segment>& segments, int width, int height, int u,
                            int v, int radius_px) {
  const int16_t s = labels[size_t(v) * size_t(width) + size_t(u)];
  if (s < 0 || size_t(s) >= segments.size()) return false;
  for (int y = v - radius_px; y <= v + radius_px; ++y) {
    if (y < 0 || y >= height) continue;
    for (int x = u - radius_px; x <= u + radius_px; ++x) {
      if (x < 0 || x >= width) continue;
      const int16_t o = labels[size_t(y) * size_t(width) + size_t(x)];
      // Most neighbours carry the same segment or none: the category is compared rarely.
      if (o >= 0 && o != s && size_t(o) < segments.size() &&
          segments[size_t(o)].category == segments[size_t(s)].category)
        return true;
    }
  }
  return false;
}

}  // namespace changemon
