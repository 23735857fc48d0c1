#pragma once
// Aligns each later pass (session) to the map the earlier passes built.
//
// A rig re-scanning a room starts every pass with its own tracking origin; relocalisation
// leaves an error of a centimetre or two and half a degree (the simulator's default), which
// is the width of a book on a shelf. Integrated as is, a later pass labels the neighbour's
// voxels and sees its own objects' surfaces a voxel off, so instances of touching objects
// merge and still-present objects look moved. The aligner estimates one rigid correction per
// (rig, session) with point-to-plane ICP of depth points against the occupied voxels that
// existed when the session started (the reference is the earlier passes, never the session
// itself), and applies it to every frame of the session:
//   world_T_camera := correction * world_T_camera.
// The relocalisation error is one rigid transform for the whole pass, so every solve fits points
// of all the session's frames so far, not of the frame alone: the first frames see a corner of
// the room, and a rotation fitted to a corner is off elsewhere by as much as it corrects there
// (the demo scene, office seed 7, at 1.5 m in front of the camera, mean over the pass: 46 mm
// uncorrected, 4 mm now, tests/bench/registration_bench; 23 mm with the aligner this replaced,
// which solved each of the first 20 frames on its own points and then kept the correction).
// Each of the first `full_frames` frames is followed by a solve; then one solve every
// `every_frames` frames follows the pass around the room (0: the correction stays fixed after
// `full_frames`). The points kept are thinned evenly over the frames (max_session_points), and
// one solve uses at most solve_points of them, a different share each time, so a solve costs
// what aligning one frame did and a long pass costs no more per frame than a short one.
//
// Until a session's correction stops moving it is not settled (settled()): a solve that moves a
// point 2 m in front of the camera by more than `settle_step` leaves `settle_frames` frames
// unsettled (its own and the next), as does every frame before the first applied solve (for at
// most `full_frames` frames: a pass the aligner cannot solve keeps its pose as it is). The detector
// takes no evidence from an unsettled frame: on the heavy-noise scenes the first solves of a pass
// leave it 4-6 cm off for a few frames, and a present object seen through there reads as gone.
//
// Sessions of several rigs can be aligned at once (rigs interleaving on one bus): each keeps its
// own reference and points, so one rig's frames neither rebuild another's reference nor thin its
// points, and each is settled on its own. A rig's new session ends the alignment of its earlier
// one. A session is a later pass only once some pass has ended (a rig's session changed) before
// it started: a second rig starting while the first pass is still under way has no earlier
// passes to align to, only the first frames of a concurrent one (aligned to one frame of the
// room's other end, a pass walked the other way was moved 4 cm).
//
// A correction that is implausibly large (beyond max_translation / max_rotation_deg in total) or
// badly constrained (too few pairs) is not applied. Deterministic: a fixed pixel stride, no
// randomness; a snapshot holds the session's points with the reference, so a restart continues
// exactly as an uninterrupted run.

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
  int max_points = 800;                     // depth points sampled per frame
  int iterations = 4;                       // Gauss-Newton steps per solve
  int full_frames = 20;                     // first frames of a session: a solve after each
  int every_frames = 10;                    // then one solve every this many (0: fixed)
  double max_distance = 0.05;               // m: point pairs farther apart are outliers
  double max_translation = 0.15;            // m: larger total corrections are refused
  double max_rotation_deg = 5.0;            // deg: larger total corrections are refused
  int min_pairs = 150;                      // fewer inlier pairs: no step this frame
  size_t max_reference_points = 150000;     // occupied voxels kept as the reference (strided)
  double min_range = 0.1, max_range = 5.0;  // m: depth used
  int min_confidence = 2;                   // ARKit confidence used (when present)
  size_t max_session_points = 8000;         // the session's points kept for the joint solve
  int solve_points = 800;                   // of them matched again by one solve (its cost)
  double settle_step = 0.005;               // m: a solve moving the view more unsettles (0: off)
  int settle_frames = 3;                    // frames such a solve leaves unsettled
};

// What the aligner knows about one (rig, session): its correction and how many of its frames
// it has seen (so a restart continues the same schedule).
struct SessionCorrection {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  int64_t frames = 0;
  bool converged = false;       // the correction is fixed: no further solves
  bool solved = false;          // a solve's correction has been applied (state version 5)
  int64_t unsettled_until = 0;  // frames up to this count are not settled (version 5)
};

// A depth point of the session being aligned (in the rig's uncorrected world frame) and the
// reference point it was last matched to.
struct SessionPoint {
  static constexpr uint32_t kNoMatch = 0xffffffffu;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  uint32_t match = kNoMatch;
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
  // Whether the frame's session correction has settled (see above), after align() saw the
  // frame. Always true for a session not being aligned: the first pass, or with the aligner off.
  bool settled(const DecodedFrame& frame) const;

  // Everything a restart needs to continue exactly as an uninterrupted run: the corrections and,
  // while a session is still being aligned, the reference it aligns to (the map as it was when
  // the session started; the restored map already holds some of the session's own frames) and
  // the session's points the solves fit.
  struct Aligning {   // a session being aligned
    std::string key;  // "rig/session"
    std::string rig;  // empty in a section from before version 6 (one session at a time)
    std::vector<Eigen::Vector3f> reference_points;  // empty: nothing to align to (a first pass)
    std::vector<SessionPoint> session_points;       // version 4; a version-3 section has none
    int session_stride = 1;
  };
  struct State {
    std::map<std::string, SessionCorrection> sessions;
    std::vector<Aligning> aligning;  // by key; version 6 (before: at most one)
    // Per rig, the key of its session now (version 7; before, each rig's next frame sets it).
    std::map<std::string, std::string> rig_sessions;
  };
  // As a snapshot section (versioned); readState throws std::runtime_error naming what is
  // broken.
  void writeTo(std::ostream& os) const;
  static State readState(std::istream& is);
  void restore(State state);

 private:
  struct Reference;  // kd-tree over the reference voxel centres, normals computed on demand
  // A session being aligned: the map as it was when the session started, and its points so far
  // (rig world frame), thinned to max_session_points: each frame adds every stride-th of its
  // samples, and when full every other point goes and the stride doubles, so early and late
  // frames keep equal weight.
  struct Context {
    std::string rig;
    std::unique_ptr<Reference> reference;  // null: nothing to align to (a first pass)
    std::vector<SessionPoint> points;
    int stride = 1;
  };
  static std::string keyOf(const DecodedFrame& frame);
  Context& startSession(const std::string& key, const std::string& rig, const LabelledOcTree& tree);
  static std::unique_ptr<Reference> makeReference(std::vector<Eigen::Vector3f> points);
  // Adds the frame's depth points to the context's: every stride-th of a pixel grid, from
  // `offset` modulo the stride.
  void remember(const DecodedFrame& frame, size_t offset, Context* ctx) const;
  // Point-to-plane ICP of the context's points against its reference, from *correction; at most
  // solve_points of them (every k-th, from `offset` modulo k) are matched again, the others keep
  // their last match.
  AlignmentStep solve(size_t offset, Context* ctx, Eigen::Isometry3d* correction) const;
  // Whether some pass has ended: a session in sessions_ that is no rig's session now.
  bool passEnded() const;

  SessionAlignerParams params_;
  std::map<std::string, SessionCorrection> sessions_;  // by "rig/session"
  std::map<std::string, Context> aligning_;            // by "rig/session": at most one per rig
  std::map<std::string, std::string> rig_sessions_;    // per rig, the key of its latest frame
};

}  // namespace changemon
