// `changemon map` end to end on a small simulated scan: instance table, --ground-truth --json,
// and --state (the second run continues from the first run's snapshot).
#include <gtest/gtest.h>

#include <filesystem>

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

  // The objects scored: at least --min-observed-points (200 by default). None reach a million;
  // every object the scan observed at all reaches 0, more than at the default.
  const auto scoredWith = [&](const std::string& n) {
    return runCommand(bin + " map " + log +
                      " --format lcmlog --set mapping.n_discard=100 --ground-truth " + gt +
                      " --json --min-observed-points " + n);
  };
  const auto none = scoredWith("1000000");
  ASSERT_EQ(none.exit_code, 0) << none.output;
  EXPECT_EQ(parseJson(none.output)["objects_evaluated"].as<int>(), 0);
  const auto all = scoredWith("0");
  ASSERT_EQ(all.exit_code, 0) << all.output;
  EXPECT_GT(parseJson(all.output)["objects_evaluated"].as<int>(), j["objects_evaluated"].as<int>());
  const auto at_default = scoredWith("200");
  ASSERT_EQ(at_default.exit_code, 0) << at_default.output;
  EXPECT_EQ(parseJson(at_default.output)["objects_evaluated"].as<int>(),
            j["objects_evaluated"].as<int>());
  for (const char* bad : {"-1", "x", "nan", "inf"}) {
    const auto refused = scoredWith(bad);
    EXPECT_NE(refused.exit_code, 0) << bad;
    EXPECT_NE(refused.output.find("min-observed-points"), std::string::npos) << refused.output;
  }

  // The diagnosis with the ground truth as association oracle: scored like any map, and said so.
  const auto oracle = runCommand(bin + " map " + log +
                                 " --format lcmlog --set mapping.n_discard=100 --ground-truth " +
                                 gt + " --json --association-oracle");
  ASSERT_EQ(oracle.exit_code, 0) << oracle.output;
  const YAML::Node o = parseJson(oracle.output);
  EXPECT_EQ(o["association"].as<std::string>(), "ground_truth_oracle");
  EXPECT_FALSE(j["association"].IsDefined());
  EXPECT_EQ(o["objects_evaluated"].as<int>(), j["objects_evaluated"].as<int>());
  EXPECT_GT(o["instances_confirmed"].as<int>(), 0);
  const auto oracle_text = runCommand(bin + " map " + log + " --format lcmlog --quiet " +
                                      "--ground-truth " + gt + " --association-oracle");
  ASSERT_EQ(oracle_text.exit_code, 0) << oracle_text.output;
  EXPECT_NE(oracle_text.output.find("association: the ground truth's objects"), std::string::npos)
      << oracle_text.output;
  const auto no_truth = runCommand(bin + " map " + log + " --format lcmlog --association-oracle");
  EXPECT_EQ(no_truth.exit_code, 2);
  EXPECT_NE(no_truth.output.find("--association-oracle needs --ground-truth"), std::string::npos)
      << no_truth.output;
  const auto with_state =
      runCommand(bin + " map " + log + " --format lcmlog --ground-truth " + gt +
                 " --association-oracle --state " + dir.path() + "/oracle_state");
  EXPECT_EQ(with_state.exit_code, 2);
  EXPECT_NE(with_state.output.find("--association-oracle cannot be combined with --state"),
            std::string::npos)
      << with_state.output;
  EXPECT_FALSE(std::filesystem::exists(dir.path() + "/oracle_state"));

  // The audit judges the map's own association and leaves the map as it is: same scores, and
  // every associated segment in exactly one count.
  const auto audit = runCommand(bin + " map " + log +
                                " --format lcmlog --set mapping.n_discard=100 --ground-truth " +
                                gt + " --json --association-audit");
  ASSERT_EQ(audit.exit_code, 0) << audit.output;
  const YAML::Node a = parseJson(audit.output);
  EXPECT_EQ(a["split_free_fraction"].as<double>(), j["split_free_fraction"].as<double>());
  EXPECT_EQ(a["instances_confirmed"].as<int>(), j["instances_confirmed"].as<int>());
  const YAML::Node counts = a["association_audit"];
  ASSERT_TRUE(counts.IsMap()) << audit.output;
  int64_t segments = 0;
  for (const auto& kv : counts) segments += kv.second.as<int64_t>();
  EXPECT_GT(counts["joined_own"].as<int64_t>(), 0);
  EXPECT_GT(counts["new_none_in_view"].as<int64_t>(), 0);
  EXPECT_GT(segments, counts["joined_own"].as<int64_t>());
  EXPECT_FALSE(j["association_audit"].IsDefined());
  const auto audit_text = runCommand(bin + " map " + log + " --format lcmlog --quiet " +
                                     "--ground-truth " + gt + " --association-audit");
  ASSERT_EQ(audit_text.exit_code, 0) << audit_text.output;
  EXPECT_NE(audit_text.output.find("association audit"), std::string::npos) << audit_text.output;
  const auto audit_no_truth =
      runCommand(bin + " map " + log + " --format lcmlog --association-audit");
  EXPECT_EQ(audit_no_truth.exit_code, 2);
  EXPECT_NE(audit_no_truth.output.find("--association-audit needs --ground-truth"),
            std::string::npos)
      << audit_no_truth.output;
  const auto audit_and_oracle =
      runCommand(bin + " map " + log + " --format lcmlog --ground-truth " + gt +
                 " --association-audit --association-oracle");
  EXPECT_EQ(audit_and_oracle.exit_code, 2);
  EXPECT_NE(audit_and_oracle.output.find("cannot be combined with --association-oracle"),
            std::string::npos)
      << audit_and_oracle.output;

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
