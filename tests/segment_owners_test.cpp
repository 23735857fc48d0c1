// Owners of the segments the association leaves without an instance (too few sampled pixels):
// the instance most of their pixels fall in, so the detector does not take a neighbour's small
// segment for support of a removed book.

#include "mapping/integration/segment_owners.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/support/synthetic_frame.h"

namespace changemon {
namespace {

constexpr double kRes = 0.02;

octomap::OcTreeKey keyOf(const Eigen::Vector3d& p) {
  return octomap::OcTreeKey(uint16_t(std::floor(p.x() / kRes) + 32768),
                            uint16_t(std::floor(p.y() / kRes) + 32768),
                            uint16_t(std::floor(p.z() / kRes) + 32768));
}

// A camera at the origin looking along +z (OpenCV axes), 64 x 48 px, fx 50; a wall at 2 m.
// At 1 m one pixel is 2 cm: pixel column u covers x in [(u - 31.5) * 0.02 +- 0.01].
class SegmentOwnersTest : public ::testing::Test {
 protected:
  SegmentOwnersTest() : frame_(64, 48, 50.0, Eigen::Isometry3d::Identity(), 2.0f) {
    book_ = registry_.categoryId("book", true);
    cup_ = registry_.categoryId("cup", true);
  }
  // An instance of `cls` owning the voxels of the 1 m plane seen by pixels u0..u1 x v0..v1.
  uint32_t instanceBehind(uint16_t cls, int u0, int u1, int v0, int v1) {
    const uint32_t id = registry_.createInstance(cls, 1, "t0");
    for (int v = v0; v <= v1; ++v)
      for (int u = u0; u <= u1; ++u) registry_.assignVoxel(keyOf(pointAt(u, v)), id);
    return id;
  }
  Eigen::Vector3d pointAt(int u, int v) {
    const CameraIntrinsics& k = frame_.frame().camera;
    return Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
  }
  std::vector<uint32_t> owners(std::vector<uint32_t> start, std::vector<uint8_t> wanted) {
    SegmentOwnerParams p;
    assignSegmentOwners(frame_.frame(), registry_, wanted, p, &start);
    return start;
  }

  test::SyntheticFrame frame_;
  InstanceRegistry registry_{kRes};
  uint16_t book_ = 0, cup_ = 0;
};

TEST_F(SegmentOwnersTest, ASmallSegmentGetsTheInstanceMostOfItsPixelsFallIn) {
  const uint32_t left = instanceBehind(book_, 10, 19, 10, 30);
  const uint32_t right = instanceBehind(book_, 20, 29, 10, 30);
  // A book segment across both, mostly on the right one.
  frame_.paint(17, 27, 12, 20, 1.0f, "book");
  const int16_t seg = frame_.segment("book");
  std::vector<uint32_t> start(frame_.frame().segments.size(), 0);
  std::vector<uint8_t> wanted(start.size(), 0);
  wanted[size_t(seg)] = 1;
  auto got = owners(start, wanted);
  EXPECT_EQ(got[size_t(seg)], right);
  EXPECT_NE(got[size_t(seg)], left);
  EXPECT_EQ(got[0], 0u) << "the wall is not wanted";
}

TEST_F(SegmentOwnersTest, AnAssociatedSegmentKeepsItsInstance) {
  instanceBehind(book_, 10, 19, 10, 30);
  frame_.paint(12, 16, 12, 20, 1.0f, "book");
  const int16_t seg = frame_.segment("book");
  std::vector<uint32_t> start(frame_.frame().segments.size(), 0);
  start[size_t(seg)] = 777;
  std::vector<uint8_t> wanted(start.size(), 1);
  EXPECT_EQ(owners(start, wanted)[size_t(seg)], 777u);
}

TEST_F(SegmentOwnersTest, NoOwnerWithoutASameClassInstanceOrAClearMajority) {
  instanceBehind(cup_, 10, 19, 10, 30);  // another class where the book segment lies
  frame_.paint(12, 16, 12, 20, 1.0f, "book");
  const int16_t seg = frame_.segment("book");
  std::vector<uint32_t> start(frame_.frame().segments.size(), 0);
  std::vector<uint8_t> wanted(start.size(), 1);
  EXPECT_EQ(owners(start, wanted)[size_t(seg)], 0u) << "a cup does not own a book's pixels";

  // Split evenly over three book instances: no instance holds half of the pixels.
  instanceBehind(book_, 30, 32, 10, 30);
  instanceBehind(book_, 33, 35, 10, 30);
  instanceBehind(book_, 36, 38, 10, 30);
  frame_.paint(30, 38, 12, 20, 1.0f, "book");
  EXPECT_EQ(owners(start, wanted)[size_t(seg)], 0u);
}

TEST_F(SegmentOwnersTest, PixelsOutOfRangeOrOnTheWallBehindCountForNobody) {
  const uint32_t id = instanceBehind(book_, 10, 19, 10, 30);
  // The segment's pixels measure the wall at 2 m, not the instance's plane at 1 m.
  frame_.label(12, 16, 12, 20, "book");
  const int16_t seg = frame_.segment("book");
  std::vector<uint32_t> start(frame_.frame().segments.size(), 0);
  std::vector<uint8_t> wanted(start.size(), 1);
  EXPECT_EQ(owners(start, wanted)[size_t(seg)], 0u);
  frame_.paint(12, 16, 12, 20, 1.0f, "book");
  EXPECT_EQ(owners(start, wanted)[size_t(seg)], id);
  frame_.paint(12, 16, 12, 20, 9.0f, "book");  // beyond max_range
  EXPECT_EQ(owners(start, wanted)[size_t(seg)], 0u);
}

}  // namespace
}  // namespace changemon
