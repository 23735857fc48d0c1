// `changemon compare` end to end on a small simulated scene pair: it runs both detectors,
// prints a row per instance and the recall tables, and writes events that read back.
#include <gtest/gtest.h>

#include <fstream>

#include "detection/io/event_json.h"
#include "mapping/io/json_reader.h"
#include "tests/support/test_util.h"

namespace changemon {
namespace {

using test::runCommand;
using test::shellQuote;
using test::TempDir;

TEST(CompareCommand, TwoPassSceneGivesTableRecallsAndEvents) {
  TempDir dir;
  const std::string scene = dir / "scene";
  auto sim = runCommand(std::string(CHANGEMON_BIN) + " sim --preset office --seed 5 " +
                        "--frames-per-session 60 --out " + shellQuote(scene));
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  const std::string vis = dir / "vis.jsonl", knn = dir / "knn.jsonl", inst = dir / "inst.json";
  auto r =
      runCommand(std::string(CHANGEMON_BIN) + " compare --quiet --detector both --scene " +
                 shellQuote(scene) + " --events-out " + shellQuote(vis) + " --knn-events-out " +
                 shellQuote(knn) + " --instances-out " + shellQuote(inst));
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
