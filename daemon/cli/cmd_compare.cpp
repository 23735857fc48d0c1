// `changemon compare`: the paper's two-scan experiment. Integrates scan A (the reference pass),
// then scan B as fresh observations with the detection loop running on every frame, and prints
// one row per confirmed instance (id, class, decision, confidence, coverage) for the chosen
// detector(s); with ground truth, the class-wise recall table of `changemon eval`.
//
// Inputs: --before A --after B (each a scan folder or an LCM log); a single --before LOG whose
// frames hold several sessions (the first session is A, the later ones B); or --scene DIR, a
// simulator output directory (DIR/scan.lcmlog, or DIR/t0, DIR/t1, ...; its ground_truth.json is
// used unless --ground-truth says otherwise).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "daemon/cli/command.h"
#include "daemon/config/config_options.h"
#include "daemon/lcm/scan_source.h"
#include "daemon/util/arg_parser.h"
#include "detection/detection_loop.h"
#include "detection/evaluation/change_metrics.h"
#include "detection/evaluation/eval_report.h"
#include "detection/evaluation/monitored_map.h"
#include "detection/io/event_json.h"
#include "mapping/core/frame_decoder.h"
#include "mapping/integration/labelled_map.h"
#include "mapping/simulation/association_oracle.h"
#include "mapping/simulation/ground_truth.h"
#include "mapping/simulation/instance_metrics.h"

namespace changemon::cli {
namespace {

namespace fs = std::filesystem;
constexpr const char* kProgram = "changemon compare";

// One input scan, and which of its frames belong to the "after" part.
struct ScanPart {
  std::unique_ptr<ScanReader> reader;
  std::string path;
};

struct Totals {
  int64_t frames = 0, rejected = 0;
  int64_t before_frames = 0, after_frames = 0;
  std::string before_session, after_sessions;
};

void writeEvents(const std::string& path, const std::vector<ChangeEvent>& events) {
  if (path.empty()) return;
  std::error_code ec;
  if (fs::path(path).has_parent_path()) fs::create_directories(fs::path(path).parent_path(), ec);
  std::ofstream out(path, std::ios::trunc);
  if (!out) throw std::runtime_error(path + ": cannot open for writing");
  for (const ChangeEvent& e : events) out << eventToJsonLine(e) << "\n";
  out.flush();
  if (!out) throw std::runtime_error(path + ": write failed");
}

// The map's confirmed instances as instances.json (nothing without a path).
void writeInstances(const std::string& path, const LabelledMap& map) {
  if (path.empty()) return;
  std::ofstream out(path, std::ios::trunc);
  out << instancesToJson(map.registry().infos(true)) << "\n";
  if (!out) throw std::runtime_error(path + ": write failed");
}

// The instances, confirmed and tentative, with their footprints as `session` begins, for
// `changemon eval` (detection/evaluation/monitored_map.h).
void writeMonitored(const std::string& path, const LabelledMap& map, const std::string& session) {
  if (path.empty()) return;
  const InstanceRegistry& registry = map.registry();
  eval::MonitoredMap monitored;
  monitored.session = session;
  monitored.resolution = map.config().resolution;
  for (const InstanceInfo& info : registry.infos(false)) {
    eval::MonitoredInstance m;
    m.info = info;
    const auto* rec = registry.instance(static_cast<uint32_t>(info.id));
    if (rec)
      for (const auto& key : rec->footprint) m.voxel_centers.push_back(registry.voxelCenter(key));
    monitored.instances.push_back(std::move(m));
  }
  std::ofstream out(path, std::ios::trunc);
  out << eval::monitoredMapToJson(monitored) << "\n";
  if (!out) throw std::runtime_error(path + ": write failed");
}

std::string visibilityDecision(const InstanceDecisionStatus& s) {
  if (s.state == MonitoredState::kRemoved) return "removed";
  if (s.added) return "added";
  if (s.state == MonitoredState::kUnverified) return "unverified";
  return "no change";
}

void printInstanceTable(const LabelledMap& map, const DetectionLoop& loop) {
  const VisibilityDetector* vis = loop.visibility();
  const KnnChangeClassifier* knn = loop.knn();
  std::map<int64_t, KnnChangeClassifier::Decision> knn_rows;
  if (knn)
    for (const auto& d : knn->decisions()) knn_rows[d.id] = d;
  std::printf("%6s  %-12s", "id", "class");
  if (vis) std::printf("  %-11s %10s %8s %6s", "visibility", "P(absent)", "coverage", "seen");
  if (knn) std::printf("  %-10s %8s %8s", "knn", "ratio", "fresh");
  std::printf("\n");
  for (const InstanceInfo& info : map.registry().infos(true)) {
    std::printf("%6lld  %-12s", static_cast<long long>(info.id), info.category.c_str());
    if (vis) {
      auto s = vis->status(info.id);
      if (s)
        std::printf("  %-11s %10.3f %8.2f %6d", visibilityDecision(*s).c_str(), s->confidence,
                    s->coverage, s->supported_frames);
      else
        std::printf("  %-11s %10s %8s %6s", "-", "-", "-", "-");
    }
    if (knn) {
      auto it = knn_rows.find(info.id);
      if (it != knn_rows.end() && it->second.evaluated) {
        const auto& d = it->second;
        const char* decision = d.added ? "added" : d.removed ? "removed" : "no change";
        std::printf("  %-10s %8.3f %8lld", decision, d.last.ratio,
                    static_cast<long long>(d.last.fresh_points));
      } else {
        std::printf("  %-10s %8s %8s", "-", "-", "-");
      }
    }
    std::printf("\n");
  }
}

void printScore(const char* title, const GroundTruth& gt, const std::vector<ChangeEvent>& events,
                const std::string& scene) {
  eval::EvaluationReport report = eval::makeReport({eval::scoreScene(gt, events, scene)});
  std::printf("\n== %s ==\n%s", title, eval::reportToTable(report).c_str());
}

int run(int argc, char** argv) {
  std::string before, after, scene, format = "auto", detector, ground_truth, events_out,
                                    knn_events_out, instances_out, monitored_out;
  bool quiet = false, oracle = false;
  ConfigOptions config_options;
  ArgParser args(kProgram,
                 "Integrates scan A, then scan B as fresh observations with change detection "
                 "running, and prints each instance's decision (and recalls against ground "
                 "truth).");
  args.option("before", "SCAN", "reference scan A (folder or LCM log; a log may hold A and B)",
              &before);
  args.option("after", "SCAN", "later scan B", &after);
  args.option("scene", "DIR",
              "simulator output: DIR/scan.lcmlog or DIR/t0, DIR/t1, ...; DIR/ground_truth.json",
              &scene);
  args.option("format", "FMT", "arkit, frames, lcmlog or auto (default auto)", &format);
  args.option("detector", "NAME",
              "visibility, knn or both (default: the config's detection.detector)", &detector);
  args.option("ground-truth", "FILE", "ground_truth.json: print the recall table", &ground_truth);
  args.option("events-out", "FILE",
              "write the events as JSON lines (the visibility detector's with --detector both)",
              &events_out);
  args.option("knn-events-out", "FILE", "with --detector both: the knn events as JSON lines",
              &knn_events_out);
  args.option("instances-out", "FILE",
              "write the confirmed instances (instances.json form, state from the detector)",
              &instances_out);
  args.option("monitored-out", "FILE",
              "write the instances and their footprints as scan B began, for "
              "`changemon eval` to tell which missed removals the map had an instance for",
              &monitored_out);
  args.flag("association-oracle",
            "with ground truth, for diagnosis: associate each segment with the object the ground "
            "truth says it shows (mapping/simulation/association_oracle.h) instead of by overlap "
            "with the map; everything else, the detectors too, runs as always",
            &oracle);
  args.flag("quiet", "no progress on stderr", &quiet);
  config_options.addTo(args);
  if (auto code = args.parse(argc, argv)) return *code;

  try {
    AppConfig config = config_options.load();
    if (detector.empty()) detector = config.detection.detector;
    if (detector != "visibility" && detector != "knn" && detector != "both")
      throw std::runtime_error("--detector: expected visibility, knn or both, got '" + detector +
                               "'");
    DetectionLoop::Detectors which;
    which.visibility = detector != "knn";
    which.knn = detector != "visibility";
    if (detector != "both") config.detection.detector = detector;

    // Resolve the inputs.
    std::vector<ScanPart> parts;
    ScanOptions options;
    auto open = [&](const std::string& path) {
      ScanPart p;
      p.path = path;
      p.reader = openScan(path, format, options);
      // Folder formats carry no time: continue after the previous part.
      if (!parts.empty() && p.reader->formatName() != "lcmlog") {
        const auto& prev = parts.back().reader;
        RawFrame last = prev->read(prev->size() - 1);
        options.start_utime = last.utime + 1000000;
        p.reader = openScan(path, format, options);
      }
      parts.push_back(std::move(p));
    };
    if (!scene.empty()) {
      if (!before.empty() || !after.empty())
        throw std::runtime_error("--scene: give either --scene or --before/--after");
      fs::path dir(scene);
      if (ground_truth.empty() && fs::is_regular_file(dir / "ground_truth.json"))
        ground_truth = (dir / "ground_truth.json").string();
      if (fs::is_regular_file(dir / "scan.lcmlog")) {
        open((dir / "scan.lcmlog").string());
      } else {
        for (int s = 0; fs::is_directory(dir / ("t" + std::to_string(s))); ++s)
          open((dir / ("t" + std::to_string(s))).string());
        if (parts.size() < 2)
          throw std::runtime_error(scene + ": neither scan.lcmlog nor t0 and t1 folders found");
      }
    } else {
      if (before.empty()) throw std::runtime_error("--before: required (or --scene)");
      open(before);
      if (!after.empty()) open(after);
    }
    std::string scene_name =
        !scene.empty() ? fs::path(scene).filename().string() : fs::path(before).filename().string();

    LabelledMap map(config.mapping);
    if (oracle) {
      if (ground_truth.empty())
        throw std::runtime_error(
            "--association-oracle: needs the ground truth (--ground-truth, "
            "or --scene with a ground_truth.json)");
      map.setAssociationOracle(groundTruthAssociationOracle(
          metricObjects(loadGroundTruth(ground_truth)), config.mapping.resolution));
      if (!quiet)
        std::fprintf(stderr,
                     "association: the ground truth's objects (--association-oracle, "
                     "diagnosis)\n");
    }
    DetectionLoop loop(config.detection, &map, which);
    FrameDecoder decoder;
    std::vector<ChangeEvent> vis_events, knn_events;
    Totals totals;
    const bool single_log = parts.size() == 1;
    for (size_t part = 0; part < parts.size(); ++part) {
      const ScanReader& reader = *parts[part].reader;
      for (size_t i = 0; i < reader.size(); ++i) {
        RawFrame raw = reader.read(i);
        DecodeResult decoded = decoder.decode(raw);
        if (!decoded.ok()) {
          ++totals.rejected;
          if (!quiet)
            std::fprintf(stderr, "%s: frame %zu rejected: %s (%s)\n", parts[part].path.c_str(), i,
                         rejectReasonName(decoded.reason), decoded.detail.c_str());
          continue;
        }
        DecodedFrame& frame = *decoded.frame;
        map.alignToMap(&frame);  // before anything uses the pose
        // "Before" is the first part, or the first session of a single log.
        if (totals.before_session.empty()) totals.before_session = frame.session_id;
        bool is_after = single_log ? frame.session_id != totals.before_session : part > 0;
        if (is_after) {
          if (totals.after_frames == 0) {
            // The earlier pass ends here, as the frame's integration would end it: the
            // instances it confirms are monitored from this frame on.
            map.finishPass();
            writeMonitored(monitored_out, map, frame.session_id);
          }
          ++totals.after_frames;
          if (totals.after_sessions.find(frame.session_id) == std::string::npos)
            totals.after_sessions += (totals.after_sessions.empty() ? "" : ",") + frame.session_id;
        } else {
          ++totals.before_frames;
        }
        map.integrate(frame);
        DetectionLoop::Events ev = loop.afterIntegrate(frame);
        vis_events.insert(vis_events.end(), ev.visibility.begin(), ev.visibility.end());
        knn_events.insert(knn_events.end(), ev.knn.begin(), ev.knn.end());
        ++totals.frames;
        if (!quiet && totals.frames % 200 == 0)
          std::fprintf(stderr, "\r%lld frames, %zu instances confirmed",
                       static_cast<long long>(totals.frames), map.registry().confirmedCount());
      }
    }
    // The visits still going on end with the input: parts decided on them, and the k-NN
    // classifier's end-of-session decisions.
    DetectionLoop::Events last = loop.finish();
    vis_events.insert(vis_events.end(), last.visibility.begin(), last.visibility.end());
    knn_events.insert(knn_events.end(), last.knn.begin(), last.knn.end());
    // Numbered as the service numbers what it journals from a fresh state (change_event_t:
    // 1, 2, 3 ...), so an event file from compare reads like the daemon's and no two of its
    // events share an event_seq (a subscriber drops repeats by it).
    for (auto* events : {&vis_events, &knn_events})
      for (size_t i = 0; i < events->size(); ++i) (*events)[i].event_seq = int64_t(i) + 1;
    if (!quiet) std::fprintf(stderr, "\n");
    if (totals.after_frames == 0)
      throw std::runtime_error("no frames after the reference session '" + totals.before_session +
                               "': give --after, or a log holding two sessions");

    std::printf(
        "before: session %s, %lld frames; after: session %s, %lld frames (%lld while its "
        "registration settled, no evidence); %lld rejected; frames of either repeating their "
        "rig's last view (no evidence): %lld\n",
        totals.before_session.c_str(), static_cast<long long>(totals.before_frames),
        totals.after_sessions.c_str(), static_cast<long long>(totals.after_frames),
        static_cast<long long>(loop.unsettledFrames()), static_cast<long long>(totals.rejected),
        static_cast<long long>(loop.repeatedViewFrames()));
    std::printf("%zu confirmed instances; events: ", map.registry().confirmedCount());
    if (which.visibility) std::printf("visibility %zu ", vis_events.size());
    if (which.knn) std::printf("knn %zu", knn_events.size());
    std::printf("\n\n");
    printInstanceTable(map, loop);

    if (detector == "knn") {
      writeEvents(events_out, knn_events);
    } else {
      writeEvents(events_out, vis_events);
      writeEvents(knn_events_out, knn_events);
    }
    writeInstances(instances_out, map);
    if (!ground_truth.empty()) {
      GroundTruth gt = loadGroundTruth(ground_truth);
      if (which.visibility) printScore("visibility detector", gt, vis_events, scene_name);
      if (which.knn) printScore("knn classifier (paper, §3.4)", gt, knn_events, scene_name);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
    return 1;
  }
  return 0;
}

}  // namespace

CHANGEMON_COMMAND("compare", "integrate scan A, then B with change detection; per-instance table",
                  run);

}  // namespace changemon::cli
