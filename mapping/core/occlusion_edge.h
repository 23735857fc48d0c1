#pragma once
// Which labelled pixels are a mask bleeding over an occluding edge. A segmenter's mask follows
// the foreground object's outline give or take a pixel or two (Detectron2's masks bleed 1-2 px);
// where it bleeds outward, the extra pixels measure the surface behind the object (the shelf's
// back wall above a book, the wall beside a bottle). Labelled with the object, they put the
// object's voxels centimetres to decimetres behind it, stretch its box along the ray and join
// the halos of neighbouring objects. Such a pixel has, within a pixel or two, a clearly nearer
// pixel of the same segment: its depth is kept (occupancy, free space) and its label dropped.
// A pixel next to a nearer pixel of another segment is kept: that is its own object's surface
// beside a nearer neighbour (a book standing back from the one beside it).

#include <cstddef>
#include <cstdint>
#include <vector>

namespace changemon {

struct OcclusionEdgeParams {
  int radius_px = 2;          // how far from the nearer surface a pixel counts as behind its edge
  float min_jump_m = 0.05;    // a surface this much nearer ...
  float min_jump_rel = 0.03;  // ... or this share of the depth nearer is an occluding edge
};

// True when a pixel within radius_px of pixel (u, v), along the image's rows, columns or
// diagonals, has the same segment (labels, width * height) and a valid depth (> 0) nearer
// than depth[v * width + u] by more than the jump.
inline bool bleedsOverOcclusionEdge(const std::vector<float>& depth,
                                    const std::vector<int16_t>& labels, int width, int height,
                                    int u, int v, const OcclusionEdgeParams& p) {
  const size_t i = size_t(v) * size_t(width) + size_t(u);
  const float d = depth[i];
  const int16_t segment = labels[i];
  const float jump = d * p.min_jump_rel > p.min_jump_m ? d * p.min_jump_rel : p.min_jump_m;
  const float nearer = d - jump;
  static constexpr int kDirections[8][2] = {{1, 0}, {-1, 0}, {0, 1},  {0, -1},
                                            {1, 1}, {-1, 1}, {1, -1}, {-1, -1}};
  for (int k = 1; k <= p.radius_px; ++k)
    for (const auto& dir : kDirections) {
      const int x = u + k * dir[0], y = v + k * dir[1];
      if (x < 0 || y < 0 || x >= width || y >= height) continue;
      const size_t j = size_t(y) * size_t(width) + size_t(x);
      if (labels[j] == segment && depth[j] > 0 && depth[j] < nearer) return true;
    }
  return false;
}

}  // namespace changemon
