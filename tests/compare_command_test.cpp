// `changemon compare` end to end on a small simulated scene pair: it runs both detectors,
// prints a row per instance and the recall tables, and writes events that read back.
#include <gtest/gtest.h>

#include <fstream>

#include "detection/evaluation/monitored_map.h"
#include "detection/io/event_json.h"
#include "mapping/io/json_reader.h"
#include "tests/support/daemon_process.h"
#include "tests/support/test_util.h"

namespace changemon {
namespace {

using test::runCommand;
using test::shellQuote;
using test::TempDir;

// A two-pass scene of 60 frames a pass in dir/scene; empty if the simulator failed.
std::string simulateScene(const TempDir& dir, const std::string& preset, int seed) {
  const std::string scene = dir / "scene";
  auto sim =
      runCommand(std::string(CHANGEMON_BIN) + " sim --preset " + preset + " --seed " +
                 std::to_string(seed) + " --frames-per-session 60 --out " + shellQuote(scene));
  EXPECT_EQ(sim.exit_code, 0) << sim.output;
  return sim.exit_code == 0 ? scene : "";
}

TEST(CompareCommand, TwoPassSceneGivesTableRecallsAndEvents) {
  TempDir dir;
  const std::string scene = simulateScene(dir, "office", 5);
  ASSERT_FALSE(scene.empty());
  const std::string vis = dir / "vis.jsonl", knn = dir / "knn.jsonl", inst = dir / "inst.json",
                    monitored = dir / "monitored.json";
  auto r = runCommand(std::string(CHANGEMON_BIN) + " compare --quiet --detector both --scene " +
                      shellQuote(scene) + " --events-out " + shellQuote(vis) +
                      " --knn-events-out " + shellQuote(knn) + " --instances-out " +
                      shellQuote(inst) + " --monitored-out " + shellQuote(monitored));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("before: session t0"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("visibility   P(absent) coverage"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("== visibility detector =="), std::string::npos);
  EXPECT_NE(r.output.find("== knn classifier"), std::string::npos);
  EXPECT_NE(r.output.find("Class-wise recall"), std::string::npos);

  // Every event reads back, comes from the later pass and carries its evidence.
  for (const std::string& file : {vis, knn}) {
    for (const ChangeEvent& e : readEventsJsonl(file)) {
      EXPECT_EQ(e.session_id, "t1") << file;
      EXPECT_GT(e.utime, 0);
      EXPECT_GT(e.voxel_count, 0);
      EXPECT_GE(e.confidence, 0.0f);
      EXPECT_LE(e.confidence, 1.0f);
      EXPECT_LE(e.bbox_min[0], e.bbox_max[0]);
    }
  }
  // The paper's classifier calls every instance t1 did not look at removed, so with 60 frames
  // per pass it reports some removals.
  EXPECT_FALSE(readEventsJsonl(knn).empty());
  YAML::Node instances = loadJsonFile(inst);
  ASSERT_TRUE(instances.IsSequence());
  EXPECT_GT(instances.size(), 0u);
  // The map as t1 began: instances of t0 alone, none yet seen by t1, confirmed and tentative,
  // each with its footprint inside its box.
  const eval::MonitoredMap before = eval::readMonitoredMap(monitored);
  EXPECT_EQ(before.session, "t1");
  EXPECT_DOUBLE_EQ(before.resolution, 0.02);
  int confirmed = 0;
  for (const eval::MonitoredInstance& m : before.instances) {
    confirmed += m.info.state != InstanceState::kTentative ? 1 : 0;
    EXPECT_EQ(m.info.first_session, "t0") << m.info.id;
    EXPECT_EQ(m.info.last_session, "t0") << m.info.id;
    ASSERT_EQ(m.voxel_centers.size(), static_cast<size_t>(m.info.voxel_count)) << m.info.id;
    for (const Eigen::Vector3d& c : m.voxel_centers)
      for (int a = 0; a < 3; ++a) {
        EXPECT_GT(c[a], m.info.bbox_min[a]) << m.info.id;
        EXPECT_LT(c[a], m.info.bbox_max[a]) << m.info.id;
      }
  }
  EXPECT_GT(confirmed, 0);
  EXPECT_LT(confirmed, static_cast<int>(before.instances.size()));  // and tentative ones

  // The diagnosis with the ground truth as association oracle runs the same detectors; without
  // ground truth it is a clear error.
  const std::string oracle_events = dir / "oracle.jsonl";
  auto oracle = runCommand(std::string(CHANGEMON_BIN) + " compare --detector visibility --scene " +
                           shellQuote(scene) + " --association-oracle --events-out " +
                           shellQuote(oracle_events));
  ASSERT_EQ(oracle.exit_code, 0) << oracle.output;
  EXPECT_NE(oracle.output.find("association: the ground truth's objects"), std::string::npos)
      << oracle.output;
  EXPECT_NE(oracle.output.find("Class-wise recall"), std::string::npos);
  for (const ChangeEvent& e : readEventsJsonl(oracle_events)) EXPECT_EQ(e.session_id, "t1");
  auto no_truth = runCommand(std::string(CHANGEMON_BIN) + " compare --quiet --before " +
                             shellQuote(scene + "/scan.lcmlog") + " --association-oracle");
  EXPECT_EQ(no_truth.exit_code, 1);
  EXPECT_NE(no_truth.output.find("--association-oracle: needs the ground truth"), std::string::npos)
      << no_truth.output;
}

// compare scores what the service would report: on the same scan, the events changemond
// journals are compare's, numbered the same, the ones decided when the input ends included
// (the parts of instances whose visit the end of the pass cut short). Random seed 7 with 60
// frames a pass ends in the middle of such a visit.
TEST(CompareCommand, ReportsTheEventsTheDaemonReportsOnTheSameScan) {
  TempDir dir;
  const std::string scene = simulateScene(dir, "random", 7);
  ASSERT_FALSE(scene.empty());
  const std::string state = dir / "state", vis = dir / "vis.jsonl";
  auto daemon =
      runCommand(std::string(CHANGEMOND_BIN) + " --set " +
                 shellQuote("lcm.input_url=file://" + scene + "/scan.lcmlog?speed=0") + " --set " +
                 shellQuote("lcm.output_url=file://" + (dir / "out.lcmlog") + "?mode=w") +
                 " --set " + shellQuote("state.directory=" + state));
  ASSERT_EQ(daemon.exit_code, 0) << daemon.output;
  auto r =
      runCommand(std::string(CHANGEMON_BIN) + " compare --quiet --detector visibility --scene " +
                 shellQuote(scene) + " --events-out " + shellQuote(vis));
  ASSERT_EQ(r.exit_code, 0) << r.output;

  const std::vector<ChangeEvent> journal = readEventsJsonl(state + "/events.jsonl");
  const std::vector<ChangeEvent> compared = readEventsJsonl(vis);
  ASSERT_FALSE(journal.empty());
  ASSERT_EQ(compared.size(), journal.size());
  for (size_t i = 0; i < journal.size(); ++i) {
    EXPECT_EQ(compared[i].event_seq, journal[i].event_seq) << i;
    EXPECT_EQ(compared[i].event_seq, int64_t(i) + 1) << i;
    EXPECT_EQ(compared[i].kind, journal[i].kind) << i;
    EXPECT_EQ(compared[i].instance_id, journal[i].instance_id) << i;
    EXPECT_EQ(compared[i].utime, journal[i].utime) << i;
    EXPECT_EQ(compared[i].voxel_count, journal[i].voxel_count) << i;
    EXPECT_EQ(compared[i].bbox_min, journal[i].bbox_min) << i;
  }
  // Some of them are REMOVED stamped with the scan's last frame, as the end of the input stamps
  // what it decides.
  const int64_t last_frame = test::framesInLog(scene + "/scan.lcmlog").back().utime;
  int at_end = 0;
  for (const ChangeEvent& e : journal)
    at_end += e.utime == last_frame && e.kind == ChangeKind::kRemoved;
  EXPECT_GT(at_end, 0);
}

TEST(CompareCommand, BadInputIsAClearError) {
  auto missing = runCommand(std::string(CHANGEMON_BIN) + " compare --before /nonexistent/scan");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.output.find("/nonexistent/scan"), std::string::npos) << missing.output;
  auto detector = runCommand(std::string(CHANGEMON_BIN) +
                             " compare --before /nonexistent/scan --detector magic");
  EXPECT_EQ(detector.exit_code, 1);
  EXPECT_NE(detector.output.find("--detector"), std::string::npos) << detector.output;
  auto none = runCommand(std::string(CHANGEMON_BIN) + " compare");
  EXPECT_NE(none.exit_code, 0);
  EXPECT_NE(none.output.find("--before"), std::string::npos) << none.output;
}

}  // namespace
}  // namespace changemon
