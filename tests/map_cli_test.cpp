// `changemon map` end to end on a small simulated scan: instance table, --ground-truth --json,
// and --state (the second run continues from the first run's snapshot).
#include <gtest/gtest.h>

#include "mapping/io/json_reader.h"
#include "tests/support/test_util.h"

namespace changemon {
namespace {

using test::runCommand;

TEST(MapCli, MapsASimulatedScanScoresItAndContinuesFromState) {
  test::TempDir dir;
  const std::string bin = CHANGEMON_BIN;
  const auto sim =
      runCommand(bin + " sim --preset office --seed 31 --frames-per-session 40 --out " +
                 dir.path() + "/scan --format lcmlog");
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  const std::string log = dir.path() + "/scan/scan.lcmlog";
  const std::string gt = dir.path() + "/scan/ground_truth.json";

  const auto table = runCommand(bin + " map " + log + " --format lcmlog --tentative");
  ASSERT_EQ(table.exit_code, 0) << table.output;
  EXPECT_NE(table.output.find("category"), std::string::npos);
  EXPECT_NE(table.output.find("frames: 80 integrated"), std::string::npos) << table.output;
  EXPECT_NE(table.output.find("integration ms/frame"), std::string::npos);

  const auto scored =
      runCommand(bin + " map " + log +
                 " --format lcmlog --set mapping.n_discard=100 --ground-truth " + gt + " --json");
  ASSERT_EQ(scored.exit_code, 0) << scored.output;
  const YAML::Node j = parseJson(scored.output);
  for (const char* key : {"split_free_fraction", "over_merge_fraction", "purity_median",
                          "instances_confirmed", "objects_evaluated"})
    EXPECT_TRUE(j[key].IsDefined()) << key << " in " << scored.output;
  EXPECT_GT(j["objects_evaluated"].as<int>(), 0);
  EXPECT_GT(j["instances_confirmed"].as<int>(), 0);
  EXPECT_EQ(j["scoring"].as<std::string>(), "per-pass");
  // The final map against every pass's objects at once, as scored before per-pass scoring.
  const auto whole = runCommand(bin + " map " + log +
                                " --format lcmlog --set mapping.n_discard=100 --ground-truth " +
                                gt + " --json --scoring whole-scan");
  ASSERT_EQ(whole.exit_code, 0) << whole.output;
  const YAML::Node w = parseJson(whole.output);
  EXPECT_EQ(w["scoring"].as<std::string>(), "whole-scan");
  EXPECT_GT(w["objects_evaluated"].as<int>(), 0);
  const auto bad_scoring =
      runCommand(bin + " map " + log + " --format lcmlog --ground-truth " + gt + " --scoring x");
  EXPECT_NE(bad_scoring.exit_code, 0);
  EXPECT_NE(bad_scoring.output.find("--scoring must be per-pass or whole-scan, not 'x'"),
            std::string::npos)
      << bad_scoring.output;

  const std::string state = dir.path() + "/state";
  const auto first = runCommand(bin + " map " + log + " --format lcmlog --state " + state);
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_NE(first.output.find("saved"), std::string::npos) << first.output;
  const auto second = runCommand(bin + " map " + log + " --format lcmlog --state " + state);
  ASSERT_EQ(second.exit_code, 0) << second.output;
  EXPECT_NE(second.output.find("continuing from"), std::string::npos) << second.output;
  EXPECT_NE(second.output.find("generation 2"), std::string::npos) << second.output;

  const auto bad = runCommand(bin + " map " + dir.path() + "/missing.lcmlog --format lcmlog");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("missing.lcmlog"), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace changemon
