#pragma once
// One object of a simulated scene: a union of primitives with its ground-truth identity and
// the bookkeeping the scene generator and the change generator need.

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "mapping/simulation/primitives.h"

namespace changemon::sim {

struct SimObject {
  int32_t gt_id = 0;
  std::string category;
  int32_t category_id = 0;
  bool is_thing = false;
  bool monitored = false;
  std::vector<Primitive> parts;

  int support = -1;             // index of the SupportSurface it stands on, -1 if none
  bool wedged = false;          // squeezed between neighbours (books in a row, phones side by side)
  int32_t companion_gt_id = 0;  // a laptop's external keyboard, 0 if none

  Eigen::AlignedBox3d aabb() const {
    Eigen::AlignedBox3d box;
    for (const auto& p : parts) box.extend(p.worldAabb());
    return box;
  }
  void transform(const Eigen::Isometry3d& T) {
    for (auto& p : parts) p.transform(T);
  }
};

// A horizontal surface objects can stand on: a desk top, a shelf board, a coffee table.
struct SupportSurface {
  Eigen::Isometry3d world_T_surface = Eigen::Isometry3d::Identity();  // centre of the top, z up
  Eigen::Vector2d half_size = Eigen::Vector2d::Zero();
  double clearance = 1.0;  // free height above it (shelf board spacing)
  int32_t furniture_gt_id = 0;
};

// Something worth looking at, for the trajectory planner: the camera stands in front of it.
struct ViewTarget {
  Eigen::Vector3d look_at = Eigen::Vector3d::Zero();  // centre of the interesting part
  Eigen::Vector2d front = Eigen::Vector2d(1, 0);      // unit xy direction to stand in
  double width = 1.0;                                 // extent to sweep along, metres
  double height = 0.3;                                // extent to look over vertically
  int32_t furniture_gt_id = 0;
};

}  // namespace changemon::sim
