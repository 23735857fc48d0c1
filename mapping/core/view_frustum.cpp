#include "mapping/core/view_frustum.h"

#include <cmath>

namespace changemon {

Eigen::AlignedBox3d frustumBounds(const CameraIntrinsics& camera,
                                  const Eigen::Isometry3d& world_T_camera, double far_z,
                                  double margin) {
  Eigen::AlignedBox3d box;
  if (!(camera.fx > 0) || !(camera.fy > 0) || camera.width <= 0 || camera.height <= 0 ||
      !(far_z > 0) || !std::isfinite(far_z))
    return box;
  box.extend(world_T_camera.translation());
  for (const double u : {-0.5, camera.width - 0.5})
    for (const double v : {-0.5, camera.height - 0.5}) {
      const Eigen::Vector3d ray((u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, 1.0);
      box.extend(world_T_camera * (far_z * ray));
    }
  box.min() -= Eigen::Vector3d::Constant(margin);
  box.max() += Eigen::Vector3d::Constant(margin);
  return box;
}

}  // namespace changemon
