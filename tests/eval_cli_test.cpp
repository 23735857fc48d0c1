// `changemon eval` end to end: the binary on ground truth and events it reads from files (JSON
// lines and an LCM log), a directory of scenes, and its errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "daemon/lcm/event_message.h"
#include "daemon/lcm/lcm_log.h"
#include "detection/evaluation/monitored_map.h"
#include "detection/io/event_json.h"
#include "mapping/io/json_reader.h"
#include "mapping/simulation/ground_truth.h"
#include "tests/support/test_util.h"

namespace changemon {
namespace {

using test::runCommand;
using test::shellQuote;

GroundTruthObject cube(int32_t id, const std::string& category, double x,
                       const std::string& change) {
  GroundTruthObject o;
  o.gt_id = id;
  o.category = category;
  o.monitored = true;
  o.bbox_min = {x, 0, 0};
  o.bbox_max = {x + 0.1, 0.1, 0.1};
  o.change = change;
  o.present_in =
      change == "removed" ? std::vector<std::string>{"t0"} : std::vector<std::string>{"t0", "t1"};
  o.visible_fraction = {{"t0", 1.0}, {"t1", 0.8}};
  o.first_observed_utime = {{"t1", 10000000}};
  o.first_observed_frame = {{"t1", 0}};
  return o;
}

// Two removed cups and one book that stays; `removed_events` of the cups get a REMOVED
// `frames` frames after their first observation.
GroundTruth scene(const std::string& name) {
  GroundTruth gt;
  gt.scene = name;
  gt.sessions = {{"t0", 0, 50000, 100}, {"t1", 10000000, 50000, 100}};
  gt.objects = {cube(1, "cup", 0, "removed"), cube(2, "cup", 1, "removed"),
                cube(3, "book", 2, "no_change")};
  return gt;
}

std::vector<ChangeEvent> removals(int count, int frames) {
  std::vector<ChangeEvent> events;
  for (int i = 0; i < count; ++i) {
    ChangeEvent e;
    e.utime = 10000000 + frames * 50000;
    e.event_seq = i + 1;
    e.session_id = "t1";
    e.category = "cup";
    e.kind = ChangeKind::kRemoved;
    e.bbox_min = {i + 0.0, 0, 0};
    e.bbox_max = {i + 0.1, 0.1, 0.1};
    events.push_back(e);
  }
  return events;
}

void writeJsonl(const std::string& path, const std::vector<ChangeEvent>& events) {
  std::ofstream out(path);
  for (const auto& e : events) out << eventToJsonLine(e) << "\n";
}

std::string eval(const std::string& args) { return std::string(CHANGEMON_BIN) + " eval " + args; }

// stdout only (stderr dropped), to parse --json.
YAML::Node evalJson(const std::string& args) {
  test::CommandResult r = runCommand("(" + eval(args + " --json") + " 2>/dev/null)");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return parseJson(r.output);
}

TEST(EvalCli, ScoresJsonlAndLcmLogEventsAlike) {
  test::TempDir dir;
  saveGroundTruth(scene("one"), dir / "ground_truth.json");
  const std::vector<ChangeEvent> events = removals(1, 6);
  writeJsonl(dir / "events.jsonl", events);
  {
    LcmLogWriter log(dir / "events.lcmlog");
    for (const auto& e : events) log.write(e.utime, "MY_EVENTS", toEventMessage(e));
  }
  const std::string gt = "--ground-truth " + shellQuote(dir / "ground_truth.json");
  YAML::Node j = evalJson(gt + " --events " + shellQuote(dir / "events.jsonl"));
  EXPECT_EQ(j["objects"].as<int>(), 3);
  EXPECT_EQ(j["removed_objects"].as<int>(), 2);
  EXPECT_EQ(j["added_objects"].as<int>(), 0);
  EXPECT_DOUBLE_EQ(j["recall_removed"].as<double>(), 0.5);
  EXPECT_DOUBLE_EQ(j["recall_no_change"].as<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j["precision_removed"].as<double>(), 1.0);
  EXPECT_TRUE(j["recall_added"].IsNull());
  EXPECT_TRUE(j["precision_added"].IsNull());
  EXPECT_DOUBLE_EQ(j["latency_frames_median"].as<double>(), 6.0);
  EXPECT_DOUBLE_EQ(j["latency_ms_median"].as<double>(), 300.0);
  EXPECT_EQ(j["false_alarms_unobservable"].as<int>(), 0);
  EXPECT_EQ(j["unmatched_events"].as<int>(), 0);

  YAML::Node from_log =
      evalJson(gt + " --events-log " + shellQuote(dir / "events.lcmlog") + " --channel MY_EVENTS");
  EXPECT_DOUBLE_EQ(from_log["recall_removed"].as<double>(), 0.5);
  EXPECT_DOUBLE_EQ(from_log["latency_frames_median"].as<double>(), 6.0);
  // On the default channel the log holds no events.
  YAML::Node empty = evalJson(gt + " --events-log " + shellQuote(dir / "events.lcmlog"));
  EXPECT_DOUBLE_EQ(empty["recall_removed"].as<double>(), 0.0);

  test::CommandResult table =
      runCommand(eval(gt + " --events " + shellQuote(dir / "events.jsonl")));
  EXPECT_EQ(table.exit_code, 0) << table.output;
  for (const char* section : {"Class-wise recall", "precision", "visible fraction", "unobservable",
                              "latency", "Confusion matrix", "Events that match nothing: 0"})
    EXPECT_NE(table.output.find(section), std::string::npos) << section << "\n" << table.output;
}

TEST(EvalCli, ScoresADirectoryOfScenesAndReportsTotals) {
  test::TempDir gt_dir, events_dir;
  for (const std::string name : {"scene-b", "scene-a"}) {
    std::filesystem::create_directories(gt_dir / name);
    std::filesystem::create_directories(events_dir / name);
    saveGroundTruth(scene(name), gt_dir / (name + "/ground_truth.json"));
    writeJsonl(events_dir / (name + "/events.jsonl"),
               removals(name == "scene-a" ? 2 : 1, name == "scene-a" ? 2 : 10));
  }
  std::filesystem::create_directories(gt_dir / "not-a-scene");  // no ground truth: skipped
  YAML::Node j = evalJson("--ground-truth " + shellQuote(gt_dir.path()) + " --events-dir " +
                          shellQuote(events_dir.path()));
  EXPECT_EQ(j["scene_count"].as<int>(), 2);
  EXPECT_EQ(j["objects"].as<int>(), 6);
  EXPECT_EQ(j["removed_objects"].as<int>(), 4);
  EXPECT_DOUBLE_EQ(j["recall_removed"].as<double>(), 0.75);
  // Latencies pooled: 2, 2, 10 frames.
  EXPECT_DOUBLE_EQ(j["latency_frames_median"].as<double>(), 2.0);
  EXPECT_DOUBLE_EQ(j["latency_frames_p90"].as<double>(), 8.4);
  ASSERT_EQ(j["scenes"].size(), 2u);
  EXPECT_EQ(j["scenes"][0]["scene"].as<std::string>(), "scene-a");  // sorted
  EXPECT_DOUBLE_EQ(j["scenes"][0]["recall_removed"].as<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j["scenes"][1]["recall_removed"].as<double>(), 0.5);

  // A scene without events is an error naming what is missing.
  std::filesystem::remove(events_dir / "scene-b/events.jsonl");
  test::CommandResult r = runCommand(eval("--ground-truth " + shellQuote(gt_dir.path()) +
                                          " --events-dir " + shellQuote(events_dir.path())));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("scene scene-b"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("events.jsonl"), std::string::npos) << r.output;
}

// monitored.json beside a scene's events (compare --monitored-out) says which missed removals
// the map had an instance for; a broken one is an error naming the file and the entry.
TEST(EvalCli, ReadsTheMonitoredMapBesideEachScenesEvents) {
  test::TempDir gt_dir, events_dir;
  std::filesystem::create_directories(gt_dir / "s");
  std::filesystem::create_directories(events_dir / "s");
  saveGroundTruth(scene("s"), gt_dir / "s/ground_truth.json");
  writeJsonl(events_dir / "s/events.jsonl", removals(1, 2));  // the first cup only
  // One instance on each cup's front face (5 x 5 voxels of 2 cm).
  auto cupInstance = [](int64_t id, double x) {
    eval::MonitoredInstance m;
    m.info.id = id;
    m.info.category = "cup";
    m.info.state = InstanceState::kPresent;
    for (int a = 0; a < 5; ++a)
      for (int b = 0; b < 5; ++b)
        m.voxel_centers.emplace_back(x + 0.01 + 0.02 * a, 0.01, 0.01 + 0.02 * b);
    return m;
  };
  eval::MonitoredMap map;
  map.session = "t1";
  map.resolution = 0.02;
  map.instances = {cupInstance(4, 0), cupInstance(5, 1)};
  const std::string dirs = "--ground-truth " + shellQuote(gt_dir.path()) + " --events-dir " +
                           shellQuote(events_dir.path());
  std::ofstream(events_dir / "s/monitored.json") << eval::monitoredMapToJson(map);
  YAML::Node j = evalJson(dirs);
  EXPECT_EQ(j["monitored_pairs"].as<int>(), 1);
  EXPECT_EQ(j["removed_observed_monitored"].as<int>(), 2);
  EXPECT_DOUBLE_EQ(j["recall_removed_observed_monitored"].as<double>(), 0.5);
  test::CommandResult table = runCommand(eval(dirs));
  EXPECT_NE(table.output.find("  s                  t1            2  removed  cup"),
            std::string::npos)
      << table.output;
  EXPECT_NE(table.output.find(" 5\n"), std::string::npos) << table.output;  // held by 5

  map.instances.pop_back();
  std::ofstream(events_dir / "s/monitored.json") << eval::monitoredMapToJson(map);
  j = evalJson(dirs);
  EXPECT_EQ(j["removed_observed_unmonitored"].as<int>(), 1);  // the second cup had none
  EXPECT_NE(runCommand(eval(dirs)).output.find("no instance"), std::string::npos);

  std::ofstream(events_dir / "s/monitored.json")
      << "{\"session\": \"t1\", \"resolution\": 0.02, \"instances\": [{\"id\": 4}]}";
  test::CommandResult r = runCommand(eval(dirs));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("monitored.json: instance 0: missing 'category'"), std::string::npos)
      << r.output;
  r = runCommand(eval(dirs + " --monitored " + shellQuote(events_dir / "s/monitored.json")));
  EXPECT_EQ(r.exit_code, 2);  // --monitored is for one scene
}

TEST(EvalCli, ErrorsNameTheFileAndField) {
  test::TempDir dir;
  saveGroundTruth(scene("one"), dir / "ground_truth.json");
  writeJsonl(dir / "events.jsonl", removals(1, 1));
  {
    std::ofstream out(dir / "events.jsonl", std::ios::app);
    out << "{\"utime\": 5}\n";
  }
  const std::string gt = "--ground-truth " + shellQuote(dir / "ground_truth.json");
  test::CommandResult r = runCommand(eval(gt + " --events " + shellQuote(dir / "events.jsonl")));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("events.jsonl:2: event_seq: missing"), std::string::npos) << r.output;

  r = runCommand(eval(gt + " --events " + shellQuote(dir / "nothing.jsonl")));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("nothing.jsonl: cannot open"), std::string::npos) << r.output;

  std::ofstream(dir / "bad_gt.json") << "{\"scene\": \"x\", \"sessions\": 3, \"objects\": []}";
  r = runCommand(eval("--ground-truth " + shellQuote(dir / "bad_gt.json") + " --events " +
                      shellQuote(dir / "events.jsonl")));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("bad_gt.json: sessions: expected an array"), std::string::npos)
      << r.output;

  r = runCommand(eval(" --events " + shellQuote(dir / "events.jsonl")));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--ground-truth is required"), std::string::npos) << r.output;
  r = runCommand(eval(gt));
  EXPECT_EQ(r.exit_code, 2);
  r = runCommand(eval(gt + " --events a --events-log b"));
  EXPECT_EQ(r.exit_code, 2);
  r = runCommand(eval(gt + " --events x --min-iou 0"));
  EXPECT_EQ(r.exit_code, 2);
}

}  // namespace
}  // namespace changemon
