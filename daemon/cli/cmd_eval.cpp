// `changemon eval`: scores change events against a simulated scene's ground truth (or a whole
// benchmark directory of scenes) and prints the recall table, precision/F1, the visibility
// split, latency, the confusion matrix and the events that match nothing; --json prints the
// same as one JSON object. The definitions live in detection/evaluation/change_metrics.h.

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "daemon/cli/command.h"
#include "daemon/lcm/event_message.h"
#include "daemon/util/arg_parser.h"
#include "detection/evaluation/change_metrics.h"
#include "detection/evaluation/eval_report.h"
#include "detection/io/event_json.h"
#include "mapping/simulation/ground_truth.h"

namespace changemon {
namespace {

namespace fs = std::filesystem;

constexpr const char* kGroundTruthFile = "ground_truth.json";
constexpr const char* kEventsJsonl = "events.jsonl";
constexpr const char* kEventsLog = "events.lcmlog";
constexpr const char* kMonitoredJson = "monitored.json";  // compare --monitored-out

// One scene to score: its ground truth and where its events are.
struct SceneInput {
  std::string name;
  std::string ground_truth;
  std::string events_jsonl;  // exactly one of these two
  std::string events_log;
  std::string monitored;  // the map as the later pass began (eval/monitored_map.h)
};

std::vector<ChangeEvent> loadEvents(const SceneInput& s, const std::string& channel) {
  return s.events_jsonl.empty() ? readEventsFromLcmLog(s.events_log, channel)
                                : readEventsJsonl(s.events_jsonl);
}

// The events of a scene directory: <base>/events.jsonl, else <base>/events.lcmlog; and
// <base>/monitored.json when there is one.
void findSceneEvents(const fs::path& base, SceneInput* s) {
  if (fs::is_regular_file(base / kEventsJsonl)) {
    s->events_jsonl = (base / kEventsJsonl).string();
  } else if (fs::is_regular_file(base / kEventsLog)) {
    s->events_log = (base / kEventsLog).string();
  } else {
    throw std::runtime_error("scene " + s->name + ": neither " + (base / kEventsJsonl).string() +
                             " nor " + (base / kEventsLog).string() + " exists");
  }
  if (fs::is_regular_file(base / kMonitoredJson)) s->monitored = (base / kMonitoredJson).string();
}

// A benchmark directory: DIR/ground_truth.json (one scene) or DIR/<scene>/ground_truth.json
// for every scene; events from EVENTS_DIR/<scene>/ (or, without --events-dir, the scene's own
// directory).
std::vector<SceneInput> scenesOfDirectory(const fs::path& dir, const std::string& events_dir) {
  std::vector<SceneInput> scenes;
  auto add = [&](const fs::path& scene_dir, const std::string& name, const fs::path& rel) {
    SceneInput s;
    s.name = name;
    s.ground_truth = (scene_dir / kGroundTruthFile).string();
    findSceneEvents(events_dir.empty() ? scene_dir : fs::path(events_dir) / rel, &s);
    scenes.push_back(s);
  };
  if (fs::is_regular_file(dir / kGroundTruthFile)) {
    add(dir, fs::absolute(dir).lexically_normal().filename().string(), ".");
    return scenes;
  }
  std::vector<fs::path> subdirs;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_directory() && fs::is_regular_file(entry.path() / kGroundTruthFile))
      subdirs.push_back(entry.path());
  std::sort(subdirs.begin(), subdirs.end());  // directory order is not deterministic
  for (const fs::path& p : subdirs) add(p, p.filename().string(), p.filename());
  if (scenes.empty())
    throw std::runtime_error(dir.string() + ": no " + kGroundTruthFile +
                             " in it nor in any of its subdirectories");
  return scenes;
}

int runEval(int argc, char** argv) {
  std::string ground_truth, events, events_log, events_dir, monitored,
      channel = kDefaultEventsChannel;
  std::string min_iou_text, margin_text;
  bool json = false;
  ArgParser args("changemon eval",
                 "Scores change events against ground truth: class-wise recall (paper Table 4),\n"
                 "precision/F1, removed recall by visibility, false alarms on unobservable\n"
                 "objects, detection latency, confusion matrix, unmatched events.\n"
                 "With a directory, scores every scene in it (DIR/<scene>/ground_truth.json,\n"
                 "events from --events-dir/<scene>/events.jsonl or events.lcmlog, else from the\n"
                 "scene's directory) and reports the totals (counts summed, ratios recomputed).");
  args.option("ground-truth", "PATH", "ground_truth.json, or a directory of scenes", &ground_truth);
  args.option("events", "FILE", "events as JSON lines (events.jsonl)", &events);
  args.option("events-log", "FILE", "events as change_event_t messages in an LCM log", &events_log);
  args.option("channel", "NAME", "events channel in --events-log (default CHANGEMON_EVENTS)",
              &channel);
  args.option("events-dir", "DIR",
              "with a directory of scenes: DIR/<scene>/events.jsonl (and monitored.json)",
              &events_dir);
  args.option("monitored", "FILE",
              "the map's instances as the later pass began (compare --monitored-out): which "
              "missed removals it had an instance for",
              &monitored);
  args.option("min-iou", "X", "box IoU for an event to match an object (default 0.25)",
              &min_iou_text);
  args.option("centre-margin", "M",
              "or: event box centre inside the object box grown by M metres (default 0.05)",
              &margin_text);
  args.flag("json", "print one JSON object instead of the tables", &json);
  if (auto code = args.parse(argc, argv)) return *code;

  auto usageError = [&](const std::string& msg) {
    std::fprintf(stderr, "changemon eval: %s\n\n%s", msg.c_str(), args.usage().c_str());
    return 2;
  };
  if (ground_truth.empty()) return usageError("--ground-truth is required");
  if (!events.empty() && !events_log.empty())
    return usageError("give --events or --events-log, not both");
  eval::MatchParams params;
  if (!min_iou_text.empty() && !parseOptionNumber("min-iou", min_iou_text, &params.min_iou))
    return 2;
  if (!margin_text.empty() &&
      !parseOptionNumber("centre-margin", margin_text, &params.centre_margin_m))
    return 2;
  if (params.min_iou <= 0 || params.min_iou > 1) return usageError("--min-iou must be in (0, 1]");
  if (params.centre_margin_m < 0) return usageError("--centre-margin must not be negative");

  try {
    std::vector<SceneInput> scenes;
    const bool directory = fs::is_directory(ground_truth);
    if (directory && (!events.empty() || !events_log.empty()))
      return usageError("with a directory of scenes, give --events-dir (or none), not --events");
    if (directory && !monitored.empty())
      return usageError(
          "with a directory of scenes, monitored.json is read from each scene's "
          "events directory; --monitored is for one scene");
    if (!directory && !events_dir.empty())
      return usageError("--events-dir needs --ground-truth to be a directory of scenes");
    if (!directory && events.empty() && events_log.empty())
      return usageError("give --events FILE or --events-log FILE");
    if (directory) {
      scenes = scenesOfDirectory(ground_truth, events_dir);
    } else {
      SceneInput s;
      s.ground_truth = ground_truth;
      s.events_jsonl = events;
      s.events_log = events_log;
      s.monitored = monitored;
      scenes.push_back(s);
    }

    std::vector<eval::SceneScore> scores;
    for (SceneInput& s : scenes) {
      const GroundTruth gt = loadGroundTruth(s.ground_truth);
      if (s.name.empty()) s.name = gt.scene.empty() ? s.ground_truth : gt.scene;
      const std::vector<ChangeEvent> scene_events = loadEvents(s, channel);
      eval::MonitoredMap scene_monitored;
      if (!s.monitored.empty()) scene_monitored = eval::readMonitoredMap(s.monitored);
      try {
        scores.push_back(eval::scoreScene(gt, scene_events, s.name, params,
                                          s.monitored.empty() ? nullptr : &scene_monitored));
      } catch (const std::runtime_error& e) {
        throw std::runtime_error(s.ground_truth + ": " + e.what());
      }
    }
    const eval::EvaluationReport report = eval::makeReport(std::move(scores));
    const std::string out = json ? eval::reportToJson(report) : eval::reportToTable(report);
    std::fwrite(out.data(), 1, out.size(), stdout);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "changemon eval: %s\n", e.what());
    return 1;
  }
}

}  // namespace
}  // namespace changemon

CHANGEMON_COMMAND("eval", "score change events against simulated ground truth", changemon::runEval);
