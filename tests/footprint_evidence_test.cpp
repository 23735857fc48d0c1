// The per-frame evidence kernel on hand-built geometry: a camera at the origin looking down +z
// at a wall 3 m away, and a 10 x 10 cm cup footprint (front face) 1.5 m in front of it.
#include "detection/evidence/footprint_evidence.h"

#include <gtest/gtest.h>

#include <random>

#include "tests/support/synthetic_frame.h"

namespace changemon {
namespace {

using test::SyntheticFrame;
using test::voxelBlock;

constexpr int kW = 160, kH = 120;
constexpr double kFx = 200;
constexpr double kVoxel = 0.02;

// The cup's footprint: 5 x 5 voxels at z = 1.5 m, centred on the optical axis, which project
// to about +-5.3 px around the image centre. Pixels of the object: centre +-8 px.
std::vector<Eigen::Vector3f> cupVoxels() {
  return voxelBlock({-0.04, -0.04, 1.5}, {0.04, 0.04, 1.5}, kVoxel);
}
constexpr int kU0 = 79 - 8, kU1 = 80 + 8, kV0 = 59 - 8, kV1 = 60 + 8;

SyntheticFrame wallFrame() {
  return SyntheticFrame(kW, kH, kFx, Eigen::Isometry3d::Identity(), 3.0f);
}

FootprintEvidence evaluate(const DecodedFrame& f, std::vector<VoxelEvidence>* per_voxel = nullptr,
                           FootprintEvidenceParams params = FootprintEvidenceParams()) {
  EvidenceFrame ef(f, params);
  return evaluateFootprint(ef, "cup", cupVoxels(), kVoxel, per_voxel);
}

TEST(FootprintEvidence, SurfaceOfTheSameClassIsSupport) {
  SyntheticFrame s = wallFrame();
  s.paint(kU0, kU1, kV0, kV1, 1.5f, "cup");
  std::vector<VoxelEvidence> per_voxel;
  FootprintEvidence e = evaluate(s.frame(), &per_voxel);
  EXPECT_EQ(e.support, 25);
  EXPECT_EQ(e.contradicted(), 0);
  EXPECT_EQ(e.observed(), 25);
  ASSERT_EQ(per_voxel.size(), 25u);
  for (VoxelEvidence v : per_voxel) EXPECT_EQ(v, VoxelEvidence::kSupport);
}

TEST(FootprintEvidence, DepthNoiseWithinToleranceIsStillSupport) {
  SyntheticFrame s = wallFrame();
  // 1 cm behind the voxel centres, and 2 cm (where a surface the whole footprint sees that far
  // behind is the layer below, off here): within noise + half a voxel + registration tolerance.
  s.paint(kU0, kU1, kV0, kV1, 1.51f, "cup");
  EXPECT_EQ(evaluate(s.frame()).support, 25);
  s.paint(kU0, kU1, kV0, kV1, 1.52f, "cup");
  FootprintEvidenceParams no_layer;
  no_layer.support_behind_shift = 0;
  EXPECT_EQ(evaluate(s.frame(), nullptr, no_layer).support, 25);
  // 30 cm behind is clearly behind: seen through (the wall-like surface carries the cup label
  // here, which must not matter: it is not at the voxel).
  s.paint(kU0, kU1, kV0, kV1, 1.8f, "cup");
  FootprintEvidence e = evaluate(s.frame());
  EXPECT_EQ(e.support, 0);
  EXPECT_EQ(e.seen_through, 25);
}

TEST(FootprintEvidence, EmptySpaceIsSeenThrough) {
  SyntheticFrame s = wallFrame();  // nothing at 1.5 m: the wall 1.5 m behind the voxels
  std::vector<VoxelEvidence> per_voxel;
  FootprintEvidence e = evaluate(s.frame(), &per_voxel);
  EXPECT_EQ(e.seen_through, 25);
  EXPECT_EQ(e.support, 0);
  EXPECT_EQ(e.observed(), 25);
  for (VoxelEvidence v : per_voxel) EXPECT_EQ(v, VoxelEvidence::kSeenThrough);
}

TEST(FootprintEvidence, AnotherClassAtTheVoxelIsContradiction) {
  // The table top where the cup was: a surface at the voxels' depth, labelled table.
  SyntheticFrame s = wallFrame();
  s.paint(kU0 - 20, kU1 + 20, kV0 - 20, kV1 + 20, 1.505f, "table");
  FootprintEvidence e = evaluate(s.frame());
  EXPECT_EQ(e.other_class, 25);
  EXPECT_EQ(e.support, 0);
  EXPECT_EQ(e.contradicted(), 25);
}

TEST(FootprintEvidence, AnotherClassInFrontOfTheVoxelOccludesIt) {
  // A shelf's side panel in front of the voxels, within the depth tolerance: an occluder, not
  // the surface where the object stood. Just in front (depth noise), it still contradicts.
  const FootprintEvidenceParams params;
  const double tol = surfaceTolerance(params, 1.5, kVoxel);
  SyntheticFrame s = wallFrame();
  s.paint(kU0 - 20, kU1 + 20, kV0 - 20, kV1 + 20, float(1.5 - 0.6 * tol), "shelf");
  FootprintEvidence e = evaluate(s.frame());
  EXPECT_EQ(e.occluded, 25);
  EXPECT_EQ(e.contradicted(), 0);
  s.paint(kU0 - 20, kU1 + 20, kV0 - 20, kV1 + 20, float(1.5 - 0.2 * tol), "shelf");
  EXPECT_EQ(evaluate(s.frame()).other_class, 25);
  // With the whole tolerance allowed, as before: the panel 0.6 of it in front contradicts.
  s.paint(kU0 - 20, kU1 + 20, kV0 - 20, kV1 + 20, float(1.5 - 0.6 * tol), "shelf");
  FootprintEvidenceParams whole;
  whole.other_class_front_share = 1.0;
  EXPECT_EQ(evaluate(s.frame(), nullptr, whole).other_class, 25);
}

TEST(FootprintEvidence, AnotherClassAtAnOccludersEdgeOccludesTheVoxel) {
  // The table top where the cup was, and a person's arm 0.5 m in front reaching to pixel column
  // 73. The leftmost voxel column projects to u = 74, so its 3 x 3 pixels are one third arm
  // (3 pixels in front) and two thirds table (6 at the voxel): the occluder's edge, where mixed
  // pixels and its bleeding mask put another class at the voxel. It occludes those 5 voxels; the
  // other 20 voxels see only the table and are contradicted.
  SyntheticFrame s = wallFrame();
  s.paint(kU0 - 20, kU1 + 20, kV0 - 20, kV1 + 20, 1.505f, "table");
  s.paint(kU0 - 20, 73, kV0 - 20, kV1 + 20, 1.0f, "person");
  std::vector<VoxelEvidence> per_voxel;
  FootprintEvidence e = evaluate(s.frame(), &per_voxel);
  EXPECT_EQ(e.occluded, 5);
  EXPECT_EQ(e.other_class, 20);
  const std::vector<Eigen::Vector3f> voxels = cupVoxels();
  for (size_t i = 0; i < voxels.size(); ++i)
    EXPECT_EQ(per_voxel[i],
              voxels[i].x() < -0.03f ? VoxelEvidence::kOccluded : VoxelEvidence::kOtherClass);
  // Fewer nearer pixels than the share asks (3 of 6 is 0.5), or the rule off: contradicted.
  FootprintEvidenceParams strict;
  strict.other_class_edge_share = 0.6;
  EXPECT_EQ(evaluate(s.frame(), nullptr, strict).other_class, 25);
  FootprintEvidenceParams off;
  off.other_class_edge_share = 0;
  EXPECT_EQ(evaluate(s.frame(), nullptr, off).other_class, 25);
}

TEST(FootprintEvidence, AnotherClassFarAwayIsNoContradiction) {
  // The same table top, but so far that the depth tolerance exceeds other_class_max_tolerance:
  // a shelf's back plank a few centimetres behind an object would be "at the voxel" there too.
  SyntheticFrame s = wallFrame();
  s.paint(kU0 - 20, kU1 + 20, kV0 - 20, kV1 + 20, 1.505f, "table");
  FootprintEvidenceParams far;
  far.other_class_max_tolerance = surfaceTolerance(far, 1.5, kVoxel) - 1e-3;
  FootprintEvidence e = evaluate(s.frame(), nullptr, far);
  EXPECT_EQ(e.other_class, 0);
  EXPECT_EQ(e.contradicted(), 0);
  EXPECT_EQ(e.unlabelled_surface, 25) << "still observed: coverage, not evidence";
  // Seen through stays evidence at any range: nothing at the voxel is nothing at the voxel.
  s.paint(kU0 - 20, kU1 + 20, kV0 - 20, kV1 + 20, 2.5f, "table");
  EXPECT_EQ(evaluate(s.frame(), nullptr, far).seen_through, 25);
  // Just within the limit it is a contradiction again.
  s.paint(kU0 - 20, kU1 + 20, kV0 - 20, kV1 + 20, 1.505f, "table");
  far.other_class_max_tolerance = surfaceTolerance(far, 1.5, kVoxel) + 1e-3;
  EXPECT_EQ(evaluate(s.frame(), nullptr, far).other_class, 25);
}

TEST(FootprintEvidence, UnlabelledSurfaceIsObservedButNoContradiction) {
  // A segmenter miss: the cup's surface is there but got no label.
  SyntheticFrame s = wallFrame();
  s.paint(kU0, kU1, kV0, kV1, 1.5f, "");
  FootprintEvidence e = evaluate(s.frame());
  EXPECT_EQ(e.unlabelled_surface, 25);
  EXPECT_EQ(e.contradicted(), 0);
  EXPECT_EQ(e.observed(), 25);
}

TEST(FootprintEvidence, MaskBleedAtTheBorderStaysSupport) {
  // The cup mask shrunk by one pixel on every side (the table label bled over it).
  SyntheticFrame s = wallFrame();
  s.paint(kU0 - 20, kU1 + 20, kV0 - 20, kV1 + 20, 1.5f, "table");
  s.label(74, 85, 54, 65, "cup");  // voxel projections span 74.2 .. 84.8
  s.label(74, 74, 54, 65, "table");
  s.label(85, 85, 54, 65, "table");
  FootprintEvidence e = evaluate(s.frame());
  EXPECT_EQ(e.support, 25);
  EXPECT_EQ(e.other_class, 0);
}

TEST(FootprintEvidence, ANeighbourOfTheSameClassKnownToDifferIsNoSupport) {
  // A cup where ours stood, but the map associated its segment with instance 9, not ours (7).
  SyntheticFrame s = wallFrame();
  s.paint(kU0, kU1, kV0, kV1, 1.5f, "cup");
  const DecodedFrame f = s.frame();
  const std::vector<uint32_t> segment_instances(f.segments.size(), 9);
  const auto distinct = [](uint32_t a, uint32_t b) { return a != b; };  // cannot-linked
  EvidenceFrame known(f, FootprintEvidenceParams(), &segment_instances, distinct);
  FootprintEvidence e = evaluateFootprint(known, "cup", cupVoxels(), kVoxel, nullptr, 7);
  EXPECT_EQ(e.support, 0);
  EXPECT_EQ(e.contradicted(), 0);  // no evidence either way: associations can be wrong
  EXPECT_EQ(e.other_object, 25);
  EXPECT_EQ(e.observed(), 0) << "another object's surface is no coverage of ours";
  // Our own instance's segment, or a same-class instance not known to differ (a fragment of the
  // same object), still supports it.
  EXPECT_EQ(evaluateFootprint(known, "cup", cupVoxels(), kVoxel, nullptr, 9).support, 25);
  EvidenceFrame unknown(f, FootprintEvidenceParams(), &segment_instances,
                        [](uint32_t, uint32_t) { return false; });
  EXPECT_EQ(evaluateFootprint(unknown, "cup", cupVoxels(), kVoxel, nullptr, 7).support, 25);
}

TEST(FootprintEvidence, SomethingInFrontIsOcclusion) {
  // A person passing between the camera and the cup.
  SyntheticFrame s = wallFrame();
  s.paint(kU0, kU1, kV0, kV1, 1.5f, "cup");
  s.paint(kU0 - 4, kU1 + 4, kV0 - 4, kV1 + 4, 0.8f, "person");
  FootprintEvidence e = evaluate(s.frame());
  EXPECT_EQ(e.occluded, 25);
  EXPECT_EQ(e.observed(), 0);
}

TEST(FootprintEvidence, OutOfViewBehindAndOutOfRangeAreUnobserved) {
  SyntheticFrame s = wallFrame();
  EvidenceFrame ef(s.frame(), FootprintEvidenceParams());
  auto beside = voxelBlock({3.0, 0.0, 1.5}, {3.1, 0.0, 1.5}, kVoxel);  // outside the image
  auto behind = voxelBlock({0.0, 0.0, -1.5}, {0.1, 0.0, -1.5}, kVoxel);
  auto far = voxelBlock({0.0, 0.0, 7.0}, {0.1, 0.0, 7.0}, kVoxel);  // beyond max_range 5 m
  for (const auto* voxels : {&beside, &behind, &far}) {
    FootprintEvidence e = evaluateFootprint(ef, "cup", *voxels, kVoxel);
    EXPECT_EQ(e.unobserved, static_cast<int>(voxels->size()));
    EXPECT_EQ(e.observed(), 0);
  }
}

TEST(FootprintEvidence, InvalidOrLowConfidenceDepthIsUnobserved) {
  SyntheticFrame s = wallFrame();
  s.paint(kU0, kU1, kV0, kV1, 0.0f, "cup");  // no depth where the cup is
  EXPECT_EQ(evaluate(s.frame()).unobserved, 25);

  SyntheticFrame low = wallFrame();
  low.setConfidence(kU0, kU1, kV0, kV1, kConfidenceLow);
  EXPECT_EQ(evaluate(low.frame()).unobserved, 25);
  FootprintEvidenceParams accept_low;
  accept_low.min_confidence = 0;
  EXPECT_EQ(evaluate(low.frame(), nullptr, accept_low).seen_through, 25);
}

TEST(FootprintEvidence, MediumConfidenceDepthIsNoEvidenceByDefault) {
  // The map integrates high-confidence depth only; by default the evidence does too, so an
  // instance is never removed on depth less trusted than what mapped it.
  SyntheticFrame medium = wallFrame();
  medium.setConfidence(kU0, kU1, kV0, kV1, kConfidenceMedium);
  const FootprintEvidenceParams defaults = FootprintEvidenceParams::fromConfig(DetectionConfig{});
  EXPECT_EQ(defaults.min_confidence, kConfidenceHigh);
  EXPECT_EQ(evaluate(medium.frame(), nullptr, defaults).unobserved, 25);
  FootprintEvidenceParams accept_medium = defaults;
  accept_medium.min_confidence = kConfidenceMedium;
  EXPECT_EQ(evaluate(medium.frame(), nullptr, accept_medium).seen_through, 25);
}

TEST(FootprintEvidence, HalfRemovedSplitsIntoSupportAndSeenThrough) {
  // Only the left part of the footprint has the cup's surface (u <= 79); voxel columns at
  // u = 74.2 and 76.8 support, 79.5 (pixel 80) has the cup one pixel away (support within the
  // mask bleed radius), and 82.2, 84.8 see the wall.
  SyntheticFrame s = wallFrame();
  s.paint(kU0, 79, kV0, kV1, 1.5f, "cup");
  std::vector<VoxelEvidence> per_voxel;
  FootprintEvidence e = evaluate(s.frame(), &per_voxel);
  EXPECT_EQ(e.support, 15);
  EXPECT_EQ(e.seen_through, 10);
  auto voxels = cupVoxels();
  for (size_t i = 0; i < voxels.size(); ++i)
    EXPECT_EQ(per_voxel[i],
              voxels[i].x() < 0.01f ? VoxelEvidence::kSupport : VoxelEvidence::kSeenThrough);
}

TEST(FootprintEvidence, TheLayerBelowWithinToleranceIsSeenThrough) {
  // The top book of a stack taken: the camera sees the next one, of the same class, 2.2 cm
  // behind every voxel, well within the 4 cm tolerance at 1.5 m.
  SyntheticFrame s = wallFrame();
  s.paint(kU0, kU1, kV0, kV1, 1.522f, "cup");
  std::vector<VoxelEvidence> per_voxel;
  FootprintEvidence e = evaluate(s.frame(), &per_voxel);
  EXPECT_EQ(e.support, 0);
  EXPECT_EQ(e.seen_through, 25);
  for (VoxelEvidence v : per_voxel) EXPECT_EQ(v, VoxelEvidence::kSeenThrough);
  FootprintEvidenceParams off;
  off.support_behind_shift = 0;
  EXPECT_EQ(evaluate(s.frame(), nullptr, off).support, 25);
  // A noisier sensor configured (sigma 2 mm + 10 mm d^2, 24.5 mm at 1.5 m): 2.2 cm behind is
  // within one sigma of its depth error.
  DetectionConfig noisy;
  noisy.depth_noise_base = 0.002;
  noisy.depth_noise_quadratic = 0.01;
  EXPECT_EQ(evaluate(s.frame(), nullptr, FootprintEvidenceParams::fromConfig(noisy)).support, 25);
  // 1 cm behind is the surface itself, seen with a little registration error.
  s.paint(kU0, kU1, kV0, kV1, 1.51f, "cup");
  EXPECT_EQ(evaluate(s.frame()).support, 25);
}

TEST(FootprintEvidence, AFewVoxelsWithTheirSurfaceBehindStaySupport) {
  // The cup is there; only the pixels around its right voxel column (u = 84.8) read 2.2 cm
  // behind, as mixed pixels along an edge do: 5 of 25 supported voxels, under the share.
  SyntheticFrame s = wallFrame();
  s.paint(kU0, kU1, kV0, kV1, 1.5f, "cup");
  s.paint(84, kU1, kV0, kV1, 1.522f, "cup");
  std::vector<VoxelEvidence> per_voxel;
  EXPECT_EQ(evaluate(s.frame(), &per_voxel).support, 25);
  // Asked for a fifth only, the frame shows that column's layer behind it.
  FootprintEvidenceParams fifth;
  fifth.support_behind_share = 0.15;
  FootprintEvidence e = evaluate(s.frame(), &per_voxel, fifth);
  EXPECT_EQ(e.support, 20);
  EXPECT_EQ(e.seen_through, 5);
  auto voxels = cupVoxels();
  for (size_t i = 0; i < voxels.size(); ++i)
    EXPECT_EQ(per_voxel[i],
              voxels[i].x() > 0.03f ? VoxelEvidence::kSeenThrough : VoxelEvidence::kSupport);
}

TEST(FootprintEvidence, WorksFromAnyPose) {
  // The same scene seen by a camera 1 m to the right, rotated to look back at the cup.
  Eigen::Isometry3d world_T_camera = Eigen::Isometry3d::Identity();
  world_T_camera.translation() = Eigen::Vector3d(1.0, 0, 0);
  double yaw = std::atan2(-1.0, 1.5);  // about y: +z axis towards the cup at (0, 0, 1.5)
  world_T_camera.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix();
  SyntheticFrame s(kW, kH, kFx, world_T_camera, 4.0f);
  EvidenceFrame ef(s.frame(), FootprintEvidenceParams());
  FootprintEvidence e = evaluateFootprint(ef, "cup", cupVoxels(), kVoxel);
  EXPECT_EQ(e.seen_through, 25);  // the wall at 4 m along each ray is behind every voxel
}

TEST(FootprintEvidence, FrustumTestRejectsBoxesOutOfView) {
  SyntheticFrame s = wallFrame();
  EvidenceFrame ef(s.frame(), FootprintEvidenceParams());
  EXPECT_TRUE(ef.boxMayBeInView(
      Eigen::AlignedBox3d(Eigen::Vector3d(-0.05, -0.05, 1.45), Eigen::Vector3d(0.05, 0.05, 1.55))));
  EXPECT_FALSE(ef.boxMayBeInView(
      Eigen::AlignedBox3d(Eigen::Vector3d(-0.1, -0.1, -2), Eigen::Vector3d(0.1, 0.1, -1))));
  EXPECT_FALSE(ef.boxMayBeInView(
      Eigen::AlignedBox3d(Eigen::Vector3d(5, -0.1, 1), Eigen::Vector3d(5.2, 0.1, 1.2))));
  EXPECT_FALSE(ef.boxMayBeInView(
      Eigen::AlignedBox3d(Eigen::Vector3d(-0.1, -0.1, 8), Eigen::Vector3d(0.1, 0.1, 9))));
  // A box around the camera straddles the image plane: possibly in view.
  EXPECT_TRUE(ef.boxMayBeInView(
      Eigen::AlignedBox3d(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(1, 1, 1))));
}

TEST(FootprintEvidence, SphereTestNeverRejectsWhatIsInView) {
  // Random boxes around a camera at a random pose: whenever a point of a box projects into the
  // image within range, neither frustum test may have rejected it; far-off boxes are rejected.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> pos(-6, 6), size(0.01, 0.8), angle(-3.1, 3.1), t(0, 1);
  Eigen::Isometry3d world_T_camera = Eigen::Isometry3d::Identity();
  world_T_camera.translation() = Eigen::Vector3d(0.5, -0.3, 1.2);
  world_T_camera.linear() = (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(-0.4, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  SyntheticFrame s(kW, kH, kFx, world_T_camera, 3.0f);
  const FootprintEvidenceParams params;
  EvidenceFrame ef(s.frame(), params);
  const Eigen::Isometry3d camera_T_world = world_T_camera.inverse();
  int visible = 0, rejected = 0;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d lo(pos(rng), pos(rng), pos(rng));
    const Eigen::AlignedBox3d box(lo, lo + Eigen::Vector3d(size(rng), size(rng), size(rng)));
    bool seen = false;
    for (int k = 0; k < 200 && !seen; ++k) {
      const Eigen::Vector3d q =
          camera_T_world *
          (box.min() +
           (box.max() - box.min()).cwiseProduct(Eigen::Vector3d(t(rng), t(rng), t(rng))));
      const double u = kFx * q.x() / q.z() + (kW - 1) / 2.0,
                   v = kFx * q.y() / q.z() + (kH - 1) / 2.0;
      seen = q.z() >= params.min_range && q.z() <= params.max_range && u >= -0.5 && u <= kW - 0.5 &&
             v >= -0.5 && v <= kH - 0.5;
    }
    const bool sphere = ef.sphereMayBeInView(box.center(), 0.5 * box.diagonal().norm());
    if (seen) {
      ++visible;
      EXPECT_TRUE(sphere) << "box " << box.min().transpose() << " .. " << box.max().transpose();
      EXPECT_TRUE(ef.boxMayBeInView(box));
    }
    rejected += sphere ? 0 : 1;
  }
  EXPECT_GT(visible, 50);
  EXPECT_GT(rejected, 1500) << "the sphere test should reject most boxes around the camera";
}

TEST(FootprintEvidence, ToleranceGrowsWithDepth) {
  FootprintEvidenceParams p;
  double near = surfaceTolerance(p, 1.0, kVoxel);
  double far = surfaceTolerance(p, 3.0, kVoxel);
  EXPECT_NEAR(near, 2.5 * (0.001 + 0.0025) + 0.01 + 0.015, 1e-12);
  EXPECT_GT(far, near + 0.03);
}

TEST(FootprintEvidence, TheConfiguredSensorNoiseSetsTheTolerance) {
  // A surface 6 cm behind the voxels at 1.5 m: beyond the tolerance of the default (LiDAR-like)
  // noise, 4.2 cm, so seen through; within that of a noisier RGB-D camera configured as
  // sigma(d) = 2 mm + 10 mm d^2 (8.6 cm), so support. (A surface the whole footprint sees that
  // far behind would be the layer below: off here, see TheLayerBelowWithinToleranceIsSeenThrough.)
  SyntheticFrame s = wallFrame();
  s.paint(kU0, kU1, kV0, kV1, 1.56f, "cup");
  DetectionConfig config;
  config.support_behind_shift = 0;
  config.support_behind_sigmas = 0;
  FootprintEvidence lidar =
      evaluate(s.frame(), nullptr, FootprintEvidenceParams::fromConfig(config));
  EXPECT_EQ(lidar.seen_through, 25);
  config.depth_noise_base = 0.002;
  config.depth_noise_quadratic = 0.01;
  const FootprintEvidenceParams noisy = FootprintEvidenceParams::fromConfig(config);
  EXPECT_NEAR(surfaceTolerance(noisy, 1.5, kVoxel), 2.5 * (0.002 + 0.01 * 2.25) + 0.01 + 0.015,
              1e-12);
  FootprintEvidence rgbd = evaluate(s.frame(), nullptr, noisy);
  EXPECT_EQ(rgbd.support, 25);
  EXPECT_EQ(rgbd.contradicted(), 0);
}

}  // namespace
}  // namespace changemon
