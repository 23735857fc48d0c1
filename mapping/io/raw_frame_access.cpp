#include "mapping/io/raw_frame_access.h"

#include <cstring>
#include <stdexcept>
#include <string>

namespace changemon {

std::vector<float> depthMeters(const RawFrame& frame) {
  const int64_t w = frame.depth_camera.width, h = frame.depth_camera.height;
  if (w <= 0 || h <= 0) throw std::invalid_argument("depth camera has no pixels");
  const size_t n = static_cast<size_t>(w * h);
  std::vector<float> out(n);
  if (frame.depth_format == static_cast<int8_t>(DepthFormat::kF32Meters)) {
    if (frame.depth.size() != n * 4)
      throw std::invalid_argument("depth has " + std::to_string(frame.depth.size()) +
                                  " bytes, expected " + std::to_string(n * 4));
    std::memcpy(out.data(), frame.depth.data(), n * 4);
  } else if (frame.depth_format == static_cast<int8_t>(DepthFormat::kU16Millimeters)) {
    if (frame.depth.size() != n * 2)
      throw std::invalid_argument("depth has " + std::to_string(frame.depth.size()) +
                                  " bytes, expected " + std::to_string(n * 2));
    for (size_t i = 0; i < n; ++i) {
      const uint16_t mm = static_cast<uint16_t>(frame.depth[2 * i] | (frame.depth[2 * i + 1] << 8));
      out[i] = static_cast<float>(mm * 1e-3);
    }
  } else {
    throw std::invalid_argument("unknown depth_format " + std::to_string(frame.depth_format));
  }
  return out;
}

namespace {
Eigen::Matrix4d axesFlip() { return Eigen::Vector4d(1, -1, -1, 1).asDiagonal(); }
}  // namespace

Eigen::Matrix4d worldTCameraOpenCv(const RawFrame& frame) {
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = frame.world_T_camera[4 * r + c];
  // Same conversion as the decoder: world_T_cv = world_T_arkit * diag(1, -1, -1).
  if (frame.camera_axes == static_cast<int8_t>(CameraAxes::kArkit)) m = m * axesFlip();
  return m;
}

void setWorldTCamera(const Eigen::Matrix4d& pose, CameraAxes axes, RawFrame* frame) {
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) frame->world_T_camera[4 * r + c] = pose(r, c);
  frame->camera_axes = static_cast<int8_t>(axes);
}

}  // namespace changemon
