#pragma once
// The world-frame box that holds everything a frame can show out to a given depth: the camera
// centre and the four corners of the image (pixel centres span [-0.5, width - 0.5], as
// cameraToPixel rounds them) at depth `far_z` along the optical axis. The part of the view
// frustum nearer than far_z is the convex hull of those five points, so the box holds it.
// Used with BoxGridIndex to find the instances a frame may see without testing all of them.

#include <Eigen/Geometry>

#include "mapping/core/frame.h"

namespace changemon {

// The image size is the intrinsics' (as DecodedFrame::width()). `margin` grows the box on every
// side (slack for positions computed in float). An empty box when the intrinsics are unusable.
Eigen::AlignedBox3d frustumBounds(const CameraIntrinsics& camera,
                                  const Eigen::Isometry3d& world_T_camera, double far_z,
                                  double margin = 0.0);

}  // namespace changemon
