// The depth-noise estimate on frames of known noise: tilted planes at several depths with
// seeded Gaussian noise sigma(d) = 2 mm + 4 mm/m^2 d^2, a step edge, and unusable depth.
#include "mapping/core/depth_noise_estimate.h"

#include <gtest/gtest.h>

#include <random>

#include "tests/support/noisy_plane.h"
#include "tests/support/synthetic_frame.h"

namespace changemon {
namespace {

using test::noisyPlane;
using test::SyntheticFrame;

constexpr int kW = 160, kH = 120;
constexpr double kFx = 150;  // as noisyPlane

TEST(DepthNoiseEstimate, RecoversTheNoiseModelOfPlanesAtSeveralDepths) {
  std::mt19937_64 rng(7);
  DepthNoiseEstimator estimator;
  for (double depth = 0.8; depth <= 3.01; depth += 0.2)
    for (int k = 0; k < 3; ++k) estimator.addFrame(noisyPlane(depth, 0.002, 0.004, rng));
  const DepthNoiseFit fit = estimator.fit();
  ASSERT_TRUE(fit.ok);
  EXPECT_GE(fit.bins_used, 8);
  EXPECT_NEAR(fit.base_m, 0.002, 0.0004);
  EXPECT_NEAR(fit.quadratic, 0.004, 0.0004);
  // Each bin's median is the model at its tiles' mean depth, within the histogram's 4 %
  // buckets and the spread of depths in a bin.
  for (const DepthNoiseBin& b : estimator.bins()) {
    if (b.tiles < 200) continue;
    EXPECT_NEAR(b.sigma_m, 0.002 + 0.004 * b.depth_m * b.depth_m,
                0.1 * (0.002 + 0.004 * b.depth_m * b.depth_m))
        << "bin at " << b.depth_m << " m";
  }
}

TEST(DepthNoiseEstimate, LeavesOutTilesOnAnEdge) {
  // Noise-free: two walls, 1 m and 2 m away, meeting at a column that is no multiple of the
  // tile: the tiles across the step are left out, the others measure no noise at all.
  SyntheticFrame s(kW, kH, kFx, Eigen::Isometry3d::Identity(), 1.0f);
  s.paint(77, kW - 1, 0, kH - 1, 2.0f, "wall");
  DepthNoiseEstimator estimator;
  for (int k = 0; k < 10; ++k) estimator.addFrame(s.frame());
  EXPECT_EQ(estimator.tilesRejected(), 10 * (kH / 5));
  EXPECT_GT(estimator.tilesUsed(), 0);
  const DepthNoiseFit fit = estimator.fit();
  ASSERT_TRUE(fit.ok);
  EXPECT_LT(fit.base_m + fit.quadratic * 4.0, 1e-4);
}

TEST(DepthNoiseEstimate, UsesOnlyTrustedDepthAndNeedsTwoDepths) {
  std::mt19937_64 rng(3);
  DepthNoiseEstimator low_confidence;
  for (double depth : {1.0, 2.0}) {
    DecodedFrame f = noisyPlane(depth, 0.002, 0.004, rng);
    f.confidence.assign(f.confidence.size(), kConfidenceMedium);
    low_confidence.addFrame(f);
  }
  EXPECT_EQ(low_confidence.tilesUsed(), 0);
  EXPECT_FALSE(low_confidence.fit().ok);

  DepthNoiseEstimator one_depth;
  for (int k = 0; k < 5; ++k) one_depth.addFrame(noisyPlane(1.5, 0.002, 0.004, rng, 0.0));
  EXPECT_GT(one_depth.tilesUsed(), 200);
  EXPECT_FALSE(one_depth.fit().ok);  // one bin: base and quadratic cannot be told apart
}

}  // namespace
}  // namespace changemon
