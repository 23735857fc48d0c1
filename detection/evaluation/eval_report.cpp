#include "detection/evaluation/eval_report.h"

#include <cstdarg>
#include <cstdio>
#include <string>

#include "mapping/io/json_writer.h"

namespace changemon::eval {

namespace {

const char* const kTruthRows[] = {"no_change", "removed", "added"};
const char* const kPredictedColumns[] = {"none", "removed", "added"};

JsonWriter& optionalField(JsonWriter& w, const char* key, const std::optional<double>& v) {
  w.key(key);
  return v ? w.value(*v) : w.null();
}

void writeByVisibility(JsonWriter& w, const char* key, const std::array<int, 3>& objects,
                       const std::array<int, 3>& detected,
                       const std::array<std::optional<double>, 3>& recall) {
  w.key(key).beginObject();
  for (int b = 0; b < 3; ++b) {
    w.key(visibilityBucketName(b)).beginObject();
    w.field("objects", objects[b]);
    w.field("detected", detected[b]);
    optionalField(w, "recall", recall[b]);
    w.endObject();
  }
  w.endObject();
}

void writeScoreFields(JsonWriter& w, const ChangeCounts& c) {
  const ChangeRates r = ratesOf(c);
  w.field("pairs", c.pairs);
  w.field("objects", c.objects);
  w.field("no_change_objects", c.no_change);
  w.field("removed_objects", c.removed);
  w.field("added_objects", c.added);
  w.field("moved_objects", c.moved_objects);
  optionalField(w, "recall_no_change", r.recall_no_change);
  optionalField(w, "recall_removed", r.recall_removed);
  optionalField(w, "recall_removed_observed", r.recall_removed_by_visibility[kObserved]);
  optionalField(w, "recall_added", r.recall_added);
  optionalField(w, "recall_added_observed", r.recall_added_by_visibility[kObserved]);
  optionalField(w, "precision_removed", r.precision_removed);
  optionalField(w, "precision_added", r.precision_added);
  optionalField(w, "f1_removed", r.f1_removed);
  optionalField(w, "f1_added", r.f1_added);
  writeByVisibility(w, "recall_removed_by_visibility", c.removed_by_visibility,
                    c.removed_detected_by_visibility, r.recall_removed_by_visibility);
  writeByVisibility(w, "recall_added_by_visibility", c.added_by_visibility,
                    c.added_detected_by_visibility, r.recall_added_by_visibility);
  w.field("monitored_pairs", c.monitored_pairs);
  w.field("removed_observed_monitored", c.removed_observed_monitored);
  w.field("removed_observed_monitored_detected", c.removed_observed_monitored_detected);
  w.field("removed_observed_unmonitored", c.removed_observed_unmonitored);
  w.field("removed_observed_only_tentative", c.removed_observed_only_tentative);
  optionalField(w, "recall_removed_observed_monitored", r.recall_removed_observed_monitored);
  w.field("removed_observed_both", c.removed_observed_both);
  w.field("removed_observed_both_detected", c.removed_observed_both_detected);
  optionalField(w, "recall_removed_observed_both", r.recall_removed_observed_both);
  w.field("removed_detected", c.removed_detected);
  w.field("added_detected", c.added_detected);
  w.field("no_change_kept", c.no_change_kept);
  w.field("removed_events", c.removed_events);
  w.field("removed_events_true", c.removed_events_true);
  w.field("added_events", c.added_events);
  w.field("added_events_true", c.added_events_true);
  w.field("returned_events", c.returned_events);
  w.field("false_alarms_present", c.false_removed_on_present);
  w.field("false_alarms_corrected", c.false_removed_corrected);
  w.field("false_added_on_present", c.false_added_on_present);
  w.field("returned_on_present", c.returned_on_present);
  w.field("returned_on_removed", c.returned_on_removed);
  w.field("false_alarms_unobservable", c.false_alarms_unobservable);
  w.field("removed_late", c.removed_late);
  w.field("added_late", c.added_late);
  w.field("unmatched_events", c.unmatchedEvents());
  w.field("unmatched_removed", c.unmatched_removed);
  w.field("unmatched_added", c.unmatched_added);
  w.field("unmatched_returned", c.unmatched_returned);
  w.field("latency_count", static_cast<int64_t>(c.latency_us.size()));
  w.field("latency_frames_count", static_cast<int64_t>(c.latency_frames.size()));
  optionalField(w, "latency_frames_median", r.latency_frames_median);
  optionalField(w, "latency_frames_p90", r.latency_frames_p90);
  optionalField(w, "latency_ms_median", r.latency_ms_median);
  optionalField(w, "latency_ms_p90", r.latency_ms_p90);
  w.key("confusion").beginObject();
  w.key("rows").beginArray();
  for (const char* row : kTruthRows) w.value(row);
  w.endArray();
  w.key("columns").beginArray();
  for (const char* col : kPredictedColumns) w.value(col);
  w.endArray();
  w.key("counts").beginArray();
  for (const auto& row : c.confusion) {
    w.beginArray();
    for (int n : row) w.value(n);
    w.endArray();
  }
  w.endArray();
  w.endObject();
}

void writeEvent(JsonWriter& w, const ChangeEvent& e) {
  w.beginObject();
  w.field("session_id", e.session_id).field("event_seq", e.event_seq).field("utime", e.utime);
  w.field("kind", changeKindName(e.kind)).field("category", e.category);
  w.field("instance_id", e.instance_id);
  w.key("bbox_min").beginArray().value(e.bbox_min[0]).value(e.bbox_min[1]).value(e.bbox_min[2]);
  w.endArray();
  w.key("bbox_max").beginArray().value(e.bbox_max[0]).value(e.bbox_max[1]).value(e.bbox_max[2]);
  w.endArray();
  w.endObject();
}

void writeNotes(JsonWriter& w, const char* key, const EvaluationReport& report,
                std::vector<NotedEvent> SceneScore::*notes) {
  w.key(key).beginArray();
  for (const SceneScore& s : report.scenes) {
    for (const NotedEvent& n : s.*notes) {
      w.beginObject().field("scene", n.scene).field("reason", n.reason);
      if (n.gt_id) w.field("gt_id", *n.gt_id).field("visible_fraction", n.visible_fraction);
      w.key("event");
      writeEvent(w, n.event);
      w.endObject();
    }
  }
  w.endArray();
}

void appendf(std::string* out, const char* fmt, ...) __attribute__((format(printf, 2, 3)));
void appendf(std::string* out, const char* fmt, ...) {
  char buf[512];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  *out += buf;
}

std::string fmt(const std::optional<double>& v, const char* format = "%.3f") {
  if (!v) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, format, *v);
  return buf;
}

void appendSummaryRow(std::string* out, const std::string& name, const std::string& pair,
                      const ChangeCounts& c) {
  const ChangeRates r = ratesOf(c);
  appendf(out, "  %-22s %-10s %7d %7s %7s %7s %8s %8s %7d %9d\n", name.c_str(), pair.c_str(),
          c.objects, fmt(r.recall_no_change).c_str(), fmt(r.recall_removed).c_str(),
          fmt(r.recall_added).c_str(), fmt(r.precision_removed).c_str(),
          fmt(r.precision_added).c_str(), c.false_alarms_unobservable, c.unmatchedEvents());
}

void appendEventRow(std::string* out, const NotedEvent& n) {
  const ChangeEvent& e = n.event;
  appendf(out, "  %-18s %-8s %5lld %16lld  %-8s %-11s %8lld  (%.2f, %.2f, %.2f)  %s\n",
          n.scene.c_str(), e.session_id.c_str(), static_cast<long long>(e.event_seq),
          static_cast<long long>(e.utime), changeKindName(e.kind), e.category.c_str(),
          static_cast<long long>(e.instance_id), 0.5 * (e.bbox_min[0] + e.bbox_max[0]),
          0.5 * (e.bbox_min[1] + e.bbox_max[1]), 0.5 * (e.bbox_min[2] + e.bbox_max[2]),
          n.reason.c_str());
}

}  // namespace

std::string reportToJson(const EvaluationReport& report) {
  JsonWriter w(/*pretty=*/true);
  w.beginObject();
  writeScoreFields(w, report.totals);
  w.field("scene_count", static_cast<int64_t>(report.scenes.size()));
  w.key("scenes").beginArray();
  for (const SceneScore& s : report.scenes) {
    w.beginObject().field("scene", s.scene);
    writeScoreFields(w, s.counts);
    w.key("pass_pairs").beginArray();
    for (const PairScore& p : s.pairs) {
      w.beginObject().field("reference_session", p.reference_session).field("session", p.session);
      writeScoreFields(w, p.counts);
      w.endObject();
    }
    w.endArray();
    w.endObject();
  }
  w.endArray();
  writeNotes(w, "unmatched", report, &SceneScore::unmatched);
  writeNotes(w, "false_alarms", report, &SceneScore::false_alarms);
  writeNotes(w, "late", report, &SceneScore::late);
  w.endObject();
  return w.str() + "\n";
}

std::string reportToTable(const EvaluationReport& report) {
  const ChangeCounts& c = report.totals;
  const ChangeRates r = ratesOf(c);
  std::string out;
  appendf(&out, "Scenes: %zu, pass pairs: %d, monitored objects: %d (%d moved)\n\n",
          report.scenes.size(), c.pairs, c.objects, c.moved_objects);

  out += "Class-wise recall (layout of the paper's Table 4)\n";
  appendf(&out, "  %-10s %10s %10s %10s\n", "", "no change", "removed", "added");
  appendf(&out, "  %-10s %10d %10d %10d\n", "objects", c.no_change, c.removed, c.added);
  appendf(&out, "  %-10s %10d %10d %10d\n", "correct", c.no_change_kept, c.removed_detected,
          c.added_detected);
  appendf(&out, "  %-10s %10s %10s %10s\n\n", "recall", fmt(r.recall_no_change).c_str(),
          fmt(r.recall_removed).c_str(), fmt(r.recall_added).c_str());

  appendf(&out, "  %-10s %7s %7s %10s %8s %8s\n", "", "events", "true", "precision", "recall",
          "F1");
  appendf(&out, "  %-10s %7d %7d %10s %8s %8s\n", "removed", c.removed_events,
          c.removed_events_true, fmt(r.precision_removed).c_str(), fmt(r.recall_removed).c_str(),
          fmt(r.f1_removed).c_str());
  appendf(&out, "  %-10s %7d %7d %10s %8s %8s\n\n", "added", c.added_events, c.added_events_true,
          fmt(r.precision_added).c_str(), fmt(r.recall_added).c_str(), fmt(r.f1_added).c_str());

  out += "Recall by the later pass's visible fraction (detected / objects)\n";
  appendf(&out, "  %-22s %-20s %s\n", "", "removed", "added");
  const char* const bucket_labels[] = {">= 0.5 (observed)", "0.1-0.5 (partial)",
                                       "< 0.1 (unobservable)"};
  for (int b = 0; b < 3; ++b) {
    const std::string removed = std::to_string(c.removed_detected_by_visibility[b]) + " / " +
                                std::to_string(c.removed_by_visibility[b]) + " " +
                                fmt(r.recall_removed_by_visibility[b]);
    const std::string added = std::to_string(c.added_detected_by_visibility[b]) + " / " +
                              std::to_string(c.added_by_visibility[b]) + " " +
                              fmt(r.recall_added_by_visibility[b]);
    appendf(&out, "  %-22s %-20s %s\n", bucket_labels[b], removed.c_str(), added.c_str());
  }
  {
    // Over the removals the pass before showed too: the rest it barely saw, and the map often
    // holds no instance of them.
    const std::string both = std::to_string(c.removed_observed_both_detected) + " / " +
                             std::to_string(c.removed_observed_both) + " " +
                             fmt(r.recall_removed_observed_both);
    appendf(&out, "  %-22s %-20s (the pass before also saw >= 0.5 of it)\n",
            ">= 0.5, in both passes", both.c_str());
  }
  if (c.monitored_pairs > 0) {
    // Over the removals the map held in an instance; the rest had none for the detector.
    const std::string monitored = std::to_string(c.removed_observed_monitored_detected) + " / " +
                                  std::to_string(c.removed_observed_monitored) + " " +
                                  fmt(r.recall_removed_observed_monitored);
    appendf(&out,
            "  %-22s %-20s (%d observed removals had no instance, %d of them a tentative one; "
            "%d of %d pairs)\n",
            ">= 0.5, monitored", monitored.c_str(), c.removed_observed_unmonitored,
            c.removed_observed_only_tentative, c.monitored_pairs, c.pairs);
  }
  out += "\n";

  out += "False alarms\n";
  appendf(&out, "  %-34s %5d  (%d corrected by a later RETURNED; still false alarms)\n",
          "REMOVED on present objects", c.false_removed_on_present, c.false_removed_corrected);
  appendf(&out, "  %-34s %5d  (REMOVED with visible fraction < 0.1; must be 0)\n", "unobservable",
          c.false_alarms_unobservable);
  appendf(&out, "  %-34s %5d\n", "ADDED on present objects", c.false_added_on_present);
  appendf(&out, "  %-34s %5d  (%d on present objects, %d on removed objects, %d unmatched)\n\n",
          "RETURNED events", c.returned_events, c.returned_on_present, c.returned_on_removed,
          c.unmatched_returned);
  if (c.removed_late + c.added_late > 0)
    appendf(&out, "Late events: REMOVED %d, ADDED %d (true, listed below)\n\n", c.removed_late,
            c.added_late);

  appendf(&out, "Detection latency of true removals (%zu timed)\n", c.latency_us.size());
  appendf(&out, "  %-12s median %-10s p90 %s\n", "frames",
          fmt(r.latency_frames_median, "%.1f").c_str(), fmt(r.latency_frames_p90, "%.1f").c_str());
  appendf(&out, "  %-12s median %-10s p90 %s\n\n", "sensor ms",
          fmt(r.latency_ms_median, "%.1f").c_str(), fmt(r.latency_ms_p90, "%.1f").c_str());

  out += "Confusion matrix (rows truth, columns predicted)\n";
  appendf(&out, "  %-10s %8s %8s %8s\n", "", kPredictedColumns[0], kPredictedColumns[1],
          kPredictedColumns[2]);
  for (int row = 0; row < 3; ++row)
    appendf(&out, "  %-10s %8d %8d %8d\n", kTruthRows[row], c.confusion[row][0],
            c.confusion[row][1], c.confusion[row][2]);
  out += "\n";

  if (report.scenes.size() > 1 || c.pairs > 1) {
    out += "Per scene and pass pair\n";
    appendf(&out, "  %-22s %-10s %7s %7s %7s %7s %8s %8s %7s %9s\n", "scene", "pass", "objects",
            "rec.nc", "rec.rem", "rec.add", "prec.rem", "prec.add", "unobsFA", "unmatched");
    for (const SceneScore& s : report.scenes) {
      for (const PairScore& p : s.pairs)
        appendSummaryRow(&out, s.scene, p.reference_session + "->" + p.session, p.counts);
      if (s.pairs.size() > 1) appendSummaryRow(&out, s.scene, "all", s.counts);
    }
    out += "\n";
  }

  size_t n_false = 0, n_unmatched = 0;
  for (const SceneScore& s : report.scenes) {
    n_false += s.false_alarms.size();
    n_unmatched += s.unmatched.size();
  }
  const char* event_header = "  %-18s %-8s %5s %16s  %-8s %-11s %8s  %s\n";
  appendf(&out, "REMOVED events on present objects: %zu\n", n_false);
  if (n_false) {
    appendf(&out, event_header, "scene", "session", "seq", "utime", "kind", "category", "instance",
            "centre, why");
    for (const SceneScore& s : report.scenes)
      for (const NotedEvent& n : s.false_alarms) appendEventRow(&out, n);
  }
  size_t n_missed = 0;
  for (const SceneScore& s : report.scenes) n_missed += s.missed.size();
  appendf(&out,
          "Changes the later pass saw (visible fraction >= 0.5) that no event reported: %zu\n",
          n_missed);
  if (n_missed) {
    appendf(&out, "  %-18s %-8s %6s  %-8s %-11s %7s %7s  %-20s %s\n", "scene", "session", "object",
            "truth", "category", "visible", "before", "centre", "held by");
    for (const SceneScore& s : report.scenes)
      for (const MissedChange& m : s.missed) {
        std::string by = m.monitored_known ? "" : "-";  // additions are never "known"
        for (int64_t id : m.holders.covering) by += (by.empty() ? "" : ",") + std::to_string(id);
        if (m.monitored_known && m.holders.covering.empty()) {
          // The map's miss: say where the object's voxels went.
          by = "no instance";
          if (!m.holders.partial.empty()) {
            const auto& p = m.holders.partial.front();
            by += " (" + std::to_string(p.voxels_in) + " voxels in " + std::to_string(p.id) +
                  " of " + std::to_string(p.voxels) + ")";
          }
          if (!m.holders.tentative.empty()) {
            const auto& t = m.holders.tentative.front();
            by += "; tentative " + std::to_string(t.id) + " (" + std::to_string(t.points_seen) +
                  " points, " + std::to_string(t.frames_seen) + " frames)";
          }
        }
        char centre[64];
        std::snprintf(centre, sizeof centre, "(%.2f, %.2f, %.2f)", m.centre[0], m.centre[1],
                      m.centre[2]);
        appendf(&out, "  %-18s %-8s %6d  %-8s %-11s %7.2f %7.2f  %-20s %s\n", m.scene.c_str(),
                m.session.c_str(), m.gt_id, m.truth.c_str(), m.category.c_str(), m.visible_fraction,
                m.reference_visible_fraction, centre, by.c_str());
      }
  }
  appendf(&out, "Events that match nothing: %zu\n", n_unmatched);
  if (n_unmatched) {
    appendf(&out, event_header, "scene", "session", "seq", "utime", "kind", "category", "instance",
            "centre, why");
    for (const SceneScore& s : report.scenes)
      for (const NotedEvent& n : s.unmatched) appendEventRow(&out, n);
  }
  size_t n_late = 0;
  for (const SceneScore& s : report.scenes) n_late += s.late.size();
  if (n_late) {  // only with more than two passes
    appendf(&out,
            "Late events (true; a change of an earlier pass that no event had reported): %zu\n",
            n_late);
    appendf(&out, event_header, "scene", "session", "seq", "utime", "kind", "category", "instance",
            "centre, why");
    for (const SceneScore& s : report.scenes)
      for (const NotedEvent& n : s.late) appendEventRow(&out, n);
  }
  return out;
}

}  // namespace changemon::eval
