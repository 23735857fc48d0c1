#include "detection/visibility_detector.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <tuple>

#include "detection/core/linked_components.h"
#include "detection/core/monitored_instance_io.h"
#include "mapping/core/pose_motion.h"
#include "mapping/core/view_frustum.h"
#include "mapping/io/binary_stream.h"

namespace changemon {

namespace {
// ADDED is re-checked when a young instance's footprint grows, at most this many times.
constexpr int kMaxAddedChecks = 4;
// A voxel that earlier views saw as the instance's own class more than this share of the
// time was not empty: the instance was there (and only got confirmed late).
constexpr double kAddedMaxOccupiedShare = 0.2;
// A new instance whose footprint earlier views observed only in part (the rest hidden behind a
// shelf side or outside their images) is ADDED when that part was clearly empty: at least this
// share of it (positions they never saw are no evidence either way, but the band where the object
// touches its support or a neighbour reads occupied and weighs more in a part than in the whole),
// and the part is at least kAddedMinObservedShare of the footprint: the footprint is the surface
// this pass sees, an earlier pass from elsewhere covers the faces both see, about half of a convex
// object from one side, often half of that among neighbours. Less than that, the object was
// hardly looked at before, which is no evidence that it is new.
constexpr double kAddedPartialEmptyShare = 0.75;
constexpr double kAddedMinObservedShare = 0.25;

constexpr char kDetectorTag[4] = {'C', 'M', 'V', 'D'};
// Version 2 adds each instance's count of RETURNED events (the removal hysteresis); version 3
// the count of positions (surface points or voxels) each footprint subsample was drawn from;
// version 4 adds each instance's ray memory (RayChangeMemory); version 5 the last frame's utime,
// rig and session (lastFrame()) and each rig's pass (session, start, last frame's utime); version 6
// each rig's pose of its last frame that gave evidence (repeatsView); version 7 whether each
// instance is a watched tentative one, and its watched evidence (watchTentative).
constexpr uint32_t kDetectorVersion = 7;
// A REMOVED after k RETURNED events of the same instance needs 2^k times min_evidence_frames
// frames of absent evidence (k capped here).
constexpr int kMaxReturnsDoubling = 4;
// Share of an absent episode's evidence voxels that must be contradictions for a visit to have
// seen the instance gone throughout (visitSawItGone): mixed frames mean part of it is there.
constexpr double kVisitGoneShare = 0.9;
// Fewer surface points than this (a young instance's reservoir): voxel centres are checked.
constexpr size_t kMinSurfacePoints = 16;

// The instance's own surface points where it has enough of them (sub-voxel: thin objects in
// rows), else its voxel centres.
const std::vector<Eigen::Vector3f>& evidencePositions(const MonitoredInstance& instance) {
  return instance.surface_points.size() >= kMinSurfacePoints ? instance.surface_points
                                                             : instance.voxels;
}

// The box of `positions` robustly: mixed pixels at depth edges or mask bleed onto the
// background leave a few stray voxels far off (a bottle's box reaching 1.5 m across the floor).
// So it leaves out the positions of pieces holding under kMinPieceShare of them, pieces being
// positions linked within kPieceLink voxels (a small instance's stray pair is two of 27
// positions, which trimming alone keeps one of: lab-s303's bottle, its box 25 cm off), then drops
// the outermost 5 % at each end of every axis (none of fewer than 20), is grown by half a voxel
// (to the voxels' faces), and stays inside `bound`.
Eigen::AlignedBox3d trimmedBox(const std::vector<Eigen::Vector3f>& all, double voxel_size,
                               const Eigen::AlignedBox3d& bound) {
  constexpr double kTrim = 0.05;
  constexpr double kMinPieceShare = 0.1;
  constexpr double kPieceLink = 4.0;  // voxels: wider than a footprint subsample's spacing
  std::vector<Eigen::Vector3f> positions;
  for (const std::vector<size_t>& piece : linkedComponents(all, kPieceLink * voxel_size))
    if (double(piece.size()) >= kMinPieceShare * double(all.size()))
      for (size_t i : piece) positions.push_back(all[i]);
  const size_t n = positions.size();
  Eigen::AlignedBox3d box;
  if (n == 0) return box;
  std::vector<float> axis(n);
  const size_t lo = static_cast<size_t>(kTrim * n), hi = n - 1 - lo;
  for (int a = 0; a < 3; ++a) {
    for (size_t i = 0; i < n; ++i) axis[i] = positions[i][a];
    std::nth_element(axis.begin(), axis.begin() + lo, axis.end());
    const double vmin = axis[lo];
    std::nth_element(axis.begin(), axis.begin() + hi, axis.end());
    const double vmax = axis[hi];
    box.min()[a] = std::max(bound.min()[a], vmin - 0.5 * voxel_size);
    box.max()[a] = std::min(bound.max()[a], vmax + 0.5 * voxel_size);
  }
  return box;
}

// An event's box: where the instance's voxels lie, robustly (trimmedBox inside the map's box of
// the instance, which spans every voxel it owns). Fewer voxels than kMinPositions: the map's box.
Eigen::AlignedBox3d evidenceBox(const MonitoredInstance& m) {
  constexpr size_t kMinPositions = 20;
  if (m.voxels.size() < kMinPositions || m.bbox.isEmpty()) return m.bbox;
  return trimmedBox(m.voxels, m.voxel_size, m.bbox);
}

// A REMOVED's box: the part of the instance that its absent episode saw through or saw as
// another class (inside evidenceBox). An instance that also took in a strip of a neighbour that
// stays (two books under one instance) is decided on the evidence of the whole footprint, but
// what is gone is where it was contradicted: the neighbour's strip kept showing its surface.
// Fewer contradicted positions than kMinContradicted (or a state saved without them): the
// whole instance's box.
Eigen::AlignedBox3d removedBox(const MonitoredInstance& m, const EvidenceEpisode& episode) {
  constexpr size_t kMinContradicted = 8;
  const Eigen::AlignedBox3d whole = evidenceBox(m);
  if (whole.isEmpty()) return whole;
  std::vector<Eigen::Vector3f> gone;
  for (size_t i = 0; i < m.voxels.size(); ++i)
    if (episode.contradictedAt(i)) gone.push_back(m.voxels[i]);
  if (gone.size() < kMinContradicted) return whole;
  const Eigen::AlignedBox3d part = trimmedBox(gone, m.voxel_size, whole);
  return part.isEmpty() ? whole : part;
}

}  // namespace

std::vector<Eigen::Vector3f> footprintSubsample(const std::vector<Eigen::Vector3f>& voxels,
                                                size_t max_voxels) {
  std::vector<Eigen::Vector3f> sorted = voxels;
  std::sort(sorted.begin(), sorted.end(), [](const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
    return std::tie(a.x(), a.y(), a.z()) < std::tie(b.x(), b.y(), b.z());
  });
  if (max_voxels == 0 || sorted.size() <= max_voxels) return sorted;
  std::vector<Eigen::Vector3f> out;
  out.reserve(max_voxels);
  for (size_t i = 0; i < max_voxels; ++i) out.push_back(sorted[i * sorted.size() / max_voxels]);
  return out;
}

VisibilityDetector::VisibilityDetector(const DetectionConfig& config, const PriorViews* prior_views)
    : config_(config),
      evidence_params_(FootprintEvidenceParams::fromConfig(config)),
      state_params_(InstanceEvidenceParams::fromConfig(config)),
      prior_views_(prior_views) {
  ray_params_.setMaxAngle(config.part_max_angle_deg);
  ray_params_.min_gone_frames = config.part_min_gone_frames;
  ray_params_.min_part_positions = config.part_min_positions;
  ray_params_.min_part_voxels = config.part_min_voxels;
  ray_params_.gone_per_coarse_present = config.part_gone_per_coarse_support;
}

void VisibilityDetector::adoptFootprint(Tracked& t, const MonitoredInstance& instance) {
  t.info = instance;
  const std::vector<Eigen::Vector3f>& positions = evidencePositions(instance);
  t.info.voxels = footprintSubsample(positions, static_cast<size_t>(config_.max_footprint_voxels));
  t.source_positions = positions.size();
  t.info.surface_points.clear();  // only the subsample is kept (and persisted)
  t.source_voxels = instance.voxels.size();
  t.evidence.resetFootprint(t.info.voxels.size());
  view_index_.set(t.info.id, t.info.bbox);
  t.added_recheck = false;
  if (t.added_pending) markAddedRecheck(t);
}

void VisibilityDetector::markAddedRecheck(Tracked& t) {
  t.added_recheck = true;
  added_due_.insert(t.info.id);
}

void VisibilityDetector::upsertInstance(const MonitoredInstance& instance) {
  auto it = tracked_.find(instance.id);
  if (it == tracked_.end()) {
    Tracked t;
    t.evidence = InstanceEvidenceState(0, instance.last_seen_utime);
    adoptFootprint(t, instance);
    tracked_.emplace(instance.id, std::move(t));
    return;
  }
  Tracked& t = it->second;
  // Grown by at least a tenth (more of it observed, or a merge) while seen present: use the
  // larger footprint. Shrinking is ignored: that is the map carving a leaving object away.
  const bool grown = instance.voxels.size() * 10 >= t.source_voxels * 11 &&
                     evidencePositions(instance).size() * 10 >= t.source_positions * 11;
  if (grown && t.decided == MonitoredState::kPresent && t.evidence.absentEpisode().frames == 0) {
    int64_t last_seen = t.evidence.lastSeenUtime();
    adoptFootprint(t, instance);
    t.info.last_seen_utime = std::max(last_seen, instance.last_seen_utime);
  }
}

void VisibilityDetector::creditMapSupport(int64_t id) {
  auto it = tracked_.find(id);
  if (it != tracked_.end() && it->second.supported_frames == 0) it->second.supported_frames = 1;
}

void VisibilityDetector::watchTentative(const MonitoredInstance& instance) {
  if (tracked_.count(instance.id)) return;
  upsertInstance(instance);
  Tracked& t = tracked_.at(instance.id);
  t.watched = true;
  t.supported_frames = 1;  // the map's frames, as creditMapSupport
  t.added_pending = false;
}

bool VisibilityDetector::watchesTentative(int64_t id) const {
  auto it = tracked_.find(id);
  return it != tracked_.end() && it->second.watched;
}

void VisibilityDetector::confirmWatched(int64_t id) {
  auto it = tracked_.find(id);
  if (it != tracked_.end()) it->second.watched = false;
}

bool VisibilityDetector::watchedRemovalAllows(const Tracked& t) const {
  if (!t.watched) return true;
  return t.watched_shown > 0 &&
         double(t.watched_other_object) <=
             config_.watch_tentative_max_other_object * double(t.watched_shown) &&
         double(t.watched_seen_through) >=
             config_.watch_tentative_min_seen_through * double(t.watched_contradicted);
}

void VisibilityDetector::eraseInstance(int64_t id) {
  tracked_.erase(id);
  view_index_.erase(id);
  added_due_.erase(id);
}

void VisibilityDetector::recheckAddedAround(const Tracked& removed) {
  // Its space now counts as empty for the new instances of other classes that overlap it: each
  // gets one more ADDED check (beyond kMaxAddedChecks: one per removal nearby, so still bounded).
  const Eigen::AlignedBox3d box = evidenceBox(removed.info);
  for (auto& [id, t] : tracked_) {
    if (!t.added_pending || t.info.category == removed.info.category ||
        t.info.first_seen_utime <= removed.info.first_seen_utime || !box.intersects(t.info.bbox))
      continue;
    markAddedRecheck(t);
    t.added_checks = std::min(t.added_checks, kMaxAddedChecks - 1);
  }
}

ChangeEvent VisibilityDetector::makeEvent(const Tracked& t, ChangeKind kind,
                                          const DecodedFrame& frame) const {
  ChangeEvent ev;
  ev.utime = frame.utime;
  ev.rig_id = frame.rig_id;
  ev.session_id = frame.session_id;
  ev.instance_id = t.info.id;
  ev.category = t.info.category;
  ev.kind = kind;
  ev.voxel_count = static_cast<int32_t>(t.source_voxels);
  const Eigen::AlignedBox3d box = kind == ChangeKind::kRemoved
                                      ? removedBox(t.info, t.evidence.absentEpisode())
                                      : evidenceBox(t.info);
  for (int a = 0; a < 3; ++a) {
    ev.bbox_min[a] = box.min()[a];
    ev.bbox_max[a] = box.max()[a];
  }
  ev.last_seen_utime = t.evidence.lastSeenUtime();
  const double p_absent = t.evidence.absentProbability();
  const EvidenceEpisode& episode =
      kind == ChangeKind::kRemoved ? t.evidence.absentEpisode() : t.evidence.presentEpisode();
  ev.confidence = static_cast<float>(kind == ChangeKind::kRemoved ? p_absent : 1.0 - p_absent);
  ev.observed_fraction = static_cast<float>(
      kind == ChangeKind::kRemoved ? t.evidence.coverage() : t.evidence.supportCoverage());
  ev.contradicted_fraction = static_cast<float>(episode.contradictedFraction());
  ev.evidence_frames = episode.frames;
  ev.first_evidence_utime = episode.first_utime;
  return ev;
}

void VisibilityDetector::checkAdded(Tracked& t, const DecodedFrame& frame,
                                    std::vector<ChangeEvent>* events) {
  ++t.added_checks;
  const size_t n = t.info.voxels.size();
  if (!prior_views_ || n == 0) return;
  // The views of its own pass before it was confirmed saw the object itself (unsegmented, too
  // far, too few frames): only what they saw empty counts (PriorViews::askForNew).
  PriorViewAnswer a = prior_views_->askForNew(t.info.voxels, t.info.category, t.info.voxel_size,
                                              t.info.first_seen_utime, t.info.first_session);
  // Where the new instance stands, the earlier views may have seen another object that this
  // detector has since seen gone (a phone laid where a bottle stood, a book where the laptop
  // was): a surface there then was that object's, not this one's, so for this instance it is
  // empty space like a table top. The keyframes' thing classes say so where the segmenter
  // labelled that object (PriorVoxelVotes::other_thing); this covers the surfaces it left
  // unlabelled. Only objects of another class, mapped before this one, decided REMOVED.
  std::vector<Eigen::AlignedBox3d> gone;
  for (const auto& [id, r] : tracked_) {
    // The map's box holds the event box (evidenceBox): the cheap test first.
    if (id == t.info.id || r.decided != MonitoredState::kRemoved ||
        r.info.category == t.info.category || r.info.first_seen_utime >= t.info.first_seen_utime ||
        !r.info.bbox.intersects(t.info.bbox))
      continue;
    Eigen::AlignedBox3d box = evidenceBox(r.info);
    if (box.isEmpty() || !box.intersects(t.info.bbox)) continue;
    box.extend(box.min() - Eigen::Vector3d::Constant(0.5 * r.info.voxel_size));
    box.extend(box.max() + Eigen::Vector3d::Constant(0.5 * r.info.voxel_size));
    gone.push_back(box);
  }
  const auto in_gone = [&](const Eigen::Vector3f& p) {
    for (const Eigen::AlignedBox3d& box : gone)
      if (box.contains(p.cast<double>())) return true;
    return false;
  };
  int32_t seen_empty = 0, seen_own = 0, observed = 0, seen_gone = 0;
  for (size_t i = 0; i < n && i < a.votes.size(); ++i) {
    const PriorVoxelVotes& v = a.votes[i];
    const int32_t empty = seenEmpty(v), occupied = v.own_class + v.occupied;
    if (empty + occupied == 0) continue;
    ++observed;
    if (v.own_class > empty) ++seen_own;
    if (empty > 0 && empty >= 2 * occupied) {
      ++seen_empty;
    } else if (v.own_class * 2 <= v.occupied && !gone.empty() && in_gone(t.info.voxels[i])) {
      ++seen_empty;  // occupied then, by what has gone since
      ++seen_gone;
    }
  }
  const double footprint = static_cast<double>(n);
  const bool empty_enough = seen_empty >= config_.added_min_empty_fraction * footprint ||
                            (observed >= kAddedMinObservedShare * footprint &&
                             seen_empty >= kAddedPartialEmptyShare * observed);
  const bool added = observed > 0 && seen_empty >= config_.min_frame_voxels && empty_enough &&
                     seen_own <= kAddedMaxOccupiedShare * observed;
  if (trace_.on_added_check)
    trace_.on_added_check({frame.utime, t.info.id, static_cast<int32_t>(n), observed, seen_empty,
                           seen_own, seen_gone, added});
  if (!added) return;
  t.added = true;
  t.added_pending = false;
  ChangeEvent ev = makeEvent(t, ChangeKind::kAdded, frame);
  ev.confidence = static_cast<float>(seen_empty) / observed;
  ev.observed_fraction = static_cast<float>(observed) / static_cast<float>(n);
  ev.contradicted_fraction = static_cast<float>(seen_empty) / observed;
  ev.evidence_frames = a.views_with_evidence;
  ev.first_evidence_utime = a.first_empty_utime;
  ev.last_seen_utime = std::max(t.evidence.lastSeenUtime(), t.info.last_seen_utime);
  events->push_back(ev);
}

namespace {

// A frame's stamp: what an event decided after it carries (makeEvent reads no more).
DecodedFrame stampOf(const DecodedFrame& frame) {
  DecodedFrame s;
  s.utime = frame.utime;
  s.rig_id = frame.rig_id;
  s.session_id = frame.session_id;
  return s;
}

}  // namespace

std::vector<ChangeEvent> VisibilityDetector::endPassOf(const DecodedFrame& frame) {
  std::vector<ChangeEvent> events;
  gone_parts_.clear();
  // A state from before version 5 knows one pass, not whose: this frame's rig's.
  if (rig_passes_.empty() && !current_session_.empty())
    rig_passes_[frame.rig_id] = {current_session_, session_start_utime_, last_frame_};
  RigPass& pass = rig_passes_[frame.rig_id];
  if (pass.session != frame.session_id) {
    if (!pass.session.empty()) {
      // No frame of that pass was checked (or the state is from before version 5): stamped
      // with this one.
      pass_end_frame_ = pass.last_frame.session_id.empty() ? stampOf(frame) : pass.last_frame;
      // The last pass's parts are decided on all its evidence, and the instances confirmed as it
      // ended get their ADDED check on the views that showed them; both are that pass's news.
      decideParts(std::numeric_limits<int64_t>::max());
      for (auto it = added_due_.begin(); it != added_due_.end();) {
        auto found = tracked_.find(*it);
        it = added_due_.erase(it);
        if (found == tracked_.end()) continue;
        Tracked& t = found->second;
        if (t.added_pending && t.added_recheck && t.added_checks < kMaxAddedChecks) {
          t.added_recheck = false;
          checkAdded(t, pass_end_frame_, &events);
        }
      }
      pass_start_due_ = true;
    }
    pass.session = frame.session_id;
    pass.start_utime = frame.utime;
    pass.last_frame = DecodedFrame{};
    pass.has_view = false;
  }
  current_session_ = pass.session;
  session_start_utime_ = pass.start_utime;
  return events;
}

void VisibilityDetector::startPass() {
  if (!pass_start_due_) return;
  pass_start_due_ = false;
  // A new pass: what the last one saw says the instance was there then, not that it is still
  // there an hour later (finding that out is this pass's job), so its evidence starts from no
  // less than the neutral prior instead of the lower clamp; within a pass the clamp still keeps
  // a moment's contradiction from removing what was just seen.
  for (auto& [id, t] : tracked_) {
    if (t.decided == MonitoredState::kPresent) t.evidence.startPass();
    t.rays.startPass();
  }
}

std::string VisibilityDetector::passEndedBy(const DecodedFrame& frame) const {
  std::string session;
  auto it = rig_passes_.find(frame.rig_id);
  if (it != rig_passes_.end())
    session = it->second.session;
  else if (rig_passes_.empty())
    session = current_session_;  // a state from before version 5 (endPassOf)
  return session == frame.session_id ? std::string() : session;
}

bool VisibilityDetector::repeatsView(const DecodedFrame& frame) const {
  if (config_.evidence_min_step <= 0 && config_.evidence_min_turn_deg <= 0) return false;
  const auto it = rig_passes_.find(frame.rig_id);
  if (it == rig_passes_.end() || !it->second.has_view || it->second.session != frame.session_id)
    return false;
  const PoseMotion moved = motionBetween(it->second.view_pose, frame.world_T_camera);
  return moved.distance < config_.evidence_min_step &&
         moved.turn_deg < config_.evidence_min_turn_deg;
}

std::vector<ChangeEvent> VisibilityDetector::processFrame(
    const DecodedFrame& frame, const std::vector<uint32_t>* segment_instances,
    std::function<bool(uint32_t, uint32_t)> distinct) {
  std::vector<ChangeEvent> events = endPassOf(frame);
  startPass();
  last_frame_ = stampOf(frame);
  RigPass& rig_pass = rig_passes_[frame.rig_id];
  rig_pass.last_frame = last_frame_;
  rig_pass.has_view = true;
  rig_pass.view_pose = frame.world_T_camera;
  stats_ = FrameStats{};
  stats_.tracked = static_cast<int32_t>(tracked_.size());
  EvidenceFrame ef(frame, evidence_params_, segment_instances, std::move(distinct));
  // The instances whose box meets the view's bounds (no other can be in view), merged in id
  // order with those due an ADDED check; a REMOVED below can flag more of the latter, and
  // those with a larger id are still visited in this frame, as a scan of all would.
  // A centimetre of slack for the positions' float arithmetic.
  view_index_.query(
      frustumBounds(frame.camera, frame.world_T_camera, evidence_params_.max_range, 0.01),
      &in_view_);
  stats_.near_view = static_cast<int32_t>(in_view_.size());
  size_t next_in_view = 0;
  int64_t last = std::numeric_limits<int64_t>::min();
  for (;;) {
    const auto due = added_due_.upper_bound(last);
    const int64_t view_id = next_in_view < in_view_.size() ? in_view_[next_in_view]
                                                           : std::numeric_limits<int64_t>::max();
    const int64_t due_id = due != added_due_.end() ? *due : std::numeric_limits<int64_t>::max();
    const int64_t id = std::min(view_id, due_id);
    if (id == std::numeric_limits<int64_t>::max()) break;
    last = id;
    const bool may_be_in_view = id == view_id;
    if (may_be_in_view) ++next_in_view;
    auto found = tracked_.find(id);
    if (found == tracked_.end()) continue;
    Tracked& t = found->second;
    if (added_due_.erase(id) && t.added_pending && t.added_recheck &&
        t.added_checks < kMaxAddedChecks) {
      t.added_recheck = false;
      checkAdded(t, frame, &events);
    }
    if (!may_be_in_view || !ef.boxMayBeInView(t.info.bbox)) continue;
    ++stats_.in_view;
    stats_.voxels_checked += static_cast<int64_t>(t.info.voxels.size());
    FootprintEvidence e = evaluateFootprint(ef, t.info.category, t.info.voxels, t.info.voxel_size,
                                            &per_voxel_, static_cast<uint32_t>(t.info.id));
    FrameVerdict verdict =
        t.evidence.update(e, withoutEarlierGone(t, &e), frame.utime, state_params_);
    bool rays_recorded = false;
    if (verdict == FrameVerdict::kSupported) ++t.supported_frames;
    if (t.watched && verdict == FrameVerdict::kContradicted) {
      t.watched_shown += e.observed() + e.other_object;
      t.watched_other_object += e.other_object;
      t.watched_contradicted += e.contradicted();
      t.watched_seen_through += e.seen_through;
    }
    if (t.decided == MonitoredState::kPresent) {
      if (t.supported_frames > 0 && t.evidence.removalDecided(state_params_) &&
          t.evidence.absentEpisode().frames >= afterReturns(state_params_.min_evidence_frames, t) &&
          watchedRemovalAllows(t))
        reportRemoved(t, frame, &events);
    } else if (t.split_part) {
      recordRays(t, ef);
      if (t.rays.backAlongGoneRays(state_params_.min_evidence_frames) >=
          state_params_.min_coverage * double(t.info.voxels.size())) {
        t.decided = MonitoredState::kPresent;
        t.split_part = false;
        ++t.returns;
        t.rays.forgetEarlierFrames();
        events.push_back(makeEvent(t, ChangeKind::kReturned, frame));
      }
      rays_recorded = true;
    } else if (t.evidence.returnDecided(state_params_)) {
      t.decided = MonitoredState::kPresent;
      ++t.returns;
      t.rays.forgetEarlierFrames();
      events.push_back(makeEvent(t, ChangeKind::kReturned, frame));
    }
    if (!rays_recorded && t.decided == MonitoredState::kPresent &&
        (config_.part_min_positions > 0 || config_.earlier_gone_share > 0 ||
         config_.visit_end_confidence > 0))
      recordRays(t, ef);
    if (trace_.on_frame)
      trace_.on_frame({frame.utime, t.info.id, e, verdict, t.evidence.logOdds(),
                       t.evidence.coverage(), t.evidence.absentEpisode().frames, t.supported_frames,
                       t.decided, &t.info.voxels, &per_voxel_});
  }
  decideParts(frame.utime);
  for (ChangeEvent& e : removeGoneVisits(frame)) events.push_back(std::move(e));
  return events;
}

void VisibilityDetector::decideParts(int64_t utime) {
  const auto delay = static_cast<int64_t>(config_.part_decision_delay_s * 1e6);
  for (auto it = part_due_.begin(); it != part_due_.end();) {
    auto found = tracked_.find(*it);
    if (found == tracked_.end() || found->second.decided != MonitoredState::kPresent) {
      it = part_due_.erase(it);
      continue;
    }
    Tracked& t = found->second;
    if (utime != std::numeric_limits<int64_t>::max() && utime - t.last_ray_utime < delay) {
      ++it;
      continue;
    }
    it = part_due_.erase(it);
    t.part_due = false;
    // A visit that ended, the camera having looked elsewhere that long; the end of the input
    // only cuts one short (measured: as many false REMOVED as true ones decided there).
    if (utime != std::numeric_limits<int64_t>::max() && visitSawItGone(t)) {
      if (watchedRemovalAllows(t)) gone_visits_.push_back(t.info.id);
      continue;
    }
    if (t.watched) continue;  // the map is not sure it is one object: no part of it
    if (config_.part_min_positions <= 0 ||
        std::find(config_.part_categories.begin(), config_.part_categories.end(),
                  t.info.category) == config_.part_categories.end())
      continue;
    // Neighbouring surface points of one part: within a voxel and a half (the subsample's
    // spacing on a small object is about a voxel).
    RayChangeParams params = ray_params_;
    params.link_distance = 1.5 * t.info.voxel_size;
    params.voxel_size = t.info.voxel_size;
    std::vector<RayChangeMemory::Key> part = t.rays.gonePart(params);
    if (part.empty()) continue;
    std::vector<RayChangeMemory::Key> kept;
    for (const RayChangeMemory::Key& k : t.rays.presentNowKeys())
      if (!std::binary_search(part.begin(), part.end(), k)) kept.push_back(k);
    // The rest of the instance must be seen there, and not much smaller: a gone instance is the
    // whole-instance evidence's to decide. An instance that holds a removed book and a strip of
    // its neighbour is mostly the part, and the strip's support keeps the whole-instance
    // evidence from deciding it (dense_shelf-default book 122: 58 positions gone, 18 present).
    if (kept.empty() || double(kept.size()) < config_.part_min_kept_share * double(part.size()))
      continue;
    GonePart g;
    g.instance_id = t.info.id;
    for (const auto& k : part) g.gone.push_back(RayChangeMemory::positionOf(k));
    for (const auto& k : kept) g.kept.push_back(RayChangeMemory::positionOf(k));
    gone_parts_.push_back(std::move(g));
  }
}

int32_t VisibilityDetector::afterReturns(int32_t frames, const Tracked& t) {
  return frames << std::min(t.returns, int32_t(kMaxReturnsDoubling));
}

void VisibilityDetector::reportRemoved(Tracked& t, const DecodedFrame& frame,
                                       std::vector<ChangeEvent>* events) {
  t.decided = MonitoredState::kRemoved;
  t.watched = false;  // its REMOVED confirms it (DetectionLoop sets its state in the map)
  t.evidence.markRemoved();
  events->push_back(makeEvent(t, ChangeKind::kRemoved, frame));
  recheckAddedAround(t);
}

bool VisibilityDetector::visitSawItGone(const Tracked& t) const {
  // Only an instance this detector once saw there: a short visit is no evidence of a change
  // for one it never saw supported.
  if (config_.visit_end_confidence <= 0 || t.supported_frames == 0) return false;
  const EvidenceEpisode& absent = t.evidence.absentEpisode();
  return absent.frames >= afterReturns(config_.part_min_gone_frames, t) &&
         t.evidence.coverage() >= state_params_.min_coverage &&
         absent.contradictedFraction() >= kVisitGoneShare &&
         t.evidence.absentProbability() >= config_.visit_end_confidence;
}

std::vector<ChangeEvent> VisibilityDetector::removeGoneVisits(const DecodedFrame& frame) {
  std::vector<ChangeEvent> events;
  for (int64_t id : gone_visits_) {
    auto found = tracked_.find(id);
    if (found == tracked_.end() || found->second.decided != MonitoredState::kPresent) continue;
    reportRemoved(found->second, frame, &events);
  }
  gone_visits_.clear();
  return events;
}

std::vector<GonePart> VisibilityDetector::finishParts() {
  gone_parts_.clear();
  decideParts(std::numeric_limits<int64_t>::max());
  return gone_parts_;
}

const std::vector<VoxelEvidence>& VisibilityDetector::withoutEarlierGone(const Tracked& t,
                                                                         FootprintEvidence* e) {
  // In the instance's first pass there are no earlier passes' counts to go by.
  if (config_.earlier_gone_share <= 0 || t.decided != MonitoredState::kPresent ||
      t.info.first_session == current_session_)
    return per_voxel_;
  // A copy, made at the first position left out: the rays are recorded from what the frame saw.
  bool copied = false;
  for (size_t i = 0; i < t.info.voxels.size() && i < per_voxel_.size(); ++i) {
    const VoxelEvidence v = per_voxel_[i];
    if (v != VoxelEvidence::kSeenThrough && v != VoxelEvidence::kOtherClass) continue;
    if (!t.rays.mostlyGoneBefore(RayChangeMemory::keyOf(t.info.voxels[i]),
                                 config_.earlier_gone_min_frames, config_.earlier_gone_share))
      continue;
    if (!copied) state_voxels_ = per_voxel_;
    copied = true;
    --(v == VoxelEvidence::kSeenThrough ? e->seen_through : e->other_class);
    ++e->unobserved;
    state_voxels_[i] = VoxelEvidence::kUnobserved;
  }
  return copied ? state_voxels_ : per_voxel_;
}

void VisibilityDetector::recordRays(Tracked& t, const EvidenceFrame& ef) {
  const DecodedFrame& frame = ef.frame();
  const Eigen::Vector3f eye = frame.world_T_camera.translation().cast<float>();
  const Eigen::Isometry3f camera_T_world = ef.cameraTWorld().cast<float>();
  const double coarse_tolerance = config_.part_coarse_support_tolerance;
  bool any = false;
  for (size_t i = 0; i < t.info.voxels.size() && i < per_voxel_.size(); ++i) {
    const VoxelEvidence e = per_voxel_[i];
    if (e != VoxelEvidence::kSupport && e != VoxelEvidence::kSeenThrough &&
        e != VoxelEvidence::kOtherClass)
      continue;
    const Eigen::Vector3f& p = t.info.voxels[i];
    const bool present = e == VoxelEvidence::kSupport;
    // The tolerance the evidence kernel judged the support with (at the position's depth).
    const bool coarse = present && coarse_tolerance > 0 &&
                        surfaceTolerance(evidence_params_, double((camera_T_world * p).z()),
                                         t.info.voxel_size) > coarse_tolerance;
    t.rays.record(RayChangeMemory::keyOf(p), (p - eye).normalized(), present, frame.utime,
                  ray_params_, coarse);
    any = true;
  }
  if (!any) return;
  t.last_ray_utime = frame.utime;
  if (t.decided != MonitoredState::kPresent) return;
  // Only an instance an earlier pass saw has earlier rays to compare with. Its part is decided
  // once this visit is over (decideParts): the rays that show a voxel present after all often
  // come later in the visit, from the side.
  if (t.info.first_session == current_session_ || t.part_due ||
      (config_.part_min_positions <= 0 && config_.visit_end_confidence <= 0))
    return;
  t.part_due = true;
  part_due_.insert(t.info.id);
}

ChangeEvent VisibilityDetector::splitOff(const GonePart& part,
                                         const MonitoredInstance& part_instance,
                                         const MonitoredInstance& rest, const DecodedFrame& frame) {
  Tracked& from = tracked_.at(part.instance_id);
  std::vector<RayChangeMemory::Key> keys;
  for (const Eigen::Vector3f& c : part.gone) keys.push_back(RayChangeMemory::keyOf(c));
  std::sort(keys.begin(), keys.end());
  const int32_t gone_frames = from.rays.minGoneFrames(keys);
  const int64_t first_gone = from.rays.firstGoneUtime(keys);
  const int64_t last_present = from.rays.lastPresentUtime(keys);
  RayChangeMemory part_rays = from.rays.extract(keys);
  // What stays keeps its evidence so far, on its new footprint.
  const int64_t last_seen = from.evidence.lastSeenUtime();
  adoptFootprint(from, rest);
  from.info.last_seen_utime = std::max(last_seen, rest.last_seen_utime);

  Tracked t;
  const double log_odds =
      std::min(state_params_.logodds_max, gone_frames * state_params_.logodds_seen_through);
  t.added_pending = false;  // known since the earlier pass: never new
  t.evidence = InstanceEvidenceState(0, last_present);
  adoptFootprint(t, part_instance);
  // Its evidence positions are the ones seen gone: a return must be seen where they were (the
  // part's voxels also hold a sliver of the neighbour that stays).
  t.info.voxels = footprintSubsample(part.gone, static_cast<size_t>(config_.max_footprint_voxels));
  t.source_positions = part.gone.size();
  t.evidence.resetFootprint(t.info.voxels.size());
  t.evidence.startRemoved(log_odds);
  t.decided = MonitoredState::kRemoved;
  t.split_part = true;
  t.rays = std::move(part_rays);
  t.supported_frames = from.supported_frames;
  Tracked& y = tracked_.insert_or_assign(part_instance.id, std::move(t)).first->second;
  recheckAddedAround(y);

  // Its own evidence: its positions are the ones seen gone, all observed, all contradicted
  // (and none seen present along those rays); its box is where they lie.
  ChangeEvent ev = makeEvent(y, ChangeKind::kRemoved, frame);
  ev.confidence = static_cast<float>(1.0 / (1.0 + std::exp(-log_odds)));
  ev.observed_fraction = 1.0f;
  ev.contradicted_fraction = 1.0f;
  ev.evidence_frames = gone_frames;
  ev.last_seen_utime = last_present;
  ev.first_evidence_utime = first_gone;
  return ev;
}

MonitoredState VisibilityDetector::stateOf(const Tracked& t) const {
  if (t.decided == MonitoredState::kRemoved) return MonitoredState::kRemoved;
  int64_t last_seen = std::max(t.evidence.lastSeenUtime(), t.info.last_seen_utime);
  if (!current_session_.empty() && last_seen >= session_start_utime_)
    return MonitoredState::kPresent;
  return current_session_.empty() ? MonitoredState::kPresent : MonitoredState::kUnverified;
}

std::optional<InstanceDecisionStatus> VisibilityDetector::status(int64_t id) const {
  auto it = tracked_.find(id);
  if (it == tracked_.end()) return std::nullopt;
  const Tracked& t = it->second;
  InstanceDecisionStatus s;
  s.id = id;
  s.category = t.info.category;
  s.state = stateOf(t);
  s.confidence = t.evidence.absentProbability();
  s.coverage = t.evidence.coverage();
  s.evidence_frames = t.evidence.absentEpisode().frames;
  s.supported_frames = t.supported_frames;
  s.last_seen_utime = std::max(t.evidence.lastSeenUtime(), t.info.last_seen_utime);
  s.added = t.added;
  return s;
}

std::vector<InstanceDecisionStatus> VisibilityDetector::statuses() const {
  std::vector<InstanceDecisionStatus> out;
  for (const auto& [id, t] : tracked_) out.push_back(*status(id));
  return out;
}

void VisibilityDetector::writeStateTo(std::ostream& os) const {
  binio::putHeader(os, kDetectorTag, kDetectorVersion);
  binio::putString(os, current_session_);
  binio::put(os, session_start_utime_);
  binio::put(os, last_frame_.utime);
  binio::putString(os, last_frame_.rig_id);
  binio::putString(os, last_frame_.session_id);
  binio::put<uint64_t>(os, rig_passes_.size());
  for (const auto& [rig, pass] : rig_passes_) {
    binio::putString(os, rig);
    binio::putString(os, pass.session);
    binio::put(os, pass.start_utime);
    binio::put(os, pass.last_frame.utime);
    binio::put<uint8_t>(os, pass.has_view);
    const Eigen::Matrix4d pose = pass.view_pose.matrix();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) binio::put(os, pose(r, c));
  }
  binio::put<uint64_t>(os, tracked_.size());
  for (const auto& [id, t] : tracked_) {
    writeMonitoredInstance(os, t.info);
    binio::put<uint64_t>(os, t.source_voxels);
    binio::put<uint64_t>(os, t.source_positions);
    t.evidence.writeTo(os);
    binio::put(os, static_cast<int8_t>(t.decided));
    binio::put(os, t.supported_frames);
    binio::put(os, t.returns);
    binio::put<uint8_t>(os, t.added_pending);
    binio::put<uint8_t>(os, t.added_recheck);
    binio::put(os, t.added_checks);
    binio::put<uint8_t>(os, t.added);
    t.rays.writeTo(os);
    binio::put(os, t.last_ray_utime);
    binio::put<uint8_t>(os, t.part_due);
    binio::put<uint8_t>(os, t.split_part);
    binio::put<uint8_t>(os, t.watched);
    for (int64_t n :
         {t.watched_shown, t.watched_other_object, t.watched_contradicted, t.watched_seen_through})
      binio::put(os, n);
  }
}

void VisibilityDetector::readStateFrom(std::istream& is) {
  const uint32_t version =
      binio::getHeader(is, kDetectorTag, kDetectorVersion, "visibility detector state");
  std::string session = binio::getString(is, "detector session", 4096);
  const int64_t session_start = binio::get<int64_t>(is, "detector session start");
  DecodedFrame last;
  std::map<std::string, RigPass> rig_passes;
  if (version >= 5) {
    last.utime = binio::get<int64_t>(is, "detector last frame utime");
    last.rig_id = binio::getString(is, "detector last frame rig", 4096);
    last.session_id = binio::getString(is, "detector last frame session", 4096);
    const uint64_t rigs = binio::get<uint64_t>(is, "detector rig count");
    if (rigs > 4096) throw std::runtime_error("visibility detector: implausible rig count");
    for (uint64_t i = 0; i < rigs; ++i) {
      std::string rig = binio::getString(is, "detector rig", 4096);
      RigPass pass;
      pass.session = binio::getString(is, "detector rig session", 4096);
      pass.start_utime = binio::get<int64_t>(is, "detector rig session start");
      pass.last_frame.utime = binio::get<int64_t>(is, "detector rig last frame utime");
      pass.last_frame.rig_id = rig;
      // A rig whose pass has had no frame checked yet (its registration still settles) has none.
      if (pass.last_frame.utime != 0) pass.last_frame.session_id = pass.session;
      // Before version 6 no view was kept: the next frame gives evidence.
      if (version >= 6) {
        pass.has_view = binio::get<uint8_t>(is, "detector rig has view") != 0;
        Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 4; ++c) pose(r, c) = binio::get<double>(is, "detector rig view pose");
        if (!pose.allFinite())
          throw std::runtime_error("visibility detector: rig view pose not finite");
        pass.view_pose.matrix() = pose;
      }
      if (!rig_passes.emplace(std::move(rig), std::move(pass)).second)
        throw std::runtime_error("visibility detector: rig listed twice");
    }
  }
  const uint64_t n = binio::get<uint64_t>(is, "tracked instance count");
  if (n > (1u << 24)) throw std::runtime_error("visibility detector: implausible instance count");
  std::map<int64_t, Tracked> tracked;
  for (uint64_t i = 0; i < n; ++i) {
    Tracked t;
    t.info = readMonitoredInstance(is, "tracked instance");
    t.source_voxels = binio::get<uint64_t>(is, "tracked instance source voxels");
    t.source_positions = version >= 3
                             ? binio::get<uint64_t>(is, "tracked instance source positions")
                             : t.source_voxels;
    t.evidence = InstanceEvidenceState::readFrom(is);
    if (t.evidence.footprintSize() != t.info.voxels.size())
      throw std::runtime_error("tracked instance " + std::to_string(t.info.id) + ": evidence for " +
                               std::to_string(t.evidence.footprintSize()) +
                               " voxels, footprint of " + std::to_string(t.info.voxels.size()));
    const auto decided = binio::get<int8_t>(is, "tracked instance decision");
    if (decided != static_cast<int8_t>(MonitoredState::kPresent) &&
        decided != static_cast<int8_t>(MonitoredState::kRemoved))
      throw std::runtime_error("tracked instance " + std::to_string(t.info.id) +
                               ": unknown decision " + std::to_string(decided));
    t.decided = static_cast<MonitoredState>(decided);
    t.supported_frames = binio::get<int32_t>(is, "tracked instance supported frames");
    if (version >= 2) {
      t.returns = binio::get<int32_t>(is, "tracked instance returns");
      if (t.returns < 0)
        throw std::runtime_error("tracked instance " + std::to_string(t.info.id) +
                                 ": negative RETURNED count");
    }
    t.added_pending = binio::get<uint8_t>(is, "tracked instance added flags") != 0;
    t.added_recheck = binio::get<uint8_t>(is, "tracked instance added flags") != 0;
    t.added_checks = binio::get<int32_t>(is, "tracked instance added checks");
    t.added = binio::get<uint8_t>(is, "tracked instance added flags") != 0;
    if (version >= 4) {
      t.rays = RayChangeMemory::readFrom(is);
      t.last_ray_utime = binio::get<int64_t>(is, "tracked instance last ray utime");
      t.part_due = binio::get<uint8_t>(is, "tracked instance part flag") != 0;
      t.split_part = binio::get<uint8_t>(is, "tracked instance part flag") != 0;
    }
    if (version >= 7) {  // before, no tentative instance was watched
      t.watched = binio::get<uint8_t>(is, "tracked instance watched flag") != 0;
      for (int64_t* n : {&t.watched_shown, &t.watched_other_object, &t.watched_contradicted,
                         &t.watched_seen_through}) {
        *n = binio::get<int64_t>(is, "tracked instance watched evidence");
        if (*n < 0)
          throw std::runtime_error("tracked instance " + std::to_string(t.info.id) +
                                   ": negative watched evidence count");
      }
      if (t.watched_other_object > t.watched_shown ||
          t.watched_seen_through > t.watched_contradicted)
        throw std::runtime_error("tracked instance " + std::to_string(t.info.id) +
                                 ": watched evidence counts do not add up");
    }
    if (!tracked.emplace(t.info.id, std::move(t)).second)
      throw std::runtime_error("visibility detector: instance listed twice");
  }
  tracked_ = std::move(tracked);
  view_index_.clear();
  added_due_.clear();
  part_due_.clear();
  for (const auto& [id, t] : tracked_) {
    view_index_.set(id, t.info.bbox);
    if (t.added_recheck) added_due_.insert(id);
    if (t.part_due) part_due_.insert(id);
  }
  current_session_ = std::move(session);
  session_start_utime_ = session_start;
  last_frame_ = std::move(last);
  rig_passes_ = std::move(rig_passes);
}

}  // namespace changemon
