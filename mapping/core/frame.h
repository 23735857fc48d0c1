#pragma once
// The frame as it arrives (RawFrame, a plain mirror of changemon::rgbd_frame_t without LCM)
// and as the mapping code uses it once validated (DecodedFrame, see frame_decoder.h).

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace changemon {

enum class CameraAxes : int8_t {
  kOpenCv = 0,  // x right, y down, z forward
  kArkit = 1,   // x right, y up, looking down -z
};

enum class DepthFormat : int8_t {
  kF32Meters = 0,       // float32 metres
  kU16Millimeters = 1,  // uint16 millimetres, 0 = invalid
};

// ARKit's confidence levels, also used for sources without a confidence map (all kHigh).
enum ConfidenceLevel : uint8_t { kConfidenceLow = 0, kConfidenceMedium = 1, kConfidenceHigh = 2 };

struct CameraIntrinsics {
  int32_t width = 0;
  int32_t height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
};

struct Segment {
  int32_t id = 0;  // value in the label image
  int32_t category_id = 0;
  std::string category;
  bool is_thing = false;
  float score = 1.0f;  // 1 when unknown
};

// Unvalidated frame, field for field what rgbd_frame_t carries. Byte buffers are little-endian.
struct RawFrame {
  int64_t utime = 0;  // capture time, microseconds
  std::string rig_id;
  std::string session_id;
  int64_t seq = 0;
  CameraIntrinsics depth_camera;
  std::array<double, 16> world_T_camera{};  // row-major 4x4 camera-to-world, metres
  int8_t camera_axes = static_cast<int8_t>(CameraAxes::kOpenCv);
  int8_t depth_format = static_cast<int8_t>(DepthFormat::kF32Meters);
  std::vector<uint8_t> depth;
  std::vector<uint8_t> confidence;  // empty, or one byte per depth pixel
  int32_t label_width = 0;
  int32_t label_height = 0;
  std::vector<uint8_t> labels;  // int32 segment id per pixel, 0 = unlabelled; may be empty
  std::vector<Segment> segments;
  std::string color_format;  // "", "jpeg" or "png"
  std::vector<uint8_t> color;
};

// A validated frame in the one convention the mapping code uses: OpenCV camera axes,
// depth in metres (0 = invalid), labels resampled to the depth grid.
struct DecodedFrame {
  int64_t utime = 0;
  std::string rig_id;
  std::string session_id;
  int64_t seq = 0;
  CameraIntrinsics camera;
  Eigen::Isometry3d world_T_camera = Eigen::Isometry3d::Identity();  // OpenCV camera axes
  std::vector<float> depth_m;       // width*height, row-major; 0 where invalid
  std::vector<uint8_t> confidence;  // width*height, ConfidenceLevel; kHigh when the frame had none
  std::vector<int16_t> segment_index;  // width*height: index into segments, -1 unlabelled
  std::vector<Segment> segments;
  int64_t invalid_depth_pixels = 0;  // NaN, inf, negative or zero depth
  int64_t unknown_label_pixels = 0;  // label ids not in the segment table (counted as unlabelled)

  int width() const { return camera.width; }
  int height() const { return camera.height; }
};

}  // namespace changemon
