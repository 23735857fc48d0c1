#pragma once
// Plain accessors of a RawFrame's buffers for the scan writers (no validation beyond sizes: the
// frame decoder is the place that validates frames for mapping).

#include <Eigen/Core>

#include <vector>

#include "mapping/core/frame.h"

namespace changemon {

// Depth in float metres, width*height row-major (0 = invalid for U16 millimetres). Throws
// std::invalid_argument when the byte count or the depth_format does not fit the camera.
std::vector<float> depthMeters(const RawFrame& frame);
// world_T_camera as a 4x4 matrix in OpenCV camera axes, whatever the frame's camera_axes.
Eigen::Matrix4d worldTCameraOpenCv(const RawFrame& frame);
// Stores a pose given in `axes` as the frame's world_T_camera (row-major).
void setWorldTCamera(const Eigen::Matrix4d& pose, CameraAxes axes, RawFrame* frame);

}  // namespace changemon
