#include "detection/evaluation/change_metrics.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

namespace changemon::eval {

VisibilityBucket visibilityBucket(double v) {
  if (v >= 0.5) return kObserved;
  if (v >= kPlaceSeenFraction) return kPartial;
  return kUnobservable;
}

const char* visibilityBucketName(int bucket) {
  static const char* const kNames[] = {"observed", "partial", "unobservable"};
  return bucket >= 0 && bucket < 3 ? kNames[bucket] : "unknown";
}

void ChangeCounts::add(const ChangeCounts& o) {
  pairs += o.pairs;
  objects += o.objects;
  moved_objects += o.moved_objects;
  no_change += o.no_change;
  no_change_kept += o.no_change_kept;
  removed += o.removed;
  removed_detected += o.removed_detected;
  added += o.added;
  added_detected += o.added_detected;
  for (int b = 0; b < 3; ++b) {
    removed_by_visibility[b] += o.removed_by_visibility[b];
    removed_detected_by_visibility[b] += o.removed_detected_by_visibility[b];
    added_by_visibility[b] += o.added_by_visibility[b];
    added_detected_by_visibility[b] += o.added_detected_by_visibility[b];
  }
  monitored_pairs += o.monitored_pairs;
  removed_observed_monitored += o.removed_observed_monitored;
  removed_observed_monitored_detected += o.removed_observed_monitored_detected;
  removed_observed_both += o.removed_observed_both;
  removed_observed_both_detected += o.removed_observed_both_detected;
  removed_observed_unmonitored += o.removed_observed_unmonitored;
  removed_observed_only_tentative += o.removed_observed_only_tentative;
  removed_events += o.removed_events;
  removed_events_true += o.removed_events_true;
  added_events += o.added_events;
  added_events_true += o.added_events_true;
  returned_events += o.returned_events;
  false_removed_on_present += o.false_removed_on_present;
  false_removed_corrected += o.false_removed_corrected;
  false_added_on_present += o.false_added_on_present;
  returned_on_present += o.returned_on_present;
  removed_late += o.removed_late;
  added_late += o.added_late;
  returned_on_removed += o.returned_on_removed;
  false_alarms_unobservable += o.false_alarms_unobservable;
  unmatched_removed += o.unmatched_removed;
  unmatched_added += o.unmatched_added;
  unmatched_returned += o.unmatched_returned;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) confusion[r][c] += o.confusion[r][c];
  latency_us.insert(latency_us.end(), o.latency_us.begin(), o.latency_us.end());
  latency_frames.insert(latency_frames.end(), o.latency_frames.begin(), o.latency_frames.end());
}

std::optional<double> ratio(int num, int den) {
  if (den == 0) return std::nullopt;
  return static_cast<double>(num) / den;
}

std::optional<double> f1Score(std::optional<double> p, std::optional<double> r) {
  if (!p || !r || *p + *r == 0) return std::nullopt;
  return 2 * *p * *r / (*p + *r);
}

std::optional<double> median(std::vector<double> v) {
  if (v.empty()) return std::nullopt;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::optional<double> percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nullopt;
  std::sort(v.begin(), v.end());
  const double rank = q * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(rank));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (rank - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

ChangeRates ratesOf(const ChangeCounts& c) {
  ChangeRates r;
  r.recall_no_change = ratio(c.no_change_kept, c.no_change);
  r.recall_removed = ratio(c.removed_detected, c.removed);
  r.recall_added = ratio(c.added_detected, c.added);
  for (int b = 0; b < 3; ++b) {
    r.recall_removed_by_visibility[b] =
        ratio(c.removed_detected_by_visibility[b], c.removed_by_visibility[b]);
    r.recall_added_by_visibility[b] =
        ratio(c.added_detected_by_visibility[b], c.added_by_visibility[b]);
  }
  r.recall_removed_observed_monitored =
      ratio(c.removed_observed_monitored_detected, c.removed_observed_monitored);
  r.recall_removed_observed_both = ratio(c.removed_observed_both_detected, c.removed_observed_both);
  r.precision_removed = ratio(c.removed_events_true, c.removed_events);
  r.precision_added = ratio(c.added_events_true, c.added_events);
  r.f1_removed = f1Score(r.precision_removed, r.recall_removed);
  r.f1_added = f1Score(r.precision_added, r.recall_added);
  r.latency_frames_median = median(c.latency_frames);
  r.latency_frames_p90 = percentile(c.latency_frames, 0.9);
  std::vector<double> ms;
  for (double us : c.latency_us) ms.push_back(us / 1000.0);
  r.latency_ms_median = median(ms);
  r.latency_ms_p90 = percentile(ms, 0.9);
  return r;
}

namespace {
std::array<double, 3> boxCentre(const Box& b) {
  return {0.5 * (b.min[0] + b.max[0]), 0.5 * (b.min[1] + b.max[1]), 0.5 * (b.min[2] + b.max[2])};
}

void countKind(ChangeCounts* c, ChangeKind kind) {
  if (kind == ChangeKind::kRemoved) ++c->removed_events;
  if (kind == ChangeKind::kAdded) ++c->added_events;
  if (kind == ChangeKind::kReturned) ++c->returned_events;
}

void countUnmatched(ChangeCounts* c, ChangeKind kind) {
  if (kind == ChangeKind::kRemoved) ++c->unmatched_removed;
  if (kind == ChangeKind::kAdded) ++c->unmatched_added;
  if (kind == ChangeKind::kReturned) ++c->unmatched_returned;
}

// Scores the events of session `later` against the pair (later - 1, later); `holders`, when
// given, says which instances of the map as session `later` began held each object.
PairScore scorePair(const GroundTruth& gt, size_t later, const std::vector<ChangeEvent>& events,
                    const std::string& scene, const MatchParams& params,
                    const std::map<int32_t, ObjectHolders>* holders,
                    std::set<int32_t>* reported_removed, std::set<int32_t>* reported_added,
                    SceneScore* notes) {
  const GroundTruthSession& session = gt.sessions[later];
  PairScore ps;
  ps.reference_session = gt.sessions[later - 1].session_id;
  ps.session = session.session_id;
  ChangeCounts& c = ps.counts;
  c.pairs = 1;
  c.objects = scoredObjectCount(gt, later);
  if (holders) c.monitored_pairs = 1;

  std::vector<Target> targets = lateTargets(gt, later, *reported_removed, *reported_added);
  for (Target& t : scoringTargets(gt, later)) targets.push_back(std::move(t));
  const std::vector<EventMatch> matches = matchEvents(targets, events, params);
  // Per target, the event of each kind that matched it.
  std::vector<std::optional<size_t>> removed_by(targets.size()), added_by(targets.size()),
      returned_by(targets.size());
  for (size_t e = 0; e < events.size(); ++e) {
    const ChangeEvent& ev = events[e];
    countKind(&c, ev.kind);
    if (!matches[e].target) {
      countUnmatched(&c, ev.kind);
      notes->unmatched.push_back({scene,
                                  ev,
                                  matches[e].lost_to_other_event
                                      ? "duplicate: its object already matched another event"
                                      : "no monitored object of this category at its box",
                                  {},
                                  0});
      continue;
    }
    const size_t t = *matches[e].target;
    if (ev.kind == ChangeKind::kRemoved) removed_by[t] = e;
    if (ev.kind == ChangeKind::kAdded) added_by[t] = e;
    if (ev.kind == ChangeKind::kReturned) returned_by[t] = e;
  }

  std::map<int32_t, bool> moved_ids;
  for (size_t t = 0; t < targets.size(); ++t) {
    const Target& tg = targets[t];
    if (tg.moved) moved_ids[tg.gt_id] = true;
    if (removed_by[t] && tg.truth == TruthClass::kRemoved) reported_removed->insert(tg.gt_id);
    if (added_by[t] && tg.truth == TruthClass::kAdded) reported_added->insert(tg.gt_id);
    if (tg.late) {
      const std::optional<size_t> by = removed_by[t] ? removed_by[t] : added_by[t];
      if (by)
        notes->late.push_back({scene, events[*by],
                               std::string("late: its ") +
                                   (removed_by[t] ? "removal" : "addition") +
                                   " was there to see in pass " + tg.reference_session,
                               tg.gt_id, tg.visible_fraction});
      if (removed_by[t]) {
        ++c.removed_late;
        ++c.removed_events_true;
      }
      if (added_by[t]) {
        ++c.added_late;
        ++c.added_events_true;
      }
      if (returned_by[t]) ++c.returned_on_removed;  // late targets of a return: object gone
      continue;
    }
    const bool unobservable = visibilityBucket(tg.visible_fraction) == kUnobservable;
    const int row = static_cast<int>(tg.truth);
    int predicted = 0;
    switch (tg.truth) {
      case TruthClass::kNoChange:
        ++c.no_change;
        if (removed_by[t]) {
          predicted = 1;
          ++c.false_removed_on_present;
          if (unobservable) ++c.false_alarms_unobservable;
          const bool corrected =
              returned_by[t] && events[*returned_by[t]].utime >= events[*removed_by[t]].utime;
          if (corrected) ++c.false_removed_corrected;
          notes->false_alarms.push_back({scene, events[*removed_by[t]],
                                         corrected ? "REMOVED on a present object, corrected "
                                                     "by a later RETURNED"
                                                   : "REMOVED on a present object",
                                         tg.gt_id, tg.visible_fraction});
        } else {
          ++c.no_change_kept;
          if (added_by[t]) predicted = 2;
        }
        if (added_by[t]) ++c.false_added_on_present;
        if (returned_by[t]) ++c.returned_on_present;
        break;
      case TruthClass::kRemoved: {
        ++c.removed;
        const int bucket = visibilityBucket(tg.visible_fraction);
        ++c.removed_by_visibility[bucket];
        if (returned_by[t]) ++c.returned_on_removed;
        const bool seen_by_both =
            bucket == kObserved && visibilityBucket(tg.reference_visible_fraction) == kObserved;
        if (seen_by_both) {
          ++c.removed_observed_both;
          if (removed_by[t]) ++c.removed_observed_both_detected;
        }
        ObjectHolders held;
        if (holders && bucket == kObserved) {
          auto it = holders->find(tg.gt_id);
          if (it != holders->end()) held = it->second;
          // A removal the detector reported had something to check, whatever the coverage
          // rule says (a part split off an instance that held a strip of it).
          if (held.covering.empty() && !removed_by[t]) {
            ++c.removed_observed_unmonitored;
            if (!held.tentative.empty()) ++c.removed_observed_only_tentative;
          } else {
            ++c.removed_observed_monitored;
            if (removed_by[t]) ++c.removed_observed_monitored_detected;
          }
        }
        if (!removed_by[t] && bucket == kObserved)
          notes->missed.push_back({scene, session.session_id, tg.gt_id, tg.category, "removed",
                                   tg.visible_fraction, tg.reference_visible_fraction,
                                   boxCentre(tg.box), holders != nullptr, held});
        if (!removed_by[t]) break;
        predicted = 1;
        ++c.removed_detected;
        ++c.removed_detected_by_visibility[bucket];
        ++c.removed_events_true;
        if (unobservable) ++c.false_alarms_unobservable;
        const ChangeEvent& ev = events[*removed_by[t]];
        if (tg.first_observed_utime)
          c.latency_us.push_back(static_cast<double>(ev.utime - *tg.first_observed_utime));
        if (session.frame_period_us > 0) {
          const double event_frame =
              std::llround(static_cast<double>(ev.utime - session.first_utime) /
                           static_cast<double>(session.frame_period_us));
          if (tg.first_observed_frame)
            c.latency_frames.push_back(event_frame - *tg.first_observed_frame);
          else if (tg.first_observed_utime)
            c.latency_frames.push_back(
                std::llround(static_cast<double>(ev.utime - *tg.first_observed_utime) /
                             static_cast<double>(session.frame_period_us)));
        }
        break;
      }
      case TruthClass::kAdded: {
        ++c.added;
        const int bucket = visibilityBucket(tg.visible_fraction);
        ++c.added_by_visibility[bucket];
        if (!added_by[t] && bucket == kObserved)
          notes->missed.push_back({scene,
                                   session.session_id,
                                   tg.gt_id,
                                   tg.category,
                                   "added",
                                   tg.visible_fraction,
                                   tg.reference_visible_fraction,
                                   boxCentre(tg.box),
                                   false,
                                   {}});
        if (added_by[t]) {
          predicted = 2;
          ++c.added_detected;
          ++c.added_detected_by_visibility[bucket];
          ++c.added_events_true;
        }
        break;
      }
    }
    ++c.confusion[row][predicted];
  }
  c.moved_objects = static_cast<int>(moved_ids.size());
  return ps;
}

}  // namespace

SceneScore scoreScene(const GroundTruth& gt, const std::vector<ChangeEvent>& events_in,
                      const std::string& scene_name, const MatchParams& params,
                      const MonitoredMap* monitored) {
  std::vector<ChangeEvent> events = events_in;
  std::stable_sort(events.begin(), events.end(), [](const ChangeEvent& a, const ChangeEvent& b) {
    return std::tie(a.utime, a.event_seq) < std::tie(b.utime, b.event_seq);
  });
  SceneScore scene;
  scene.scene = scene_name;
  std::map<std::string, size_t> later_index;
  for (size_t i = 1; i < gt.sessions.size(); ++i) later_index[gt.sessions[i].session_id] = i;

  std::vector<std::vector<ChangeEvent>> by_session(gt.sessions.size());
  ChangeCounts unscored;
  for (const ChangeEvent& e : events) {
    auto it = later_index.find(e.session_id);
    if (it != later_index.end()) {
      by_session[it->second].push_back(e);
      continue;
    }
    countKind(&unscored, e.kind);
    countUnmatched(&unscored, e.kind);
    const bool reference = !gt.sessions.empty() && e.session_id == gt.sessions[0].session_id;
    scene.unmatched.push_back({scene_name,
                               e,
                               reference ? "event in the reference pass (nothing to compare)"
                                         : "session '" + e.session_id + "' not in the ground truth",
                               {},
                               0});
  }
  // Objects whose removal (addition) an event has reported since they were last present
  // (absent): their change is no longer late news.
  std::set<int32_t> reported_removed, reported_added;
  for (size_t i = 1; i < gt.sessions.size(); ++i) {
    for (const GroundTruthObject& o : gt.objects)
      (presentIn(o, gt.sessions[i - 1].session_id) ? reported_removed : reported_added)
          .erase(o.gt_id);
    std::map<int32_t, ObjectHolders> holders;
    const bool monitored_here = monitored && monitored->session == gt.sessions[i].session_id;
    if (monitored_here) holders = objectHolders(gt, gt.sessions[i - 1].session_id, *monitored);
    scene.pairs.push_back(scorePair(gt, i, by_session[i], scene_name, params,
                                    monitored_here ? &holders : nullptr, &reported_removed,
                                    &reported_added, &scene));
    scene.counts.add(scene.pairs.back().counts);
  }
  scene.counts.add(unscored);
  return scene;
}

EvaluationReport makeReport(std::vector<SceneScore> scenes) {
  EvaluationReport report;
  report.scenes = std::move(scenes);
  for (const SceneScore& s : report.scenes) report.totals.add(s.counts);
  return report;
}

}  // namespace changemon::eval
