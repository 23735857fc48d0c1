#pragma once
// What the detectors need to know about one confirmed instance of the map, in plain form: the
// glue that owns the instance registry (changemon compare, the daemon) fills it, so detection
// depends on no registry internals and tests can build instances by hand.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

namespace changemon {

struct MonitoredInstance {
  int64_t id = 0;
  std::string category;
  Eigen::AlignedBox3d bbox;             // world, metres
  std::vector<Eigen::Vector3f> voxels;  // world centres of its footprint voxels
  // Sampled points of its surface (its reservoir) that lie in voxels it owns: where the object
  // really is inside those voxels. A book 2.5 cm thick shares most 2 cm voxels with the books
  // beside it; its own points sit on its spine, so the visibility detector checks these rather
  // than voxel centres when there are enough (empty: the glue had none).
  std::vector<Eigen::Vector3f> surface_points;
  double voxel_size = 0.02;  // m
  int64_t first_seen_utime = 0;
  int64_t last_seen_utime = 0;
  std::string first_session;
};

// The state an instance shows in the instance list (instance_t's PRESENT / REMOVED /
// UNVERIFIED; TENTATIVE instances are not monitored and never reach a detector).
enum class MonitoredState : int8_t { kPresent = 1, kRemoved = 2, kUnverified = 3 };

// "present", "removed", "unverified" (the JSON form of instance_t.state).
inline const char* monitoredStateName(MonitoredState s) {
  switch (s) {
    case MonitoredState::kPresent:
      return "present";
    case MonitoredState::kRemoved:
      return "removed";
    case MonitoredState::kUnverified:
      return "unverified";
  }
  return "unverified";
}

}  // namespace changemon
