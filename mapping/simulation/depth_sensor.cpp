#include "mapping/simulation/depth_sensor.h"

#include <algorithm>
#include <cmath>

#include "mapping/simulation/sim_random.h"

namespace changemon::sim {

DepthNoise DepthNoise::clean() {
  DepthNoise n;
  n.sigma_base_m = 0;
  n.sigma_quadratic = 0;
  n.mixed_pixel_rate = 0;
  n.invalid_rate = 0;
  n.max_range_m = 1e9;
  n.confidence_model = false;
  n.medium_rate = 0;
  return n;
}

CameraIntrinsics defaultDepthCamera() {
  CameraIntrinsics k;
  k.width = 256;
  k.height = 192;
  k.fx = 212.0;
  k.fy = 212.0;
  k.cx = 127.5;
  k.cy = 95.5;
  return k;
}

void renderDepth(const Scene& scene, const CameraIntrinsics& k,
                 const Eigen::Isometry3d& world_T_camera, const DepthNoise& noise,
                 std::mt19937_64& rng, RenderedDepth* out) {
  const int w = k.width, h = k.height, n = w * h;
  out->true_depth.assign(n, 0.0f);
  out->hit_object.assign(n, -1);
  out->depth.assign(n, 0.0f);
  out->confidence.assign(n, kConfidenceHigh);
  std::vector<float> cos_incidence(n, 1.0f);
  const Eigen::Matrix3d R = world_T_camera.linear();
  const Eigen::Vector3d o = world_T_camera.translation();
  int hint = -1;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      // Unnormalised direction with camera z = 1: the ray parameter is the z depth.
      const Eigen::Vector3d d_cam((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      const Eigen::Vector3d d = R * d_cam;
      RayHit hit;
      const int i = v * w + u;
      // The neighbouring ray's primitive bounds the search early (rays are coherent).
      if (!scene.castRay(o, d, 1e-6, &hit, hint)) continue;
      hint = hit.primitive;
      out->true_depth[i] = static_cast<float>(hit.t);
      out->hit_object[i] = hit.object;
      cos_incidence[i] = static_cast<float>(std::abs(hit.normal.dot(d)) / d.norm());
    }

  // Sensor errors. One pass in raster order with the frame's own random stream.
  const auto& td = out->true_depth;
  GaussianPairs normal;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const int i = v * w + u;
      const double z = td[i];
      if (z <= 0) continue;
      // Depth edge: a 4-neighbour jumps. The far side of the edge is where flying pixels occur.
      double other = 0;
      bool edge = false;
      const int nb[4][2] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}};
      for (const auto& o2 : nb) {
        const int uu = u + o2[0], vv = v + o2[1];
        if (uu < 0 || vv < 0 || uu >= w || vv >= h) continue;
        const double zn = td[vv * w + uu];
        if (zn <= 0) continue;
        if (std::abs(zn - z) > std::max(noise.edge_jump_m, noise.edge_jump_rel * z)) {
          edge = true;
          if (other == 0 || std::abs(zn - z) > std::abs(other - z)) other = zn;
        }
      }
      double d = z;
      if (edge && noise.mixed_pixel_rate > 0 && bernoulli(rng, noise.mixed_pixel_rate))
        d = z + uniform(rng, 0.15, 0.85) * (other - z);
      const double sigma = noise.sigma_base_m + noise.sigma_quadratic * d * d;
      if (sigma > 0) d += sigma * normal.next(rng);
      const bool invalid =
          d > noise.max_range_m || (noise.invalid_rate > 0 && bernoulli(rng, noise.invalid_rate));
      out->depth[i] = invalid ? 0.0f : static_cast<float>(d);
      uint8_t c = kConfidenceHigh;
      if (noise.confidence_model) {
        if (edge || d > noise.low_confidence_range_m) {
          c = kConfidenceLow;
        } else if (d > noise.medium_confidence_range_m || cos_incidence[i] < noise.grazing_cos ||
                   (noise.medium_rate > 0 && bernoulli(rng, noise.medium_rate))) {
          c = kConfidenceMedium;
        }
      }
      out->confidence[i] = invalid ? static_cast<uint8_t>(kConfidenceLow) : c;
    }
}

}  // namespace changemon::sim
