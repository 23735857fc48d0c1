#pragma once
// Depth frames of known noise for the noise estimate's tests: a plane seen by a 160 x 120
// camera (fx 150) at the origin, Z = depth + tilt Y in camera coordinates (a wall leaning back),
// with seeded Gaussian noise sigma = base + quadratic * Z^2 along the depth.

#include <random>
#include <string>

#include "tests/support/synthetic_frame.h"

namespace changemon::test {

inline DecodedFrame noisyPlane(double depth, double base, double quadratic, std::mt19937_64& rng,
                               double tilt = 0.3) {
  constexpr int kW = 160, kH = 120;
  SyntheticFrame s(kW, kH, 150.0, Eigen::Isometry3d::Identity(), 1.0f);
  DecodedFrame f = s.frame();
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) {
      const double y = (v - f.camera.cy) / f.camera.fy;
      const double z = depth / (1.0 - tilt * y);
      f.depth_m[size_t(v) * kW + size_t(u)] =
          static_cast<float>(z + (base + quadratic * z * z) * normal(rng));
    }
  return f;
}

}  // namespace changemon::test
