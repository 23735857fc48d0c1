#pragma once
// Ground truth of a simulated scene pair (ground_truth.json), written by the simulator and read
// by `changemon eval` and outside tools. The JSON field names are the member names below;
// the format is documented in the README.

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace changemon {

struct GroundTruthSession {
  std::string session_id;   // e.g. "t0", "t1"
  int64_t first_utime = 0;  // sensor time of the pass's first frame, microseconds
  int64_t frame_period_us = 0;
  int32_t frame_count = 0;
};

struct GroundTruthObject {
  int32_t gt_id = 0;
  std::string category;
  bool monitored = false;  // one of the monitored categories
  bool is_thing = true;
  Eigen::Vector3d bbox_min = Eigen::Vector3d::Zero();  // world, metres
  Eigen::Vector3d bbox_max = Eigen::Vector3d::Zero();
  std::vector<std::string> present_in;  // sessions in which the object is in the scene
  // "no_change", "removed", "added" or "moved". With more than two sessions the evaluation
  // derives each pass pair's truth from present_in; "moved" says the object is at bbox before
  // the session moved_in and at moved_to from moved_in on.
  std::string change;
  // For "moved": the box at the new place (the move is a removal here plus an addition there).
  std::optional<Eigen::Vector3d> moved_to_min, moved_to_max;
  // For "moved": the first session in which the object is at moved_to. Empty means the second
  // session of present_in (the only choice with two sessions). Written only when set.
  std::string moved_in;
  // Per session: share of the object's surface (for an absent object: of its former volume's
  // visible surface) that the pass's frames observed. For a moved object these per-session
  // measures describe the old place (bbox_min/max): in the pass after the move, how well its
  // former volume was seen, which is what scoring the removal needs.
  std::map<std::string, double> visible_fraction;
  // Per session: sensor time and frame index (within the pass) of the first frame that observed
  // the object (or its former volume); absent if no frame did.
  std::map<std::string, int64_t> first_observed_utime;
  std::map<std::string, int32_t> first_observed_frame;
  // For "moved": the same three measures of the new place (moved_to), which scoring the addition
  // needs: a pass can see where the object was and never look where it went, or the reverse.
  // Before moved_in they describe the line of sight to the place it will be in. Empty in files
  // written before they existed (the evaluation then falls back to the old place's measures).
  std::map<std::string, double> moved_to_visible_fraction;
  std::map<std::string, int64_t> moved_to_first_observed_utime;
  std::map<std::string, int32_t> moved_to_first_observed_frame;
};

struct GroundTruth {
  std::string scene;   // scene name, e.g. "office-seed7"
  std::string preset;  // generator preset
  uint64_t seed = 0;
  std::vector<GroundTruthSession> sessions;  // in order; sessions[0] is the reference pass
  std::vector<GroundTruthObject> objects;
};

std::string groundTruthToJson(const GroundTruth& gt);      // pretty-printed JSON
GroundTruth groundTruthFromJson(const std::string& text);  // throws std::runtime_error
GroundTruth loadGroundTruth(const std::string& path);      // throws, naming the file
void saveGroundTruth(const GroundTruth& gt, const std::string& path);

}  // namespace changemon
