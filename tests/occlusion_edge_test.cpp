#include "mapping/core/occlusion_edge.h"

#include <gtest/gtest.h>

#include "mapping/integration/labelled_map.h"
#include "tests/support/box_frames.h"

namespace changemon {
namespace {

// A 9x5 image: background at 3 m (segment 0), a near object at 1 m in columns 3..5 (segment 1)
// whose mask bleeds over columns 1..2 and 6..7 onto the background.
struct StepImage {
  std::vector<float> depth = std::vector<float>(9 * 5, 3.0f);
  std::vector<int16_t> labels = std::vector<int16_t>(9 * 5, 0);
  StepImage() {
    for (int v = 0; v < 5; ++v)
      for (int u = 1; u <= 7; ++u) {
        labels[size_t(v) * 9 + size_t(u)] = 1;
        if (u >= 3 && u <= 5) depth[size_t(v) * 9 + size_t(u)] = 1.0f;
      }
  }
  bool bleeds(int u, int v, const OcclusionEdgeParams& p) const {
    return bleedsOverOcclusionEdge(depth, labels, 9, 5, u, v, p);
  }
};

TEST(OcclusionEdge, FarPixelsBesideNearerPixelsOfTheirSegmentBleed) {
  const StepImage img;
  OcclusionEdgeParams p;
  p.radius_px = 2;
  EXPECT_TRUE(img.bleeds(2, 2, p));   // next to the object, behind it, labelled as it
  EXPECT_TRUE(img.bleeds(1, 2, p));   // two pixels away
  EXPECT_TRUE(img.bleeds(7, 2, p));   // the other side
  EXPECT_FALSE(img.bleeds(3, 2, p));  // the object's own outline: nearer
  EXPECT_FALSE(img.bleeds(4, 0, p));  // inside it, first row
  EXPECT_FALSE(img.bleeds(0, 2, p));  // the background's own pixel beside the bleed
  p.radius_px = 1;
  EXPECT_FALSE(img.bleeds(1, 2, p));
  // One near pixel: its diagonal neighbours of the same segment are behind it.
  StepImage corner;
  std::fill(corner.depth.begin(), corner.depth.end(), 3.0f);
  corner.depth[size_t(2) * 9 + 4] = 1.0f;
  EXPECT_TRUE(corner.bleeds(5, 3, p));
}

TEST(OcclusionEdge, ASurfaceBesideANearerNeighbourOfAnotherSegmentIsKept) {
  // A book standing back from the one beside it: its pixels are behind the neighbour's, but
  // the neighbour is another segment, so they are its own surface.
  StepImage img;
  for (int v = 0; v < 5; ++v)
    for (int u = 0; u < 9; ++u) img.labels[size_t(v) * 9 + size_t(u)] = u >= 3 && u <= 5 ? 1 : 2;
  OcclusionEdgeParams p;
  EXPECT_FALSE(img.bleeds(2, 2, p));
  EXPECT_FALSE(img.bleeds(6, 2, p));
}

TEST(OcclusionEdge, SmallStepsAndInvalidNeighboursAreNoEdge) {
  std::vector<float> d(9 * 5, 2.0f);
  const std::vector<int16_t> labels(9 * 5, 1);
  d[4] = 1.98f;  // 2 cm nearer at 2 m: below both the 5 cm and the 3 % jump
  d[6] = 0.0f;   // invalid depth is no surface
  OcclusionEdgeParams p;
  EXPECT_FALSE(bleedsOverOcclusionEdge(d, labels, 9, 5, 5, 0, p));
  d[4] = 1.9f;  // 10 cm nearer: an occluding edge
  EXPECT_TRUE(bleedsOverOcclusionEdge(d, labels, 9, 5, 5, 0, p));
}

// A bottle 0.8 m in front of a wall whose mask bleeds one pixel onto the wall, as the
// segmenter's dilated masks do: the bled pixels measure the wall.
DecodedFrame bottleWithBleedingMask(int i) {
  using test::Box;
  const std::vector<Box> boxes = {
      {Eigen::Vector3d(1.0, -2, -1), Eigen::Vector3d(1.1, 2, 3), "wall", false},
      {Eigen::Vector3d(0.2, -0.04, 0.8), Eigen::Vector3d(0.28, 0.04, 1.1), "bottle", true}};
  const Eigen::Vector3d eye(-0.6, 0.03 * std::sin(i * 1.3), 0.95);
  DecodedFrame f = test::renderBoxes(boxes, test::lookAt(eye, Eigen::Vector3d(0.2, 0, 0.95)), i,
                                     1000 * i, "t0", 128, 96, 106.0, 10 * i + 1);
  const int w = f.width(), h = f.height();
  int16_t bottle = -1;
  for (size_t s = 0; s < f.segments.size(); ++s)
    if (f.segments[s].category == "bottle") bottle = int16_t(s);
  EXPECT_GE(bottle, 0);
  const std::vector<int16_t> before = f.segment_index;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const size_t q = size_t(v) * size_t(w) + size_t(u);
      if (before[q] == bottle) continue;
      bool touches = false;
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du) {
          const int uu = u + du, vv = v + dv;
          if (uu >= 0 && vv >= 0 && uu < w && vv < h &&
              before[size_t(vv) * size_t(w) + size_t(uu)] == bottle)
            touches = true;
        }
      if (touches) f.segment_index[q] = bottle;
    }
  return f;
}

// Share of the bottle instance's voxels nearer than the wall (x < 0.9).
double bottleVoxelsOffTheWall(int guard_px) {
  MappingConfig c = test::everyPixelConfig();
  c.label_edge_guard_px = guard_px;
  LabelledMap map(c);
  for (int i = 0; i < 6; ++i) map.integrate(bottleWithBleedingMask(i));
  int on = 0, off = 0;
  for (const auto& [id, r] : map.registry().records()) {
    if (map.registry().category(r.class_id).name != "bottle") continue;
    for (const auto& k : r.footprint) (map.registry().voxelCenter(k).x() < 0.9 ? off : on)++;
  }
  return on + off > 0 ? double(off) / double(on + off) : 0.0;
}

TEST(OcclusionEdge, MaskBleedOntoTheWallDoesNotBecomeBottleVoxels) {
  EXPECT_EQ(bottleVoxelsOffTheWall(1), 1.0);  // default guard: every bottle voxel on the bottle
  EXPECT_LT(bottleVoxelsOffTheWall(0), 0.9);  // without it, the halo on the wall is the bottle's
}

}  // namespace
}  // namespace changemon
