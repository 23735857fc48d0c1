#pragma once
// The scene-pair simulator: a room preset, its passes with the changes between them, a
// handheld phone trajectory per pass, the depth sensor and the panoptic segmenter, and the
// ground truth of what changed and what each pass observed. Structured like voxblox's
// SimulationWorld (objects + ray casting from viewpoints), but for indoor clutter.
//
// Frames are streamed to a callback in pass order, so memory stays bounded; all randomness is
// seeded from (seed, purpose, pass, frame), so the output is byte-identical for a seed.

#include <functional>
#include <string>
#include <vector>

#include "mapping/core/frame.h"
#include "mapping/simulation/depth_sensor.h"
#include "mapping/simulation/ground_truth.h"
#include "mapping/simulation/scene.h"
#include "mapping/simulation/segmenter_model.h"
#include "mapping/simulation/session_changes.h"
#include "mapping/simulation/trajectory.h"
#include "mapping/simulation/visibility.h"

namespace changemon::sim {

struct SimOptions {
  std::string preset = "office";
  uint64_t seed = 1;
  std::string scene_name;  // default "<preset>-seed<seed>"
  int frames_per_session = 300;
  int sessions = 2;  // the reference pass t0 and later passes t1, t2, ...
  int fps = 30;      // 30 or 60
  CameraIntrinsics camera = defaultDepthCamera();
  DepthNoise depth;
  SegmenterNoise segmenter;
  ChangeOptions changes;
  TrajectoryOptions trajectory;
  VisibilityOptions visibility;
  std::string rig_id = "sim";
  int64_t epoch_utime = 1700000000000000;  // first frame of t0, microseconds
  int64_t session_gap_us = 3600000000;     // passes start an hour apart

  // "clean" (no sensor or segmenter noise, no registration error), "default" or "heavy"
  // (every rate about doubled). Throws std::invalid_argument for another name.
  void setNoiseLevel(const std::string& level);
  // Throws std::invalid_argument naming the field that is out of range.
  void validate() const;
};

std::string sessionName(int session);  // "t0", "t1", ...

// What the simulator knows about a frame beyond what the sensor reports.
struct FrameTruth {
  int session = 0;
  int frame = 0;                                                     // index within the pass
  Eigen::Isometry3d world_T_camera = Eigen::Isometry3d::Identity();  // true pose, OpenCV axes
  const Scene* scene = nullptr;
  const RenderedDepth* render = nullptr;
  SegmentationStats segmentation;
};

using FrameSink = std::function<void(const RawFrame& frame, const FrameTruth& truth)>;

class Simulator {
 public:
  explicit Simulator(SimOptions options);  // builds the scenes of all passes (cheap)

  const SimOptions& options() const { return options_; }
  const std::vector<Scene>& scenes() const { return scenes_; }  // one per pass
  // changes()[s] is what happened between pass s-1 and s (changes()[0] is empty).
  const std::vector<SessionChangeSet>& changes() const { return changes_; }
  const std::vector<std::vector<Coverage>>& coverage() const { return coverage_; }

  // Renders every pass, calling sink for each frame in order, and returns the ground truth.
  GroundTruth run(const FrameSink& sink) const;

  // The ground truth without rendering frames: visibility fields stay empty.
  GroundTruth groundTruthWithoutVisibility() const;

 private:
  int64_t framePeriodUs() const;
  SimOptions options_;
  std::vector<Scene> scenes_;
  std::vector<SessionChangeSet> changes_;
  std::vector<std::vector<Coverage>> coverage_;
};

}  // namespace changemon::sim
