#pragma once
// The default detector (`detector: visibility`): re-checks every confirmed instance whose box is
// in a frame's view against that frame (footprint_evidence.h), accumulates the evidence
// (instance_evidence_state.h) and decides, as soon as the evidence is confident:
//  - REMOVED: P(absent) >= removed_confidence, coverage >= min_coverage, >= min_evidence_frames
//    (each pass starts a present instance's P(absent) at no less than 1/2: the last pass saw it
//    then, not now); only for an instance this detector has seen supported at least once, so an
//    instance that was mapped from a few frames and never looked at again is never removed; after k
//    RETURNED events of the instance, the absent evidence must span 2^k times min_evidence_frames
//    (up to 16 times), so an instance that one viewpoint sees through and the next supports (one
//    that spans two books) cannot flip on every revisit; also for a tentative instance that the
//    pass before showed in a few frames (watchTentative), on stricter evidence: the REMOVED
//    confirms it, announcing its id;
//  - RETURNED: a removed instance supported again;
//  - ADDED: a newly confirmed instance whose footprint earlier views (PriorViews, before its
//    first_seen) saw empty: seen through or another class there, hardly ever its own class; at
//    least added_min_empty_fraction of the footprint, or, where earlier views observed only part
//    of it (at least a quarter), three quarters of that part. A surface they saw where an object
//    of another class stood that this detector has since decided REMOVED counts as empty (a phone
//    laid where a bottle stood); such a REMOVED checks the new instances around it again.
// A footprint position that the earlier passes saw gone in at least earlier_gone_share of their
// frames (and earlier_gone_min_frames) counts as unobserved when this pass sees it gone: it was
// like that before (mask bleed onto a shelf the instance took in), so it shows no change; the
// counts (ray_change_memory.h) are forgotten when the instance is seen back after a REMOVED.
// The positions checked per instance ("footprint" below): its surface points inside voxels it
// owns (MonitoredInstance::surface_points) once it has a few, else its voxel centres; at most
// max_footprint_voxels of them. Cost per frame: a grid of the tracked boxes
// (mapping/core/box_grid_index.h) hands out the instances whose box meets the bounds of the
// view out to evidence_max_range; each gets a frustum test, and those in view bounded
// per-position work. Instances elsewhere in the map cost nothing, so the cost grows with the
// instances around the view, not with the map.
// Each event's box is the box of the central 90 % of the instance's voxel centres on each axis
// (inside the map's box of the instance), so a few stray voxels far off do not move it off the
// object. A REMOVED's box is that of the footprint positions its absent episode saw through or
// saw as another class (inside the former box): an instance that also took in a strip of a
// neighbour that stays is reported where it was seen gone, not over both.

#include <cstdint>
#include <functional>
#include <istream>
#include <map>
#include <optional>
#include <ostream>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "detection/core/change_event.h"
#include "detection/core/monitored_instance.h"
#include "detection/core/prior_views.h"
#include "detection/decision/instance_evidence_state.h"
#include "detection/decision/ray_change_memory.h"
#include "detection/detection_config.h"
#include "detection/evidence/footprint_evidence.h"
#include "mapping/core/box_grid_index.h"
#include "mapping/core/frame.h"

namespace changemon {

// One row of the instance list as the detector sees it.
struct InstanceDecisionStatus {
  int64_t id = 0;
  std::string category;
  MonitoredState state = MonitoredState::kUnverified;
  double confidence = 0;  // P(absent) for present/unverified, the same for removed
  double coverage = 0;    // share of the footprint observed since last supported
  int32_t evidence_frames = 0;
  int32_t supported_frames = 0;  // frames this detector saw it supported, ever
  int64_t last_seen_utime = 0;
  bool added = false;  // reported ADDED
};

// What the detector made of one instance in one frame it was in view of: for diagnosis tools
// and tests (the detector's decisions do not depend on anyone listening).
struct InstanceFrameTrace {
  int64_t utime = 0;
  int64_t id = 0;
  FootprintEvidence evidence;
  FrameVerdict verdict = FrameVerdict::kNoEvidence;
  double log_odds = 0;
  double coverage = 0;           // of the absent episode, after this frame
  int32_t absent_frames = 0;     // frames in the absent episode, after this frame
  int32_t supported_frames = 0;  // ever
  MonitoredState decided = MonitoredState::kPresent;  // after this frame
  // The positions checked and what the frame said of each (same order); valid during the call.
  const std::vector<Eigen::Vector3f>* positions = nullptr;
  const std::vector<VoxelEvidence>* per_voxel = nullptr;
};

// One check of a new instance against the prior views (ADDED).
struct AddedCheckTrace {
  int64_t utime = 0;
  int64_t id = 0;
  int32_t footprint = 0;   // positions asked about
  int32_t observed = 0;    // of those, seen by some earlier view
  int32_t seen_empty = 0;  // seen empty (through, or another class) by most views that saw it
  int32_t seen_own = 0;    // seen as the instance's own class by most views that saw it
  int32_t seen_gone = 0;   // of seen_empty: occupied then by an object of another class, removed
  bool added = false;
};

// A part of a present instance that this pass saw gone along the rays an earlier pass saw it
// present on (RayChangeMemory): the detection loop splits it off in the map and hands it back
// (VisibilityDetector::splitOff), which reports it removed.
struct GonePart {
  int64_t instance_id = 0;
  std::vector<Eigen::Vector3f> gone;  // its evidence positions seen gone
  std::vector<Eigen::Vector3f> kept;  // the instance's positions this pass saw present
};

struct DetectorTrace {
  std::function<void(const InstanceFrameTrace&)> on_frame;
  std::function<void(const AddedCheckTrace&)> on_added_check;
};

class VisibilityDetector {
 public:
  explicit VisibilityDetector(const DetectionConfig& config,
                              const PriorViews* prior_views = nullptr);

  // A confirmed instance, new or changed (grown, merged). A new one is a candidate for ADDED;
  // a known one adopts the new footprint only while it is seen present (a removed or contested
  // instance keeps the footprint it had, so the map relabelling its old voxels cannot hide the
  // evidence).
  void upsertInstance(const MonitoredInstance& instance);
  // The map confirmed the instance when the pass that showed it ended (LabelledMap::
  // takeConfirmedAtPassEnd): this detector did not track it while it was in view, so it never
  // saw it supported, and without support nothing is removed. The frames the map found it in
  // stand for that support, so a later pass that sees it gone can report it. Only for a tracked
  // instance this detector has no support for yet.
  void creditMapSupport(int64_t id);
  // A tentative instance of the pass that just ended (DetectionLoop, config
  // watch_tentative_min_frames): tracked for REMOVED only, with the map's frames standing for
  // support as in creditMapSupport. Its REMOVED also needs the evidence watchedRemovalAllows
  // asks for; it is never a candidate for ADDED, and no part of it is split off. Nothing when
  // the instance is tracked already.
  void watchTentative(const MonitoredInstance& instance);
  // Whether `id` is watched so (not yet confirmed by the map, nor reported REMOVED).
  bool watchesTentative(int64_t id) const;
  // The map confirmed `id`: if it was watched, it is decided from now on as any confirmed one,
  // on the evidence gathered so far (nothing otherwise).
  void confirmWatched(int64_t id);
  // The instance is gone from the map (merged into another): forget it.
  void eraseInstance(int64_t id);

  // `frame` starts a new pass when its session is not the last one of its rig (passes are per
  // rig, as the map's: a frame of another rig on the bus ends no pass). What waited for the end
  // of the pass before is then decided on that pass's evidence and stamped with its last frame
  // (passEndFrame()): the parts of its visits (goneParts()) and the ADDED checks due (the
  // instances the map confirmed as it ended). Returns the ADDED events; nothing for a frame of
  // a pass going on. The new pass's evidence starts with startPass(), once the caller has split
  // the parts off (splitOff reads their evidence from the ended pass's rays). processFrame runs
  // both first, so a caller needs them only to hear of a pass end before a frame it does not
  // process (DetectionLoop, for the frames of a pass whose registration still settles).
  std::vector<ChangeEvent> endPassOf(const DecodedFrame& frame);
  // After endPassOf ended a pass: what that pass saw becomes the earlier passes' (each
  // instance's evidence from no less than the neutral prior, its rays the earlier rays).
  // Nothing otherwise.
  void startPass();
  // The last frame checked of the pass the last endPassOf ended (utime, rig and session).
  const DecodedFrame& passEndFrame() const { return pass_end_frame_; }
  // Time, rig and session of the last frame processFrame checked (empty before the first):
  // the stamp of what the end of the input decides.
  const DecodedFrame& lastFrame() const { return last_frame_; }

  // Whether `frame` sees from nearly where its rig's last frame that gave evidence in this pass
  // did (less than evidence_min_step and evidence_min_turn_deg away): it would count the same
  // rays again, so the caller gives it no evidence (DetectionLoop, as for an unsettled frame).
  // False for a pass's first frame and when both limits are 0.
  bool repeatsView(const DecodedFrame& frame) const;
  // The session `frame` ends for its rig (the one its rig's last checked frame was in, when that
  // differs from the frame's), or empty: asked before endPassOf, which starts the new pass.
  std::string passEndedBy(const DecodedFrame& frame) const;

  // Checks every tracked instance in view of `frame` (and runs the ADDED checks that are due);
  // returns the events it decided.
  // `segment_instances`: per segment, the map instance it was associated with (see
  // evaluateFootprint); null when unknown.
  std::vector<ChangeEvent> processFrame(const DecodedFrame& frame,
                                        const std::vector<uint32_t>* segment_instances = nullptr,
                                        std::function<bool(uint32_t, uint32_t)> distinct = nullptr);

  // The parts the last processFrame found gone (at most one per instance, and only of instances
  // of config part_categories, the classes standing in touching rows). A part is decided
  // when its instance's visit is over: part_decision_delay_s after the last frame that saw it,
  // or when the next pass starts.
  const std::vector<GonePart>& goneParts() const { return gone_parts_; }
  // End of input: the parts of every visit not yet over are decided now. A whole instance that
  // visit saw gone is not (visitSawItGone): the end of the input cuts a visit short.
  std::vector<GonePart> finishParts();
  // The map split `part` off its instance as `part_instance`, and `rest` is what remains of it:
  // tracks the part as removed and the rest with its new footprint, and returns the part's
  // REMOVED. Its evidence is the part's own: every position seen gone in `evidence_frames`
  // frames or more along the earlier rays (confidence: the log-odds of absence after that many
  // seen-through frames), and the box is where the part lies.
  ChangeEvent splitOff(const GonePart& part, const MonitoredInstance& part_instance,
                       const MonitoredInstance& rest, const DecodedFrame& frame);

  std::optional<InstanceDecisionStatus> status(int64_t id) const;
  std::vector<InstanceDecisionStatus> statuses() const;  // by id

  // Per-frame cost counters of the last processFrame (for benchmarks and tests).
  struct FrameStats {
    int32_t tracked = 0;
    int32_t near_view = 0;  // box met the view's bounds (the grid's answer): the frame's work
    int32_t in_view = 0;    // of those, passed the frustum test
    int64_t voxels_checked = 0;
  };
  const FrameStats& lastFrameStats() const { return stats_; }

  // Reports every per-frame verdict and ADDED check to `trace` (empty functions: none).
  void setTrace(DetectorTrace trace) { trace_ = std::move(trace); }

  // The decision state of every tracked instance (footprint subsample, evidence, decided state,
  // ADDED bookkeeping) and the current session, for the daemon's snapshots: a detector restored
  // with readStateFrom decides the following frames exactly as the one that wrote it. Binary,
  // tagged and versioned; readStateFrom replaces the state, and throws std::runtime_error naming
  // what is wrong (the detector is then unchanged).
  void writeStateTo(std::ostream& os) const;
  void readStateFrom(std::istream& is);

 private:
  struct Tracked {
    MonitoredInstance info;    // voxels = the subsample of evidence positions in use
    size_t source_voxels = 0;  // the instance's voxel count when that subsample was drawn
    // The positions it was drawn from (surface points, or voxels): a new subsample is drawn
    // when both have grown by a tenth, so the evidence gathered so far is not reset for a
    // footprint that changed little where it is checked.
    size_t source_positions = 0;
    InstanceEvidenceState evidence;
    MonitoredState decided = MonitoredState::kPresent;  // kPresent or kRemoved
    int32_t supported_frames = 0;  // frames this detector saw it supported, ever
    int32_t returns = 0;           // RETURNED events so far (each doubles the next REMOVED's need)
    bool added_pending = true;     // still a candidate for ADDED
    bool added_recheck = false;    // footprint changed since the last ADDED check
    int32_t added_checks = 0;
    bool added = false;
    RayChangeMemory rays;        // per evidence position, the rays that saw it present or gone
    int64_t last_ray_utime = 0;  // last frame that gave ray evidence
    bool part_due = false;       // a part check is due when this visit is over
    // Split off its instance as a part seen gone (splitOff): it returns when seen present again
    // along the rays that saw it gone, not on the whole-instance evidence (from the side, the
    // neighbour that stays supports it).
    bool split_part = false;
    // A tentative instance watched for REMOVED (watchTentative; version 7), and what the frames
    // that contradicted it showed at its footprint (FootprintEvidence counts, summed): surface
    // revealed or another object's, of it another object's, contradicted, of it seen through.
    bool watched = false;
    int64_t watched_shown = 0, watched_other_object = 0;
    int64_t watched_contradicted = 0, watched_seen_through = 0;
  };
  // Folds the frame's per-position evidence on `t` into its ray memory, and marks a part check
  // due for when this visit is over.
  void recordRays(Tracked& t, const EvidenceFrame& ef);
  // The frame's per-voxel evidence for the instance's state: positions the earlier passes saw
  // gone often (RayChangeMemory::mostlyGoneBefore) count as unobserved, and *e is adjusted to
  // match (config earlier_gone_share).
  const std::vector<VoxelEvidence>& withoutEarlierGone(const Tracked& t, FootprintEvidence* e);
  // Checks the instances whose visit ended part_decision_delay_s before `utime` (all of them at
  // int64 max) for a gone part, into gone_parts_.
  void decideParts(int64_t utime);
  // Hysteresis: an instance seen back after a REMOVED (put back, or a false alarm that evidence
  // from another viewpoint corrected, as for an instance spanning two books) needs twice the
  // absent frames for its next REMOVED, so it cannot flip on every revisit.
  static int32_t afterReturns(int32_t frames, const Tracked& t);
  // Marks `t` removed and appends its REMOVED.
  void reportRemoved(Tracked& t, const DecodedFrame& frame, std::vector<ChangeEvent>* events);
  // The visit that just ended saw the whole instance gone (config visit_end_confidence): enough
  // frames in its absent episode, almost all of their evidence contradictions, over min_coverage
  // of it.
  bool visitSawItGone(const Tracked& t) const;
  // True for an instance that is not watched (watchTentative); for a watched one, whether its
  // contradicted frames saw through it (watch_tentative_min_seen_through) and seldom saw another
  // object of its class there (watch_tentative_max_other_object).
  bool watchedRemovalAllows(const Tracked& t) const;
  // The REMOVED of the instances decideParts found so (gone_visits_), stamped with `frame`.
  std::vector<ChangeEvent> removeGoneVisits(const DecodedFrame& frame);

  void adoptFootprint(Tracked& t, const MonitoredInstance& instance);
  // Checks prior views for free space where `t` now is; emits ADDED when they saw it empty.
  void checkAdded(Tracked& t, const DecodedFrame& frame, std::vector<ChangeEvent>* events);
  // A REMOVED `removed`: the new instances of other classes overlapping it are checked again.
  void recheckAddedAround(const Tracked& removed);
  // Flags `t` for an ADDED check on the next frame that visits it.
  void markAddedRecheck(Tracked& t);
  ChangeEvent makeEvent(const Tracked& t, ChangeKind kind, const DecodedFrame& frame) const;
  MonitoredState stateOf(const Tracked& t) const;

  DetectionConfig config_;
  FootprintEvidenceParams evidence_params_;
  InstanceEvidenceParams state_params_;
  const PriorViews* prior_views_;
  std::map<int64_t, Tracked> tracked_;
  // What a frame visits, so its cost grows with the instances around the view, not with all
  // of them: the tracked boxes in a grid (those that miss the view's bounds cannot be in view),
  // and the ids flagged for an ADDED check (checked whether in view or not). Neither is saved:
  // readStateFrom rebuilds them.
  BoxGridIndex view_index_;
  std::set<int64_t> added_due_;
  std::vector<int64_t> in_view_;  // scratch
  // Per rig, its pass: session, first frame's utime, last frame checked (utime, rig, session).
  struct RigPass {
    std::string session;
    int64_t start_utime = 0;
    DecodedFrame last_frame;
    // The camera pose of the pass's last frame that gave evidence (repeatsView; version 6).
    bool has_view = false;
    Eigen::Isometry3d view_pose = Eigen::Isometry3d::Identity();
  };
  std::map<std::string, RigPass> rig_passes_;
  // The pass of the rig of the frame in hand (the last one's between frames).
  std::string current_session_;
  int64_t session_start_utime_ = 0;
  FrameStats stats_;
  DetectorTrace trace_;
  std::vector<VoxelEvidence> per_voxel_;     // scratch
  std::vector<VoxelEvidence> state_voxels_;  // scratch: per_voxel_ for the instance's state
  RayChangeParams ray_params_;
  std::vector<GonePart> gone_parts_;  // found by the last processFrame or endPassOf
  DecodedFrame last_frame_;           // utime, rig_id and session_id only (lastFrame())
  DecodedFrame pass_end_frame_;       // passEndFrame()
  bool pass_start_due_ = false;       // endPassOf ended a pass that startPass has not started
  std::vector<int64_t> gone_visits_;  // instances decideParts found seen gone throughout a visit
  std::set<int64_t> part_due_;        // ids with Tracked::part_due (not saved: rebuilt)
};

// The footprint subsample used by the detectors: all voxels when there are at most
// `max_voxels`, else an evenly strided subset of the voxels in lexicographic order (the same
// footprint always gives the same subsample, whatever the input order).
std::vector<Eigen::Vector3f> footprintSubsample(const std::vector<Eigen::Vector3f>& voxels,
                                                size_t max_voxels);

}  // namespace changemon
