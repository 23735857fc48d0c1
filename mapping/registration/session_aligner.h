#pragma once
// Aligns each later pass (session) to the map the earlier passes built.
//
// A rig re-scanning a room starts every pass with its own tracking origin; relocalisation
// leaves an error of a centimetre or two and half a degree (the simulator's default), which
// is the width of a book on a shelf. Integrated as is, a later pass labels the neighbour's
// voxels and sees its own objects' surfaces a voxel off, so instances of touching objects
// merge and still-present objects look moved. The aligner estimates one rigid correction per
// (rig, session) with point-to-plane ICP of the frame's depth points against the occupied
// voxels that existed when the session started (the reference is the earlier passes, never the
// session itself), and applies it to every frame of the session:
//   world_T_camera := correction * world_T_camera.
// The first `full_frames` frames of a session are each aligned (the correction converges);
// after that, optionally, one refinement every `every_frames` frames follows slow drift at a
// bounded cost (off by default: a correction fixed once converged is what a restart restores
// exactly, so replays after a crash give the same events).
// A step that is implausibly large (beyond max_translation / max_rotation_deg in total) or
// badly constrained (too few pairs) is not applied. Deterministic: a fixed pixel stride, no
// randomness.

#include <Eigen/Geometry>
#include <cstdint>
#include <istream>
#include <map>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "mapping/core/frame.h"
#include "mapping/octree/labelled_octree.h"

namespace changemon {

struct SessionAlignerParams {
  bool enabled = true;
  int max_points = 800;                     // depth points per frame used by ICP
  int iterations = 4;                       // Gauss-Newton steps per aligned frame
  int full_frames = 20;                     // first frames of a session aligned one by one
  int every_frames = 30;                    // then one refinement every this many frames
  double max_distance = 0.05;               // m: point pairs farther apart are outliers
  double max_translation = 0.15;            // m: larger total corrections are refused
  double max_rotation_deg = 5.0;            // deg: larger total corrections are refused
  int min_pairs = 150;                      // fewer inlier pairs: no step this frame
  size_t max_reference_points = 150000;     // occupied voxels kept as the reference (strided)
  double min_range = 0.1, max_range = 5.0;  // m: depth used
  int min_confidence = 2;                   // ARKit confidence used (when present)
};

// What the aligner knows about one (rig, session): its correction and how many of its frames
// it has seen (so a restart continues the same schedule).
struct SessionCorrection {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  int64_t frames = 0;
  bool converged = false;  // no further full-frame alignment needed
};

struct AlignmentStep {
  bool aligned = false;  // ICP ran on this frame
  int pairs = 0;         // inlier pairs of the last iteration
  double rms = 0;        // m: point-to-plane RMS of the last iteration
};

class SessionAligner {
 public:
  explicit SessionAligner(SessionAlignerParams params);
  ~SessionAligner();
  SessionAligner(SessionAligner&&) noexcept;
  SessionAligner& operator=(SessionAligner&&) noexcept;

  // Corrects frame->world_T_camera in place (see above); `tree` is the map before this frame.
  AlignmentStep align(DecodedFrame* frame, const LabelledOcTree& tree);

  // The correction of a (rig, session), identity if unknown.
  Eigen::Isometry3d correction(const std::string& rig_id, const std::string& session_id) const;
  const std::map<std::string, SessionCorrection>& corrections() const { return sessions_; }

  // Everything a restart needs to continue exactly as an uninterrupted run: the corrections and,
  // while a session is still being aligned, the reference it aligns to (the map as it was when
  // the session started; the restored map already holds some of the session's own frames).
  struct State {
    std::map<std::string, SessionCorrection> sessions;
    std::string reference_key;  // empty: no session being aligned
    std::vector<Eigen::Vector3f> reference_points;
  };
  // As a snapshot section (versioned); readState throws std::runtime_error naming what is
  // broken.
  void writeTo(std::ostream& os) const;
  static State readState(std::istream& is);
  void restore(State state);

 private:
  struct Reference;  // kd-tree over the reference voxel centres, normals computed on demand
  static std::string keyOf(const DecodedFrame& frame);
  void startSession(const std::string& key, const LabelledOcTree& tree);
  void setReference(std::vector<Eigen::Vector3f> points);
  AlignmentStep refine(const DecodedFrame& frame, Eigen::Isometry3d* correction);

  SessionAlignerParams params_;
  std::map<std::string, SessionCorrection> sessions_;  // by "rig/session"
  std::string current_;                                // key the reference belongs to
  std::unique_ptr<Reference> reference_;
  std::vector<Eigen::Vector3d> source_;  // scratch: the frame's points, camera frame
};

}  // namespace changemon
