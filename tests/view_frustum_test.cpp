#include "mapping/core/view_frustum.h"

#include <gtest/gtest.h>

#include <random>

#include "mapping/core/frame_decoder.h"

namespace changemon {
namespace {

TEST(ViewFrustum, BoundsHoldEveryPointTheImageCanShowAndLittleElse) {
  CameraIntrinsics k;
  k.width = 256, k.height = 192, k.fx = 211, k.fy = 211, k.cx = 127.5, k.cy = 95.5;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, 1, -0.2).normalized()).matrix();
  pose.translation() = Eigen::Vector3d(2, -1, 1.4);
  const double far_z = 5.0;
  const Eigen::AlignedBox3d b = frustumBounds(k, pose, far_z);
  ASSERT_FALSE(b.isEmpty());
  EXPECT_TRUE(b.contains(pose.translation()));
  // Points anywhere in the image (to the pixels' outer edges) at any depth up to far_z.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.5, k.width - 0.5), v(-0.5, k.height - 0.5),
      z(0.0, far_z);
  for (int i = 0; i < 2000; ++i) {
    const double zz = z(rng);
    const Eigen::Vector3d cam((u(rng) - k.cx) / k.fx * zz, (v(rng) - k.cy) / k.fy * zz, zz);
    const Eigen::Vector3d world = pose * cam;
    ASSERT_TRUE(b.contains(world)) << i;
    double pu, pv;
    ASSERT_TRUE(cameraToPixel(k, cam, &pu, &pv));  // the same convention as the kernels
  }
  // Beyond far_z along the axis, or behind the camera: outside.
  EXPECT_FALSE(b.contains(pose * Eigen::Vector3d(0, 0, 2 * far_z)));
  EXPECT_FALSE(b.contains(pose * Eigen::Vector3d(0, 0, -far_z)));
  // The box of a 5 m view of a 256 x 192 camera, not of the whole world.
  EXPECT_LT(b.diagonal().norm(), 15.0);
}

TEST(ViewFrustum, UnusableIntrinsicsGiveAnEmptyBox) {
  CameraIntrinsics k;  // all zero
  EXPECT_TRUE(frustumBounds(k, Eigen::Isometry3d::Identity(), 5.0).isEmpty());
  k.width = 10, k.height = 10, k.fx = 10, k.fy = 10;
  EXPECT_FALSE(frustumBounds(k, Eigen::Isometry3d::Identity(), 5.0).isEmpty());
  EXPECT_TRUE(frustumBounds(k, Eigen::Isometry3d::Identity(), 0.0).isEmpty());
}

}  // namespace
}  // namespace changemon
