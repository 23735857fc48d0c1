#include "mapping/core/label_seam.h"

#include <gtest/gtest.h>

#include <cmath>

#include "mapping/integration/labelled_map.h"
#include "tests/support/box_frames.h"

namespace changemon {
namespace {

// A 6x3 label image: segments 0 (book) | 1 (book) | 2 (bottle) in columns 0-1, 2-3, 4-5.
struct SeamImage {
  std::vector<int16_t> labels;
  std::vector<Segment> segments;
  SeamImage() {
    for (int v = 0; v < 3; ++v)
      for (int u = 0; u < 6; ++u) labels.push_back(int16_t(u / 2));
    for (const char* c : {"book", "book", "bottle"}) {
      Segment s;
      s.category = c;
      s.is_thing = true;
      segments.push_back(s);
    }
  }
  bool seam(int u, int v, int r) const { return onSameClassSeam(labels, segments, 6, 3, u, v, r); }
};

TEST(LabelSeam, PixelsBesideAnotherMaskOfTheirClassAreOnTheSeam) {
  const SeamImage img;
  EXPECT_TRUE(img.seam(1, 1, 1));   // book 0 beside book 1
  EXPECT_TRUE(img.seam(2, 0, 1));   // book 1 beside book 0 (first row, diagonal too)
  EXPECT_FALSE(img.seam(0, 1, 1));  // two pixels from book 1
  EXPECT_TRUE(img.seam(0, 1, 2));
  EXPECT_FALSE(img.seam(3, 1, 1));  // book 1 beside the bottle: another class
  EXPECT_FALSE(img.seam(4, 1, 1));  // the bottle beside book 1
  EXPECT_FALSE(img.seam(1, 1, 0));  // radius 0: off
  SeamImage unlabelled = img;
  for (auto& l : unlabelled.labels)
    if (l == 1) l = -1;
  EXPECT_FALSE(unlabelled.seam(1, 1, 1));  // beside unlabelled pixels
}

// Two books standing side by side, 4 cm thick (two voxels, the seam on a voxel boundary),
// spines to the camera 1.2 m away (under four pixels each),
// the left one's mask bleeding one pixel onto the right one in every frame, as dilated masks
// do, sampled as the paper samples (a tenth of the pixels: a voxel at the seam gets a point or
// two a frame, so the bleed decides its vote whenever it holds the voxel's only point).
// Returns the share of the left book's instance voxels on the right book (centre x > 0.04).
double leftBookVoxelsOnTheRightBook(int seam_px) {
  using test::Box;
  MappingConfig c = test::everyPixelConfig();
  c.n_sample = 1200;
  c.label_seam_guard_px = seam_px;
  LabelledMap map(c);
  const std::vector<Box> boxes = {
      test::tableBox(),
      {Eigen::Vector3d(0.0, 0.0, 0.7), Eigen::Vector3d(0.04, 0.2, 0.95), "book", true},
      {Eigen::Vector3d(0.04, 0.0, 0.7), Eigen::Vector3d(0.08, 0.2, 0.95), "book", true}};
  for (int i = 0; i < 40; ++i) {
    const Eigen::Vector3d eye(0.04 + 0.01 * std::sin(i * 1.7), -1.2, 0.85 + 0.02 * std::cos(i));
    DecodedFrame f = test::renderBoxes(boxes, test::lookAt(eye, Eigen::Vector3d(0.04, 0, 0.82)), i,
                                       1000 * i, "t0", 128, 96, 106.0, 10 * i + 1);
    // Segment of each book: the one whose pixels lie left (smaller u) is the left book.
    const int w = f.width(), h = f.height();
    std::vector<double> mean_u(f.segments.size(), 0), count(f.segments.size(), 0);
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        const int16_t s = f.segment_index[size_t(v) * size_t(w) + size_t(u)];
        if (s >= 0 && f.segments[size_t(s)].category == "book") mean_u[size_t(s)] += u, ++count[s];
      }
    int16_t left = -1, right = -1;
    for (size_t s = 0; s < f.segments.size(); ++s) {
      if (count[s] == 0) continue;
      mean_u[s] /= count[s];
      if (left < 0 || mean_u[s] < mean_u[size_t(left)]) left = int16_t(s);
    }
    for (size_t s = 0; s < f.segments.size(); ++s)
      if (count[s] > 0 && int16_t(s) != left) right = int16_t(s);
    EXPECT_GE(left, 0);
    EXPECT_GE(right, 0);
    const std::vector<int16_t> before = f.segment_index;
    for (int v = 0; v < h; ++v)
      for (int u = 1; u < w; ++u)
        if (before[size_t(v) * size_t(w) + size_t(u)] == right &&
            before[size_t(v) * size_t(w) + size_t(u - 1)] == left)
          f.segment_index[size_t(v) * size_t(w) + size_t(u)] = left;
    map.integrate(f);
  }
  // The left book's instance: the one with most voxels left of x = 0.04.
  uint32_t left_id = 0;
  int best = -1;
  for (const auto& [id, r] : map.registry().records()) {
    if (map.registry().category(r.class_id).name != "book") continue;
    int n = 0;
    for (const auto& k : r.footprint) n += map.registry().voxelCenter(k).x() < 0.04 ? 1 : 0;
    if (n > best) best = n, left_id = id;
  }
  const InstanceRecord* r = map.registry().instance(left_id);
  if (!r || r->footprint.empty()) return 1.0;
  int on_right = 0;
  for (const auto& k : r->footprint) on_right += map.registry().voxelCenter(k).x() > 0.04 ? 1 : 0;
  return double(on_right) / double(r->footprint.size());
}

TEST(LabelSeam, ABleedingMaskDoesNotTakeTheNeighbourBooksVoxels) {
  const double with_guard = leftBookVoxelsOnTheRightBook(1);
  const double without = leftBookVoxelsOnTheRightBook(0);
  std::printf("left book's voxels on the right book: guard %.3f, none %.3f\n", with_guard, without);
  EXPECT_LT(with_guard, 0.02);
  EXPECT_GT(without, 0.1);  // the right book's first voxel column, in frame after frame
}

}  // namespace
}  // namespace changemon
