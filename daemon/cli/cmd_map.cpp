// `changemon map SCAN --format arkit|frames|lcmlog [--state DIR] [--config FILE] [--set k=v]
//  [--ground-truth gt.json [--json] [--scoring per-pass|whole-scan] [--min-observed-points N]
//  [--association-oracle]]`:
// integrates a scan offline into the labelled map, prints the instance table and the integration
// time per frame, optionally continues from and saves to a state directory, and with ground truth
// prints how well the instances match the objects (split-free fraction, over-merge fraction,
// median purity; see instance_metrics.h), with --association-oracle for a map associated by the
// ground truth (a diagnosis, association_oracle.h).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "daemon/cli/command.h"
#include "daemon/config/config_options.h"
#include "daemon/lcm/scan_source.h"
#include "daemon/util/arg_parser.h"
#include "mapping/core/frame_decoder.h"
#include "mapping/core/pose_motion.h"
#include "mapping/integration/labelled_map.h"
#include "mapping/io/map_state.h"
#include "mapping/io/state_store.h"
#include "mapping/simulation/association_oracle.h"
#include "mapping/simulation/instance_metrics.h"

namespace changemon {
namespace {

// CPU time of this thread: on a shared machine wall time also counts other processes' turns.
int64_t threadCpuMicros() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return int64_t(t.tv_sec) * 1000000 + t.tv_nsec / 1000;
}

double percentile(std::vector<int64_t> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t k = std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5));
  return double(v[k]);
}

void printInstanceTable(const std::vector<InstanceInfo>& infos) {
  std::printf("%6s  %-12s %-10s %7s %9s %6s  %-28s %-28s\n", "id", "category", "state", "voxels",
              "points", "frames", "bbox_min", "bbox_max");
  for (const auto& i : infos)
    std::printf("%6lld  %-12s %-10s %7d %9lld %6d  (%7.3f %7.3f %7.3f)   (%7.3f %7.3f %7.3f)\n",
                static_cast<long long>(i.id), i.category.c_str(), instanceStateName(i.state),
                i.voxel_count, static_cast<long long>(i.points_seen), i.frames_seen, i.bbox_min[0],
                i.bbox_min[1], i.bbox_min[2], i.bbox_max[0], i.bbox_max[1], i.bbox_max[2]);
}

// Why the scores are what they are: every evaluated object not covered by exactly one
// confirmed instance, with the tentative instances lying on it, and every over-merged instance.
void printExplanation(const InstanceMetrics& m, const InstanceMetrics& tentative,
                      const InstanceRegistry& registry) {
  const auto ids = [](const std::vector<int64_t>& v) {
    std::string s;
    for (int64_t id : v) s += (s.empty() ? "" : ",") + std::to_string(id);
    return s.empty() ? std::string("-") : s;
  };
  const auto points = [&](const std::vector<int64_t>& v) {
    std::string s;
    for (int64_t id : v) {
      const InstanceRecord* rec = registry.instance(uint32_t(id));
      s += (s.empty() ? "" : ",") +
           std::to_string(rec ? int64_t(rec->equivalent_points) : int64_t(0)) + "/" +
           std::to_string(rec ? rec->frames_seen : 0);
    }
    return s.empty() ? std::string("-") : s;
  };
  // The tentative instances on each object, by its index in the objects scored (per pass, the
  // evaluated objects are in pass order, not in the objects' order).
  std::map<size_t, const std::vector<int64_t>*> tentative_on;
  for (const auto& o : tentative.evaluated) tentative_on[o.object] = &o.covering;
  const std::vector<int64_t> none;
  for (const auto& o : m.evaluated) {
    if (o.covering.size() == 1) continue;
    const auto found = tentative_on.find(o.object);
    const auto& t = found != tentative_on.end() ? *found->second : none;
    std::printf(
        "  object %d %-10s %6.0f pts: %s, confirmed [%s], tentative [%s] points/frames [%s]\n",
        o.gt_id, o.category.c_str(), o.observed_points, o.covering.empty() ? "missed" : "split",
        ids(o.covering).c_str(), ids(t).c_str(), points(t).c_str());
    if (o.holders.empty()) continue;
    std::string held;
    for (const auto& h : o.holders)
      held += (held.empty() ? "" : ", ") + std::to_string(h.id) + " (" +
              std::to_string(h.voxels_in) + " of " + std::to_string(h.voxels) + ")";
    std::printf("      confirmed instances with too few of its voxels to cover it: %s\n",
                held.c_str());
  }
  for (const auto& mi : m.over_merged) {
    std::string gts;
    for (size_t k = 0; k < mi.gt_ids.size(); ++k)
      gts += (gts.empty() ? "" : ", ") + std::to_string(mi.gt_ids[k]) + " (" +
             std::to_string(mi.voxels_in[k]) + " voxels)";
    std::printf("  instance %lld (%d voxels) covers objects %s\n", static_cast<long long>(mi.id),
                mi.voxels, gts.c_str());
  }
}

void writeAuditJson(JsonWriter& w, const AssociationAudit& a) {
  w.key("association_audit").beginObject();
  w.field("unnamed", a.unnamed);
  w.field("joined_own", a.joined_own);
  w.field("joined_other_own_in_view", a.joined_other_own_in_view);
  w.field("joined_other_none_in_view", a.joined_other_none_in_view);
  w.field("sat_out", a.sat_out);
  w.field("new_none_in_view", a.new_none_in_view);
  w.field("new_own_taken_by_same", a.new_own_taken_by_same);
  w.field("new_own_taken_by_other", a.new_own_taken_by_other);
  w.field("new_own_vetoed", a.new_own_vetoed);
  w.field("new_own_unmatched", a.new_own_unmatched);
  w.endObject();
}

void printAudit(const AssociationAudit& a) {
  const int64_t joined = a.joined_own + a.joined_other_own_in_view + a.joined_other_none_in_view;
  const int64_t own_in_view =
      a.new_own_taken_by_same + a.new_own_taken_by_other + a.new_own_vetoed + a.new_own_unmatched;
  std::printf(
      "association audit (segments, judged by the ground truth's objects):\n"
      "  %lld joined an instance: %lld their object's, %lld another while theirs was in view, "
      "%lld another\n"
      "  %lld sat the frame out (a claim as strong on a second, cannot-linked instance)\n"
      "  %lld started one: %lld with none of their object in view; %lld with it in view (taken "
      "by a segment of the same object %lld, of another object %lld; vetoed %lld; unmatched "
      "%lld)\n"
      "  %lld showed no object of the ground truth\n",
      static_cast<long long>(joined), static_cast<long long>(a.joined_own),
      static_cast<long long>(a.joined_other_own_in_view),
      static_cast<long long>(a.joined_other_none_in_view), static_cast<long long>(a.sat_out),
      static_cast<long long>(a.new_none_in_view + own_in_view),
      static_cast<long long>(a.new_none_in_view), static_cast<long long>(own_in_view),
      static_cast<long long>(a.new_own_taken_by_same),
      static_cast<long long>(a.new_own_taken_by_other), static_cast<long long>(a.new_own_vetoed),
      static_cast<long long>(a.new_own_unmatched), static_cast<long long>(a.unnamed));
}

int runMap(int argc, char** argv) {
  std::string scan_path, format = "auto", state_dir, gt_path, fps_text, session, rig,
                         min_observed_text;
  bool json = false, tentative = false, quiet = false, explain = false, oracle = false,
       audit = false;
  std::string scoring = "per-pass";
  ConfigOptions config_options;
  ArgParser args("changemon map",
                 "Integrates a scan offline into the labelled map and prints the instance table.");
  args.positional("SCAN", "scan folder (arkit, frames) or LCM log file (lcmlog)", &scan_path);
  args.option("format", "arkit|frames|lcmlog|auto", "scan format (default auto)", &format);
  args.option("state", "DIR",
              "state directory: continue from its newest valid snapshot, save a new one",
              &state_dir);
  args.option("ground-truth", "FILE", "ground_truth.json: score instances against the objects",
              &gt_path);
  args.flag("json", "with --ground-truth: print the scores as one JSON object only", &json);
  args.option("fps", "F", "frame rate of formats without timestamps (default 30)", &fps_text);
  args.option("session", "NAME", "session id of a folder scan (default: the folder's name)",
              &session);
  args.option("rig", "NAME", "rig id of a folder scan (default replay)", &rig);
  args.flag("tentative", "list tentative instances too", &tentative);
  args.flag("explain",
            "with --ground-truth: list each object that is not covered by exactly one confirmed "
            "instance (with the tentative instances on it) and each over-merged instance",
            &explain);
  args.flag("association-oracle",
            "with --ground-truth, for diagnosis: associate each segment with the object the ground "
            "truth says it shows (mapping/simulation/association_oracle.h) instead of by overlap "
            "with the map; everything else runs as always",
            &oracle);
  args.flag("association-audit",
            "with --ground-truth, for diagnosis: count what the association does with each "
            "segment, judged by the object the ground truth says it shows (joined its object's "
            "instance, another, or started one, and why); the map is unchanged",
            &audit);
  args.flag("quiet", "no instance table", &quiet);
  args.option("scoring", "per-pass|whole-scan",
              "with --ground-truth: score each object in the map as it stood at the end of the "
              "last pass it was in, against that pass's objects (per-pass, default), or the final "
              "map against every pass's objects at once (whole-scan)",
              &scoring);
  args.option("min-observed-points", "N",
              "with --ground-truth: score the objects with at least N observed points "
              "(sample-equivalent, as n_discard counts them; default 200, issue 4's). A denser "
              "pass observes each object in more frames: scale N with the frames a pass to score "
              "the same objects",
              &min_observed_text);
  config_options.addTo(args);
  if (auto code = args.parse(argc, argv)) return *code;
  InstanceMetricsParams metric_params;
  if (!min_observed_text.empty()) {
    if (!parseOptionNumber("min-observed-points", min_observed_text,
                           &metric_params.min_observed_points))
      return 2;
    if (!std::isfinite(metric_params.min_observed_points) ||
        metric_params.min_observed_points < 0) {
      std::fprintf(stderr,
                   "changemon map: --min-observed-points must be a finite number, 0 or more, "
                   "not '%s'\n",
                   min_observed_text.c_str());
      return 2;
    }
  }
  if (scoring != "per-pass" && scoring != "whole-scan") {
    std::fprintf(stderr, "changemon map: --scoring must be per-pass or whole-scan, not '%s'\n",
                 scoring.c_str());
    return 2;
  }
  if (json && gt_path.empty()) {
    std::fprintf(stderr, "changemon map: --json needs --ground-truth\n");
    return 2;
  }
  if (oracle && gt_path.empty()) {
    std::fprintf(stderr, "changemon map: --association-oracle needs --ground-truth\n");
    return 2;
  }
  if (audit && gt_path.empty()) {
    std::fprintf(stderr, "changemon map: --association-audit needs --ground-truth\n");
    return 2;
  }
  if (audit && oracle) {
    std::fprintf(stderr,
                 "changemon map: --association-audit judges the map's own association; it "
                 "cannot be combined with --association-oracle\n");
    return 2;
  }
  // A diagnosis map must never become a rig's state: its ids came from the ground truth.
  if (oracle && !state_dir.empty()) {
    std::fprintf(stderr, "changemon map: --association-oracle cannot be combined with --state\n");
    return 2;
  }

  try {
    const AppConfig config = config_options.load();
    ScanOptions scan_options;
    if (!fps_text.empty() && !parseOptionNumber("fps", fps_text, &scan_options.fps)) return 2;
    if (!session.empty()) scan_options.session_id = session;
    if (!rig.empty()) scan_options.rig_id = rig;
    auto scan = openScan(scan_path, format, scan_options);

    std::unique_ptr<LabelledMap> map;
    StateMeta meta;
    if (!state_dir.empty()) {
      StateStore store(state_dir);
      LoadResult loaded = store.loadNewestValid();
      for (const auto& problem : loaded.problems)
        std::fprintf(stderr, "changemon map: skipped %s\n", problem.c_str());
      if (loaded.loaded) {
        map = restoreLabelledMap(config.mapping, loaded.snapshot);
        meta = loaded.snapshot.meta;
        if (!json)
          std::printf("continuing from %s (generation %lld)\n", loaded.path.c_str(),
                      static_cast<long long>(loaded.generation));
      }
    }
    if (!map) map = std::make_unique<LabelledMap>(config.mapping);

    std::vector<MetricObject> objects;
    std::unique_ptr<ObservedPointCounter> counter;
    if (!gt_path.empty()) {
      objects = metricObjects(loadGroundTruth(gt_path));
      counter = std::make_unique<ObservedPointCounter>(&objects, config.mapping.resolution);
      if (oracle)
        map->setAssociationOracle(groundTruthAssociationOracle(objects, config.mapping.resolution));
      if (audit)
        map->setAssociationAudit(groundTruthAssociationOracle(objects, config.mapping.resolution));
    }

    // The map's instances for scoring: confirmed or not, with the last session that saw them.
    const auto metricInstances = [&](bool confirmed) {
      const InstanceRegistry& registry = map->registry();
      std::vector<MetricInstance> out;
      for (const auto& [id, rec] : registry.records()) {
        if (rec.confirmed() != confirmed) continue;
        MetricInstance mi;
        mi.id = id;
        mi.category = registry.category(rec.class_id).name;
        mi.last_session = rec.last_session;
        for (const auto& key : rec.footprint) mi.voxel_centers.push_back(registry.voxelCenter(key));
        out.push_back(std::move(mi));
      }
      return out;
    };
    // Per-pass scoring: the map at the end of each pass, and the pass being integrated.
    const bool per_pass = scoring == "per-pass";
    std::vector<SessionSnapshot> snapshots;
    std::string pass;

    FrameDecoder decoder;
    std::vector<int64_t> cpu_us, total_us, bp_us, dedup_us, assoc_us, tree_us, reg_us, views_us;
    int64_t merges = 0, read_errors = 0, last_utime = 0;
    size_t voxels = 0;
    for (size_t k = 0; k < scan->size(); ++k) {
      RawFrame raw;
      try {
        raw = scan->read(k);
      } catch (const ScanError& e) {
        std::fprintf(stderr, "changemon map: skipped frame %zu: %s\n", k, e.what());
        ++read_errors;
        continue;
      }
      DecodeResult decoded = decoder.decode(raw);
      if (!decoded.ok()) {
        std::fprintf(stderr, "changemon map: rejected %s: %s: %s\n", scan->frameSource(k).c_str(),
                     rejectReasonName(decoded.reason), decoded.detail.c_str());
        continue;
      }
      if (counter && per_pass && decoded.frame->session_id != pass) {
        if (!pass.empty()) {
          map->finishPass();  // before it is scored, as the next frame would end it
          snapshots.push_back({pass, metricInstances(true)});
        }
        pass = decoded.frame->session_id;
      }
      const int64_t cpu0 = threadCpuMicros();
      map->alignToMap(&*decoded.frame);
      const IntegrationResult r = map->integrate(*decoded.frame);
      cpu_us.push_back(threadCpuMicros() - cpu0);
      last_utime = decoded.frame->utime;
      merges += r.merges;
      voxels += r.unique_voxels;
      total_us.push_back(r.timing.total_us);
      bp_us.push_back(r.timing.backproject_us);
      dedup_us.push_back(r.timing.dedup_us);
      assoc_us.push_back(r.timing.associate_us);
      tree_us.push_back(r.timing.tree_us);
      reg_us.push_back(r.timing.registry_us);
      views_us.push_back(r.timing.views_us);
      if (counter) {
        const double weight = 5000.0 / double(std::max<size_t>(1, map->lastPoints().size()));
        // Per pass, a point counts only for the objects of its frame's pass ("": any object).
        for (const FramePoint& p : map->lastPoints()) counter->add(p.position, weight, pass);
      }
    }

    // The scan ended: so did its last pass.
    map->finishPass();
    const auto& registry = map->registry();
    if (!json) {
      if (!quiet) printInstanceTable(registry.infos(!tentative));
      int rejected = 0;
      for (int i = 0; i < int(RejectReason::kCount); ++i)
        rejected += int(decoder.rejectCounts()[i]);
      std::printf(
          "frames: %lld integrated, %d rejected, %lld unreadable; instances: %zu confirmed, %zu "
          "tentative; merges: %lld; unique voxels per frame: %.0f\n",
          static_cast<long long>(decoder.accepted()), rejected, static_cast<long long>(read_errors),
          registry.confirmedCount(), registry.records().size() - registry.confirmedCount(),
          static_cast<long long>(merges),
          total_us.empty() ? 0.0 : double(voxels) / double(total_us.size()));
      std::printf(
          "integration ms/frame: cpu median %.2f, p99 %.2f; wall median %.2f, p99 %.2f (wall "
          "median per stage: back-project %.2f, "
          "dedup %.2f, associate %.2f, tree %.2f, registry %.2f, views %.2f); map %.1f MB, view "
          "history %zu keyframes %.1f MB\n",
          percentile(cpu_us, 0.5) / 1e3, percentile(cpu_us, 0.99) / 1e3,
          percentile(total_us, 0.5) / 1e3, percentile(total_us, 0.99) / 1e3,
          percentile(bp_us, 0.5) / 1e3, percentile(dedup_us, 0.5) / 1e3,
          percentile(assoc_us, 0.5) / 1e3, percentile(tree_us, 0.5) / 1e3,
          percentile(reg_us, 0.5) / 1e3, percentile(views_us, 0.5) / 1e3,
          double(map->tree().memoryUsage()) / 1e6, map->viewHistory().size(),
          double(map->viewHistory().bytes()) / 1e6);
      // Each later pass's correction (a first pass has none): what the aligner moved it by.
      for (const auto& [key, c] : map->aligner().corrections())
        std::printf("registration %s: %.1f mm, %.2f deg over %lld frames%s\n", key.c_str(),
                    c.pose.translation().norm() * 1e3, rotationDeg(c.pose),
                    static_cast<long long>(c.frames), c.converged ? ", fixed" : "");
    }

    if (!gt_path.empty()) {
      if (!pass.empty()) snapshots.push_back({pass, metricInstances(true)});
      InstanceMetricsParams params = metric_params;
      params.voxel = config.mapping.resolution;
      const std::vector<MetricInstance> unconfirmed = metricInstances(false);
      const InstanceMetrics m =
          per_pass ? computeSessionInstanceMetrics(objects, snapshots, params)
                   : computeInstanceMetrics(objects, metricInstances(true), params);
      if (explain && !json)
        printExplanation(m, computeInstanceMetrics(objects, unconfirmed, params), registry);
      if (json) {
        std::printf("%s\n",
                    instanceMetricsJson(m, false, scoring, oracle ? "ground_truth_oracle" : "",
                                        [&](JsonWriter& w) {
                                          if (audit) writeAuditJson(w, map->associationAudit());
                                        })
                        .c_str());
      } else {
        if (oracle)
          std::printf(
              "association: the ground truth's objects (--association-oracle, diagnosis)\n");
        std::printf(
            "ground truth (%s scoring): %d objects evaluated (>= %.0f observed points), %d "
            "confirmed instances\n  split_free_fraction %.3f (%d split, %d missed)\n"
            "  over_merge_fraction %.3f (%d instances)\n  purity_median %.3f\n",
            scoring.c_str(), m.objects_evaluated, params.min_observed_points, m.instances_confirmed,
            m.split_free_fraction, m.objects_split, m.objects_missed, m.over_merge_fraction,
            m.instances_over_merged, m.purity_median);
        if (audit) printAudit(map->associationAudit());
      }
    }

    if (!state_dir.empty()) {
      meta.last_frame_utime = std::max(meta.last_frame_utime, last_utime);
      StateStore store(state_dir);
      const SaveResult saved = store.save(labelledMapSnapshot(*map, meta));
      if (!saved.ok) {
        std::fprintf(stderr, "changemon map: %s\n", saved.error.c_str());
        return 1;
      }
      if (!json)
        std::printf("saved %s (generation %lld, %zu bytes)\n", saved.path.c_str(),
                    static_cast<long long>(saved.generation), saved.bytes);
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "changemon map: %s\n", e.what());
    return 1;
  }
}

}  // namespace
}  // namespace changemon

CHANGEMON_COMMAND("map", "integrate a scan offline into the labelled map and list its instances",
                  changemon::runMap);
