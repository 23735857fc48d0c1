// `changemon bench --quick --json` end to end: one JSON object with every figure issue 7 asks
// for, each a positive number measured on this run; the table mode names the targets; bad
// options are named.
#include <gtest/gtest.h>

#include "mapping/io/json_reader.h"
#include "tests/support/test_util.h"

namespace changemon {
namespace {

using test::runCommand;

TEST(BenchCli, QuickJsonHasEveryFigureMeasured) {
  const std::string bin = CHANGEMON_BIN;
  const auto run = runCommand(bin + " bench --quick --json");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const YAML::Node j = parseJson(run.output);
  ASSERT_TRUE(j.IsMap()) << run.output;
  for (const char* key :
       {"fps_2cm_full", "p99_ms_2cm_full", "fps_5cm_full", "fps_2cm_sampled", "octomap_ms_2cm",
        "ratio_vs_octomap_2cm", "peak_rss_mb", "growth_ratio_frames", "growth_ratio_instances",
        "growth_ratio_combined", "fps_2cm_full_2threads", "median_ms_2cm_full",
        "median_ms_5cm_full", "median_ms_2cm_sampled", "map_bytes", "rss_mb_5k", "rss_mb_10k",
        "nproc"}) {
    ASSERT_TRUE(j[key].IsDefined()) << key << " missing in " << run.output;
    EXPECT_GT(j[key].as<double>(), 0) << key;
  }
  EXPECT_FALSE(j["cpu_model"].as<std::string>().empty());
  // Stage shares are shares of the whole: they sum to one and integration stages dominate.
  double sum = 0;
  for (const auto& kv : j["stage_share_2cm_full"]) sum += kv.second.as<double>();
  EXPECT_NEAR(sum, 1.0, 0.01);
  EXPECT_GT(j["stage_share_2cm_full"]["tree"].as<double>(), 0);
  // Every pixel at 2 cm costs more than n_sample 5000 at 5 cm, and OctoMap's ray casting more
  // than either: figures that were not measured would not keep this order.
  EXPECT_GT(j["median_ms_2cm_full"].as<double>(), j["median_ms_5cm_sampled"].as<double>());
  EXPECT_GT(j["points_per_frame_2cm_full"].as<double>(), 5000);
  EXPECT_DOUBLE_EQ(j["points_per_frame_2cm_sampled"].as<double>(), 5000);
  EXPECT_GT(j["octomap_ms_2cm"].as<double>(), j["median_ms_2cm_full"].as<double>());
  EXPECT_NEAR(j["ratio_vs_octomap_2cm"].as<double>(),
              j["octomap_ms_2cm"].as<double>() / j["median_ms_2cm_full"].as<double>(), 1e-6);
  // The instance runs are timed at exactly the counts issue 7 names (quick mode too): the
  // room's own confirmed instances stay below 50 and synthetic ones top each map up.
  const YAML::Node targets = j["instances_target"], confirmed = j["instances_confirmed"],
                   room = j["instances_room_confirmed"];
  ASSERT_EQ(targets.size(), 3u);
  ASSERT_EQ(confirmed.size(), 3u);
  const int expected[] = {50, 200, 1000};
  for (size_t i = 0; i < targets.size(); ++i) {
    EXPECT_EQ(targets[i].as<int>(), expected[i]);
    EXPECT_EQ(confirmed[i].as<int>(), expected[i]) << "instance run " << i;
    EXPECT_LE(room[i].as<int>(), 50) << "the room alone already holds more than 50";
  }
  EXPECT_EQ(j["instances_frames"].as<int>(), 40);  // quick mode's first growth point
  // The combined run: the old pipeline holds the last growth point's frames and 1000
  // instances, the young one the first point's frames and 50, timed side by side.
  ASSERT_TRUE(j["growth_ratio_combined"].IsDefined()) << run.output;
  EXPECT_GT(j["growth_ratio_combined"].as<double>(), 0);
  EXPECT_EQ(j["combined_old_frames"].as<int>(), 200);
  EXPECT_EQ(j["combined_old_confirmed"].as<int>(), 1000);
  EXPECT_GT(j["combined_old_synthetic_frames"].as<int>(), 0);
  EXPECT_EQ(j["combined_young_frames"].as<int>(), 40);
  EXPECT_EQ(j["combined_young_confirmed"].as<int>(), 50);
  EXPECT_NEAR(j["growth_ratio_combined"].as<double>(),
              j["combined_old_median_ms"].as<double>() / j["combined_young_median_ms"].as<double>(),
              1e-6);
  EXPECT_NEAR(j["growth_ratio_instances"].as<double>(),
              j["instances_median_ms"][2].as<double>() / j["instances_median_ms"][0].as<double>(),
              1e-6);
  EXPECT_GE(j["map_tree_bytes"].as<double>(), 1e6);  // a room at 2 cm is megabytes
}

TEST(BenchCli, TableNamesTargetsAndNoOctomapSkipsTheBaseline) {
  const std::string bin = CHANGEMON_BIN;
  const auto run = runCommand(bin + " bench --quick --no-octomap --threads 1");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("2cm_full"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("targets:"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("combined growth"), std::string::npos) << run.output;
  EXPECT_EQ(run.output.find("OctoMap OcTree::insertPointCloud"), std::string::npos) << run.output;
  EXPECT_EQ(run.output.find("2 threads"), std::string::npos) << run.output;
}

TEST(BenchCli, BadOptionsAreNamed) {
  const std::string bin = CHANGEMON_BIN;
  const auto threads = runCommand(bin + " bench --quick --threads 3");
  EXPECT_EQ(threads.exit_code, 2);
  EXPECT_NE(threads.output.find("--threads"), std::string::npos) << threads.output;
  const auto scene = runCommand(bin + " bench --quick --scene garage");
  EXPECT_EQ(scene.exit_code, 2);
  EXPECT_NE(scene.output.find("garage"), std::string::npos) << scene.output;
  const auto frames = runCommand(bin + " bench --frames x");
  EXPECT_EQ(frames.exit_code, 2);
  EXPECT_NE(frames.output.find("--frames"), std::string::npos) << frames.output;
}

}  // namespace
}  // namespace changemon
