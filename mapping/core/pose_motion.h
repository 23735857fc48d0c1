#pragma once
// How far a camera moved and how much it turned between two poses: the one test behind a rig's
// keyframes (view_history.h), the visibility detector's repeated views (repeatsView) and the
// aligner's bounds on a correction (session_aligner.h).

#include <Eigen/Geometry>
#include <cmath>

namespace changemon {

// The angle of t's rotation, in degrees.
inline double rotationDeg(const Eigen::Isometry3d& t) {
  return Eigen::AngleAxisd(t.linear()).angle() * 180.0 / M_PI;
}

struct PoseMotion {
  double distance = 0;  // m
  double turn_deg = 0;  // degrees
};

inline PoseMotion motionBetween(const Eigen::Isometry3d& from, const Eigen::Isometry3d& to) {
  const Eigen::Isometry3d delta = from.inverse() * to;
  return {delta.translation().norm(), rotationDeg(delta)};
}

}  // namespace changemon
