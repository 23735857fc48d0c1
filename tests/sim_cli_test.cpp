// `changemon sim` end to end: byte-identical output for a seed, frames that come back through
// the folder readers and the decoder onto the simulated surfaces (both folder formats), the
// LCM log of all passes, and clear errors for bad options.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "daemon/lcm/frame_message.h"
#include "daemon/lcm/lcm_log.h"
#include "mapping/core/frame_decoder.h"
#include "mapping/io/scan_reader.h"
#include "mapping/simulation/ground_truth.h"
#include "mapping/simulation/simulator.h"
#include "tests/support/test_util.h"

namespace changemon {
namespace {

using test::runCommand;
using test::TempDir;

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string sim(const std::string& args) { return std::string(CHANGEMON_BIN) + " sim " + args; }

TEST(SimCli, SameSeedGivesIdenticalBytes) {
  TempDir dir;
  for (const char* name : {"a", "b"}) {
    auto r = runCommand(sim("--preset lab --seed 17 --frames-per-session 3 --out " + dir / name));
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  auto r = runCommand(sim("--preset lab --seed 18 --frames-per-session 3 --out " + dir / "c"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string a = readFile(dir / "a/scan.lcmlog"), b = readFile(dir / "b/scan.lcmlog");
  EXPECT_GT(a.size(), 6u * 256 * 192 * 4);
  EXPECT_EQ(a, b);
  EXPECT_EQ(readFile(dir / "a/ground_truth.json"), readFile(dir / "b/ground_truth.json"));
  EXPECT_NE(a, readFile(dir / "c/scan.lcmlog"));
  EXPECT_NE(readFile(dir / "a/ground_truth.json"), readFile(dir / "c/ground_truth.json"));
}

TEST(SimCli, LcmLogHoldsAllPassesInOrderWithGroundTruth) {
  TempDir dir;
  auto r =
      runCommand(sim("--preset office --seed 23 --frames-per-session 2 --sessions 3 --fps 60 "
                     "--out " +
                     dir.path()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  LcmLogReader reader(dir / "scan.lcmlog");
  std::vector<std::string> sessions;
  int64_t last = 0;
  FrameDecoder decoder;
  while (auto m = reader.next()) {
    EXPECT_EQ(m->channel, "CHANGEMON_FRAMES");
    rgbd_frame_t msg;
    ASSERT_TRUE(decodeMessage(m->data, &msg));
    EXPECT_EQ(m->timestamp, msg.utime);
    EXPECT_GT(msg.utime, last);
    last = msg.utime;
    EXPECT_EQ(msg.rig_id, "sim");
    sessions.push_back(msg.session_id);
    DecodeResult d = decoder.decode(toRawFrame(msg));
    ASSERT_TRUE(d.ok()) << d.detail;
    EXPECT_EQ(d.frame->width(), 256);
    EXPECT_NEAR(d.frame->camera.fx, 212, 1);
  }
  EXPECT_EQ(sessions, (std::vector<std::string>{"t0", "t0", "t1", "t1", "t2", "t2"}));
  const GroundTruth gt = loadGroundTruth(dir / "ground_truth.json");
  ASSERT_EQ(gt.sessions.size(), 3u);
  EXPECT_EQ(gt.sessions[1].frame_period_us, 16667);
  EXPECT_EQ(gt.scene, "office-seed23");
  int monitored = 0, removed = 0;
  for (const auto& o : gt.objects) {
    monitored += o.monitored;
    removed += o.change == "removed";
    if (o.monitored) {
      EXPECT_EQ(o.visible_fraction.size(), 3u) << o.gt_id;
    }
  }
  EXPECT_GT(monitored, 20);
  EXPECT_GT(removed, 3);
}

// A pixel's depth back-projected through the reader's pose and the decoder lands on the
// simulated surface: the ray from the camera towards it ends there, on an object of the
// pixel's class.
void checkFolderFormat(const std::string& format, double tolerance_m) {
  TempDir dir;
  auto r = runCommand(sim("--preset office --seed 29 --clean --frames-per-session 2 --format " +
                          format + " --out " + dir.path()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  sim::SimOptions options;
  options.preset = "office";
  options.seed = 29;
  options.frames_per_session = 2;
  options.setNoiseLevel("clean");
  sim::Simulator simulator(options);
  int checked = 0;
  for (int s = 0; s < 2; ++s) {
    ScanOptions so;
    so.on_warning = [](const std::string&) {};
    auto reader = openFolderScan(dir / ("t" + std::to_string(s)), format, so);
    ASSERT_EQ(reader->size(), 2u);
    const sim::Scene& scene = simulator.scenes()[s];
    for (size_t k = 0; k < reader->size(); ++k) {
      DecodeResult d = decodeFrame(reader->read(k));
      ASSERT_TRUE(d.ok()) << d.detail;
      const DecodedFrame& f = *d.frame;
      const Eigen::Vector3d eye = f.world_T_camera.translation();
      for (int v = 3; v < f.height(); v += 17)
        for (int u = 4; u < f.width(); u += 19) {
          const int i = v * f.width() + u;
          if (f.depth_m[i] <= 0) continue;
          const Eigen::Vector3d p = f.world_T_camera * pixelToCamera(f.camera, u, v, f.depth_m[i]);
          // In front of the camera, along its viewing direction.
          EXPECT_GT((p - eye).dot(f.world_T_camera.linear().col(2)), 0);
          sim::RayHit hit;
          const Eigen::Vector3d dir = (p - eye).normalized();
          ASSERT_TRUE(scene.castRay(eye, dir, 1e-6, &hit));
          EXPECT_NEAR(hit.t, (p - eye).norm(), tolerance_m) << format << " pixel " << u << "," << v;
          const int16_t seg = f.segment_index[i];
          if (seg >= 0 && std::abs(hit.t - (p - eye).norm()) < tolerance_m) {
            EXPECT_EQ(f.segments[seg].category, scene.objects[hit.object].category);
          }
          ++checked;
        }
    }
  }
  EXPECT_GT(checked, 500);
}

TEST(SimCli, FramesFormatBackProjectsOntoTheSurface) { checkFolderFormat("frames", 0.002); }
TEST(SimCli, ArkitFormatBackProjectsOntoTheSurface) { checkFolderFormat("arkit", 0.002); }

TEST(SimCli, BadOptionsAreNamed) {
  TempDir dir;
  auto r = runCommand(sim("--preset garage --seed 1 --out " + dir.path()));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("garage"), std::string::npos) << r.output;
  r = runCommand(sim("--seed 1 --fps 25 --out " + dir.path()));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("fps"), std::string::npos) << r.output;
  r = runCommand(sim("--seed 1 --format ply --out " + dir.path()));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--format"), std::string::npos) << r.output;
  r = runCommand(sim("--out " + dir.path()));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--seed"), std::string::npos) << r.output;
  r = runCommand(sim("--seed 1 --registration-error-m -1 --out " + dir.path()));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("registration_error_m"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace changemon
