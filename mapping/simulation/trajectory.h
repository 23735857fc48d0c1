#pragma once
// Handheld scanning trajectories: a person walks around the room at 1.2-1.7 m camera height,
// stops in front of each piece of furniture and sweeps the phone along it, then walks on.
// Passes differ: the reference pass looks at everything; a later pass covers each piece of
// furniture well, barely (one short glimpse from farther away, from one direction) or not at
// all, which is what makes "not seen" different from "seen empty".

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "mapping/simulation/scene.h"

namespace changemon::sim {

enum class Coverage { kWell, kGlimpse, kNone };
const char* coverageName(Coverage c);

struct TrajectoryOptions {
  double min_height_m = 1.2;
  double max_height_m = 1.7;
  double position_jitter_m = 0.012;  // amplitude of the slow hand wobble
  double rotation_jitter_deg = 1.2;  // amplitude of the slow hand rotation wobble
  double shake_m = 0.001;            // per-frame white position noise (sigma)
  double shake_deg = 0.08;           // per-frame white rotation noise (sigma)
  // Shares of furniture a later pass covers well / barely; the rest it does not look at.
  double well_share = 0.5;
  double glimpse_share = 0.3;
};

// Coverage of every view target of the scene in the given pass (pass 0 covers all well).
std::vector<Coverage> planCoverage(const Scene& scene, int session, uint64_t seed,
                                   const TrajectoryOptions& options);

// frames camera-to-world poses (OpenCV camera axes) of one pass; the walking route is spread
// over the frame budget.
std::vector<Eigen::Isometry3d> makeTrajectory(const Scene& scene,
                                              const std::vector<Coverage>& coverage, int frames,
                                              int session, uint64_t seed,
                                              const TrajectoryOptions& options);

// Camera-to-world pose (OpenCV axes: z forward, y down) at `eye` looking at `target`, world z up.
Eigen::Isometry3d lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target);

}  // namespace changemon::sim
