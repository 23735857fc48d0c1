#pragma once
// Hand-built DecodedFrames for the detection tests: a pinhole camera at a chosen pose looking at
// a background plane, with rectangles (in pixels) painted at a depth and with a segment.

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "mapping/core/frame.h"

namespace changemon::test {

class SyntheticFrame {
 public:
  // A width x height camera with focal length fx (= fy) at world_T_camera (OpenCV axes),
  // seeing a background of depth `background_m` labelled `background_category` (stuff).
  SyntheticFrame(int width, int height, double fx, const Eigen::Isometry3d& world_T_camera,
                 float background_m, const std::string& background_category = "wall") {
    f_.camera = CameraIntrinsics{width, height, fx, fx, (width - 1) / 2.0, (height - 1) / 2.0};
    f_.world_T_camera = world_T_camera;
    f_.session_id = "t1";
    f_.rig_id = "rig";
    f_.depth_m.assign(static_cast<size_t>(width) * height, background_m);
    f_.confidence.assign(f_.depth_m.size(), kConfidenceHigh);
    f_.segment_index.assign(f_.depth_m.size(), segment(background_category, false));
  }

  // Index of the frame's segment of `category` (created on first use).
  int16_t segment(const std::string& category, bool is_thing = true) {
    for (size_t i = 0; i < f_.segments.size(); ++i)
      if (f_.segments[i].category == category) return static_cast<int16_t>(i);
    Segment s;
    s.id = static_cast<int32_t>(f_.segments.size()) + 1;
    s.category_id = s.id;
    s.category = category;
    s.is_thing = is_thing;
    f_.segments.push_back(s);
    return static_cast<int16_t>(f_.segments.size() - 1);
  }

  // Paints pixels u0..u1 x v0..v1 (inclusive, clipped) with a depth and a category
  // ("" = unlabelled).
  void paint(int u0, int u1, int v0, int v1, float depth, const std::string& category) {
    int16_t seg = category.empty() ? -1 : segment(category);
    for (int v = std::max(0, v0); v <= std::min(f_.camera.height - 1, v1); ++v)
      for (int u = std::max(0, u0); u <= std::min(f_.camera.width - 1, u1); ++u) {
        size_t q = static_cast<size_t>(v) * f_.camera.width + u;
        f_.depth_m[q] = depth;
        f_.segment_index[q] = seg;
      }
  }
  // Relabels pixels without touching depth.
  void label(int u0, int u1, int v0, int v1, const std::string& category) {
    int16_t seg = category.empty() ? -1 : segment(category);
    for (int v = std::max(0, v0); v <= std::min(f_.camera.height - 1, v1); ++v)
      for (int u = std::max(0, u0); u <= std::min(f_.camera.width - 1, u1); ++u)
        f_.segment_index[static_cast<size_t>(v) * f_.camera.width + u] = seg;
  }
  void setConfidence(int u0, int u1, int v0, int v1, uint8_t level) {
    for (int v = std::max(0, v0); v <= std::min(f_.camera.height - 1, v1); ++v)
      for (int u = std::max(0, u0); u <= std::min(f_.camera.width - 1, u1); ++u)
        f_.confidence[static_cast<size_t>(v) * f_.camera.width + u] = level;
  }

  DecodedFrame& frame() { return f_; }

 private:
  DecodedFrame f_;
};

// Voxel centres of an axis-aligned block [lo, hi] (inclusive) on a grid of `step`.
inline std::vector<Eigen::Vector3f> voxelBlock(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                                               double step) {
  std::vector<Eigen::Vector3f> out;
  for (double x = lo.x(); x <= hi.x() + 1e-9; x += step)
    for (double y = lo.y(); y <= hi.y() + 1e-9; y += step)
      for (double z = lo.z(); z <= hi.z() + 1e-9; z += step)
        out.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
  return out;
}

}  // namespace changemon::test
