#pragma once
// Which space was seen empty, without ray casting on the hot path: a bounded history of
// keyframes, each a downsampled depth image (min and max depth per cell of, e.g., 4x4 pixels)
// with the camera pose, time and session. A world point is "seen empty" by a keyframe when the
// cell it projects to measured a surface clearly behind it (the cell's minimum depth beyond the
// point: min-pooling makes this conservative, every pixel of the cell saw through), "seen
// occupied" when the cell's depth range brackets it, "occluded" when something is clearly in
// front (the cell's maximum depth before it), and unobserved otherwise (outside the image,
// invalid or low-confidence depth, out of range, mixed cell).
//
// Each cell also keeps the class its pixels were labelled with when all of them agree (0 when
// the frame had no labels, or the cell holds unlabelled pixels or two classes), and whether
// that class is stuff (table, shelf, floor ...) or a thing (book, cup ...). A query naming a
// category then splits "seen occupied" by class: a desk top seen where a phone now lies is
// occupied in depth alone, but it was the desk, so that space was empty of the phone (what
// ADDED needs for flat objects, whose volume is within the depth tolerance of the surface they
// lie on). Things are counted apart from stuff (own_thing, other_thing), because a thing of
// another class there may be the segmenter's wrong class for this very object rather than
// another object: the caller decides which views it trusts for that
// (detection/core/prior_views.h).
// A small object the segmenter missed leaves unlabelled pixels, so its cell has no class.
//
// Keyframes are taken when the camera moved or turned enough since the rig's last one, or every
// N of the rig's frames, or when the rig's session changes: each rig on the bus is compared with
// its own last keyframe (two rigs interleaved would otherwise differ in session and pose at
// every frame, and every frame would be a keyframe, crowding out the older sessions' views). When
// full, a keyframe is evicted from the most crowded place-and-direction bucket, from the session
// with most keyframes there, where it leaves the smallest gap in time, so the history keeps its
// spatial spread and older sessions (what ADDED needs: "earlier observations saw this space
// empty").

#include <Eigen/Geometry>
#include <cstdint>
#include <istream>
#include <limits>
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "mapping/core/frame.h"

namespace changemon {

struct ViewHistoryParams {
  int cell_pixels = 4;             // downsampling factor (256x192 -> 64x48)
  size_t capacity = 1500;          // keyframes kept (~12 KB each at 64x48)
  double min_translation = 0.15;   // m since the last keyframe
  double min_rotation_deg = 10.0;  // degrees since the last keyframe
  int max_interval_frames = 60;    // a keyframe at least this often
  double min_valid_share = 0.5;    // share of a cell's pixels that must be valid
  int min_confidence = kConfidenceHigh;
  double min_range = 0.1, max_range = 5.0;  // m
  double bucket_size = 0.5;                 // m, place buckets for eviction
  double min_class_share = 1.0;  // share of a cell's valid pixels that must carry its class
};

struct ViewCounts {
  int empty = 0;        // keyframes that saw through the point
  int occupied = 0;     // keyframes that measured a surface at the point (any class)
  int own_class = 0;    // ... of which the cell's stuff class was the query's category
  int other_class = 0;  // ... of which the cell's stuff class was another one
  int own_thing = 0;    // ... of which the cell's thing class was the query's category
  int other_thing = 0;  // ... of which the cell's thing class was another one
  int occluded = 0;     // keyframes where something was clearly in front of it
  int unobserved = 0;   // keyframes that did not observe it (outside, invalid, mixed)
};

struct ViewQuery {
  int64_t min_utime = std::numeric_limits<int64_t>::min();  // keyframes in [min, max] only
  int64_t max_utime = std::numeric_limits<int64_t>::max();
  std::string only_session;     // non-empty: only keyframes of this session
  std::string exclude_session;  // non-empty: no keyframes of this session
  std::string category;         // non-empty: count own_class / other_class of occupied cells
  // "Clearly" behind / in front: margin(d) = margin + margin_per_m2 * d^2 (depth noise grows
  // with the square of distance).
  double margin = 0.04;
  double margin_per_m2 = 0.0075;
};

struct Keyframe {
  int64_t utime = 0;
  int64_t seq = 0;
  uint16_t session = 0;  // index into the history's session table
  Eigen::Isometry3f camera_T_world = Eigen::Isometry3f::Identity();
  Eigen::Vector3f position = Eigen::Vector3f::Zero();  // camera centre, world
  Eigen::Vector3f forward = Eigen::Vector3f::UnitZ();  // optical axis, world
  float fx = 0, fy = 0, cx = 0, cy = 0;                // of the full-resolution image
  int32_t width = 0, height = 0;                       // cells
  int32_t cell = 4;                                    // pixels per cell edge
  std::vector<uint16_t> min_mm, max_mm;                // per cell, 0 = not observed
  std::vector<uint8_t> class_code;  // per cell: 0 unknown or mixed, else 1 + class table index
};

class ViewHistory {
 public:
  explicit ViewHistory(ViewHistoryParams params = {});

  // Adds the frame as a keyframe if its rig moved/turned enough, changed session, or enough of
  // its frames passed since that rig's last keyframe; returns true if it did.
  bool observe(const DecodedFrame& frame);
  // Always adds the frame (tests, or a forced keyframe at the end of a session).
  void addKeyframe(const DecodedFrame& frame);

  ViewCounts query(const Eigen::Vector3d& world_point, const ViewQuery& q = {}) const;

  size_t size() const { return keyframes_.size(); }
  size_t bytes() const;
  const std::vector<Keyframe>& keyframes() const { return keyframes_; }
  const std::string& sessionName(uint16_t index) const { return sessions_.at(index); }
  // Category name of a cell's class code ("" for 0, unknown).
  const std::string& className(uint8_t code) const;
  const ViewHistoryParams& params() const { return params_; }
  int64_t evictions() const { return evictions_; }

  void writeTo(std::ostream& os) const;
  static ViewHistory readFrom(std::istream& is, ViewHistoryParams params = {});

 private:
  uint16_t sessionIndex(const std::string& name);
  uint8_t classCode(const std::string& category, bool is_thing);  // 0 once the table is full
  int findClassCode(const std::string& category) const;           // -1 if never seen
  void evictOne();
  // Per rig, its last keyframe's pose and session and its frames since: the keyframe decision.
  struct RigLast {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    std::string session;
    int frames_since = 0;
  };
  static void putRigLast(std::ostream& os, const RigLast& last);
  static RigLast getRigLast(std::istream& is);

  ViewHistoryParams params_;
  std::vector<Keyframe> keyframes_;
  std::vector<std::string> sessions_;
  std::vector<std::string> classes_;     // class code k > 0 is classes_[k - 1]; at most 254
  std::vector<uint8_t> class_is_thing_;  // per classes_ entry: 1 for a thing class
  std::map<std::string, RigLast> rigs_;
  // A version 3 history kept one last keyframe for the bus, of a rig it did not name: the first
  // rig without a last keyframe of its own takes it, so a restart across the upgrade keeps a
  // one-rig history's keyframes where they were.
  std::optional<RigLast> unnamed_last_;
  int64_t evictions_ = 0;
};

}  // namespace changemon
