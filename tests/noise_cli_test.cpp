// `changemon noise` on simulated scans: it recovers the simulator's depth-noise model at the
// default and the heavy noise level (sigma = 1 mm + 2.5 mm/m^2 d^2, and twice that), and names
// a missing scan.
#include <gtest/gtest.h>

#include "daemon/lcm/frame_message.h"
#include "daemon/lcm/frame_wire_check.h"
#include "daemon/lcm/lcm_log.h"
#include "mapping/io/json_reader.h"
#include "tests/support/test_util.h"

namespace changemon {
namespace {

using test::runCommand;
using test::shellQuote;
using test::TempDir;

YAML::Node noiseOfSimulatedScan(const TempDir& dir, const std::string& level) {
  const std::string scene = dir / level;
  auto sim = runCommand(std::string(CHANGEMON_BIN) +
                        " sim --preset office --seed 5 --frames-per-session 20 --noise " + level +
                        " --out " + shellQuote(scene));
  EXPECT_EQ(sim.exit_code, 0) << sim.output;
  auto r = runCommand(std::string(CHANGEMON_BIN) + " noise --json " +
                      shellQuote(scene + "/scan.lcmlog"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return parseJson(r.output);
}

TEST(NoiseCli, RecoversTheSimulatorsDepthNoiseModel) {
  TempDir dir;
  const YAML::Node normal = noiseOfSimulatedScan(dir, "default");
  ASSERT_TRUE(normal["fit"]["ok"].as<bool>());
  EXPECT_NEAR(normal["fit"]["depth_noise_base"].as<double>(), 0.001, 0.0005);
  EXPECT_NEAR(normal["fit"]["depth_noise_quadratic"].as<double>(), 0.0025, 0.00025);
  EXPECT_EQ(normal["frames"].as<int>(), 40);
  EXPECT_GT(normal["tiles_used"].as<int>(), 1000);

  const YAML::Node heavy = noiseOfSimulatedScan(dir, "heavy");
  ASSERT_TRUE(heavy["fit"]["ok"].as<bool>());
  EXPECT_NEAR(heavy["fit"]["depth_noise_quadratic"].as<double>(), 0.005, 0.0005);
  EXPECT_NEAR(heavy["fit"]["depth_noise_base"].as<double>(), 0.002, 0.001);
}

TEST(NoiseCli, ComparesWithTheConfiguredModel) {
  TempDir dir;
  const std::string scene = dir / "scene";
  ASSERT_EQ(
      runCommand(std::string(CHANGEMON_BIN) +
                 " sim --preset office --seed 5 --frames-per-session 20 --noise heavy --out " +
                 shellQuote(scene))
          .exit_code,
      0);
  const std::string noise =
      std::string(CHANGEMON_BIN) + " noise " + shellQuote(scene + "/scan.lcmlog");
  auto json = runCommand(noise + " --json --set detection.depth_noise_quadratic=0.005");
  ASSERT_EQ(json.exit_code, 0) << json.output;
  const YAML::Node r = parseJson(json.output);
  EXPECT_DOUBLE_EQ(r["configured"]["depth_noise_base"].as<double>(), 0.001);
  EXPECT_DOUBLE_EQ(r["configured"]["depth_noise_quadratic"].as<double>(), 0.005);
  // Against the defaults the heavy scan's sigma at 2 m is about twice the configured one.
  auto text = runCommand(noise);
  ASSERT_EQ(text.exit_code, 0) << text.output;
  EXPECT_NE(text.output.find("configured: sigma(d) = 1.00 mm + 2.50 mm/m^2"), std::string::npos)
      << text.output;
  EXPECT_NE(text.output.find("(2."), std::string::npos) << text.output;
  EXPECT_NE(text.output.find("depth_noise_quadratic: 0.00"), std::string::npos);
  auto bad = runCommand(noise + " --set detection.depth_noise_nope=1");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("detection.depth_noise_nope"), std::string::npos) << bad.output;
}

TEST(NoiseCli, SkipsARejectedFrameAndNamesWhy) {
  // The simulated scan with one more frame whose pose is scaled, not rigid: that frame is
  // counted and named, the others are measured as before.
  TempDir dir;
  const std::string scene = dir / "scene", log = dir / "with_bad_pose.lcmlog";
  ASSERT_EQ(
      runCommand(std::string(CHANGEMON_BIN) +
                 " sim --preset office --seed 5 --frames-per-session 20 --out " + shellQuote(scene))
          .exit_code,
      0);
  {
    LcmLogReader in(scene + "/scan.lcmlog");
    LcmLogWriter out(log);
    std::optional<LogMessage> first;
    int64_t t = 0;
    while (auto m = in.next()) {
      out.write(++t, m->channel, m->data.data(), static_cast<int32_t>(m->data.size()));
      if (!first && m->channel == "CHANGEMON_FRAMES") first = m;
    }
    ASSERT_TRUE(first.has_value());
    rgbd_frame_t msg;
    std::string problem;
    ASSERT_TRUE(decodeFrameMessage(first->data, &msg, &problem)) << problem;
    RawFrame bad = toRawFrame(msg);
    bad.utime += 3600000000;  // after every frame of the scan, so only the pose is wrong
    bad.world_T_camera[0] = 2;
    out.write(++t, "CHANGEMON_FRAMES", toFrameMessage(bad));
  }
  auto r = runCommand(std::string(CHANGEMON_BIN) + " noise --json " + shellQuote(log));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("bad_pose"), std::string::npos) << r.output;
  const YAML::Node j = parseJson(r.output.substr(r.output.find('{')));
  EXPECT_EQ(j["frames"].as<int>(), 40);
  EXPECT_EQ(j["frames_rejected"].as<int>(), 1);
  EXPECT_TRUE(j["fit"]["ok"].as<bool>());
}

TEST(NoiseCli, NamesAMissingScan) {
  auto r = runCommand(std::string(CHANGEMON_BIN) + " noise /nonexistent/scan.lcmlog");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("/nonexistent/scan.lcmlog"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace changemon
