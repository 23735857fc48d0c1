#pragma once
// The phone's depth sensor (ARKit LiDAR-like): renders a depth image by ray casting and adds
// the sensor's errors. Depth noise grows with distance (sigma = base + quadratic * d^2), depth
// edges produce mixed ("flying") pixels, some pixels are randomly invalid, and the confidence
// map is low at depth edges and far away, medium at grazing angles and here and there.

#include <cstdint>
#include <random>
#include <vector>

#include "mapping/core/frame.h"
#include "mapping/simulation/scene.h"

namespace changemon::sim {

struct DepthNoise {
  double sigma_base_m = 0.001;          // sigma = sigma_base_m + sigma_quadratic * d^2 (d in m)
  double sigma_quadratic = 0.0025;      // metres per square metre
  double edge_jump_m = 0.05;            // a neighbour this much nearer/farther makes a depth edge
  double edge_jump_rel = 0.03;          // ... or this share of the depth
  double mixed_pixel_rate = 0.5;        // share of edge pixels blended between both surfaces
  double invalid_rate = 0.004;          // random invalid (0) pixels
  double max_range_m = 6.0;             // no return beyond (invalid)
  bool confidence_model = true;         // false: every valid pixel has high confidence
  double low_confidence_range_m = 4.0;  // low beyond
  double medium_confidence_range_m = 3.0;  // medium beyond
  double grazing_cos = 0.25;               // medium when |cos(incidence)| is below
  double medium_rate = 0.03;               // random medium pixels

  static DepthNoise clean();  // exact depth, every pixel valid and high confidence
};

// ARKit's depth camera: 256x192, fx ~ 212 (about 62 degrees horizontal field of view).
CameraIntrinsics defaultDepthCamera();

// One rendered frame: the exact geometry and what the sensor reports.
struct RenderedDepth {
  std::vector<float> true_depth;    // exact z depth, 0 where the ray left the room (never)
  std::vector<int32_t> hit_object;  // index into Scene::objects, -1 for none
  std::vector<float> depth;         // sensor output, metres, 0 = invalid
  std::vector<uint8_t> confidence;  // ConfidenceLevel per pixel
};

// Ray casts the scene from world_T_camera (OpenCV axes) and applies the noise model with the
// given random stream.
void renderDepth(const Scene& scene, const CameraIntrinsics& k,
                 const Eigen::Isometry3d& world_T_camera, const DepthNoise& noise,
                 std::mt19937_64& rng, RenderedDepth* out);

}  // namespace changemon::sim
