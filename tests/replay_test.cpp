// `changemon replay` end to end through the binary: scans written to disk, replayed into an LCM
// log, and the log read back frame for frame against what the scan readers return.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "daemon/lcm/frame_message.h"
#include "daemon/lcm/lcm_log.h"
#include "daemon/lcm/scan_source.h"
#include "mapping/io/arkit_scan_writer.h"
#include "mapping/io/frames_scan_writer.h"
#include "mapping/io/panoptic_labels.h"
#include "mapping/io/raw_frame_access.h"

#include "tests/support/test_util.h"

namespace changemon {
namespace {

namespace fs = std::filesystem;

using test::TempDir;

struct RunResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

RunResult run(const std::string& args) {
  RunResult r;
  const std::string command = std::string(CHANGEMON_BIN) + " " + args + " 2>&1";
  FILE* p = popen(command.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

RawFrame makeFrame(int k) {
  RawFrame f;
  constexpr int w = 16, h = 12;
  f.depth_camera = {w, h, 14.0, 14.5, 7.5, 5.5};
  Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();
  pose.block<3, 3>(0, 0) = Eigen::AngleAxisd(0.1 * k, Eigen::Vector3d::UnitY()).toRotationMatrix();
  pose.block<3, 1>(0, 3) = Eigen::Vector3d(0.1 * k, 0, 1);
  setWorldTCamera(pose, CameraAxes::kOpenCv, &f);
  f.depth_format = static_cast<int8_t>(DepthFormat::kU16Millimeters);
  f.depth.resize(2 * w * h);
  for (int i = 0; i < w * h; ++i) {
    const uint16_t mm = static_cast<uint16_t>(1000 + 10 * i + k);
    f.depth[2 * i] = mm & 0xff;
    f.depth[2 * i + 1] = mm >> 8;
  }
  f.confidence.assign(w * h, 2);
  f.confidence[k] = 1;
  cv::Mat ids(h, w, CV_32SC1, cv::Scalar(0));
  ids(cv::Rect(2, 2, 5, 4)).setTo(7 + k);
  setLabelImage(ids, &f);
  f.segments = {{7 + k, 56, "chair", true, 0.9f}};
  return f;
}

// Checks the log frame for frame against the reader; returns the number of frames in the log.
size_t expectLogMatchesReader(const std::string& log_path, const ScanReader& reader,
                              const std::vector<size_t>& indices, const std::string& channel) {
  LcmLogReader log(log_path);
  size_t n = 0;
  while (auto m = log.next()) {
    EXPECT_EQ(m->channel, channel);
    rgbd_frame_t msg;
    EXPECT_TRUE(decodeMessage(m->data, &msg));
    if (n >= indices.size()) {
      ADD_FAILURE() << "more frames in the log than expected";
      break;
    }
    const RawFrame got = toRawFrame(msg);
    const RawFrame want = reader.read(indices[n]);
    EXPECT_EQ(m->timestamp, want.utime) << "log time is the frame utime";
    EXPECT_EQ(got.utime, want.utime);
    EXPECT_EQ(got.seq, want.seq);
    EXPECT_EQ(got.session_id, want.session_id);
    EXPECT_EQ(got.rig_id, want.rig_id);
    EXPECT_EQ(got.depth_camera.width, want.depth_camera.width);
    EXPECT_EQ(got.depth_camera.height, want.depth_camera.height);
    EXPECT_EQ(got.depth_camera.fx, want.depth_camera.fx);
    EXPECT_EQ(got.world_T_camera, want.world_T_camera);
    EXPECT_EQ(got.camera_axes, want.camera_axes);
    EXPECT_EQ(got.depth_format, want.depth_format);
    EXPECT_EQ(got.depth, want.depth);
    EXPECT_EQ(got.confidence, want.confidence);
    EXPECT_EQ(got.label_width, want.label_width);
    EXPECT_EQ(got.label_height, want.label_height);
    EXPECT_EQ(got.labels, want.labels);
    EXPECT_EQ(got.segments.size(), want.segments.size());
    EXPECT_EQ(got.color_format, want.color_format);
    EXPECT_EQ(got.color, want.color);
    ++n;
  }
  return n;
}

TEST(Replay, FramesScanToLogFrameForFrame) {
  TempDir dir;
  const std::string scan = dir.path() + "/pass1";
  FramesScanWriter writer(scan);
  for (int k : {0, 1, 2, 4, 5}) writer.write(k, makeFrame(k));  // frame 3 missing: a gap
  const std::string log = dir.path() + "/x.lcmlog";
  const RunResult r = run("replay " + scan + " --format frames --out " + log +
                          " --rate max --fps 10 --start-utime 1000000 --rig rigB");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("published  5 frames"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("skipped    0 frames"), std::string::npos) << r.output;

  ScanOptions options;
  options.fps = 10;
  options.start_utime = 1000000;
  options.rig_id = "rigB";
  auto reader = openScan(scan, "frames", options);
  ASSERT_EQ(reader->size(), 5u);
  EXPECT_EQ(expectLogMatchesReader(log, *reader, {0, 1, 2, 3, 4}, "CHANGEMON_FRAMES"), 5u);
  // The numbers themselves, not only reader == log: utime from k at 10 fps, session = folder.
  LcmLogReader check(log);
  std::vector<int64_t> utimes, seqs;
  while (auto m = check.next()) {
    rgbd_frame_t msg;
    ASSERT_TRUE(decodeMessage(m->data, &msg));
    utimes.push_back(msg.utime);
    seqs.push_back(msg.seq);
    EXPECT_EQ(msg.session_id, "pass1");
    EXPECT_EQ(msg.rig_id, "rigB");
  }
  EXPECT_EQ(utimes, (std::vector<int64_t>{1000000, 1100000, 1200000, 1400000, 1500000}));
  EXPECT_EQ(seqs, (std::vector<int64_t>{0, 1, 2, 4, 5}));
}

TEST(Replay, ArkitScanToLogAndTheLogRepublished) {
  TempDir dir;
  const std::string scan = dir.path() + "/arkit_scan";
  ArkitScanWriter writer(scan);
  for (int k = 0; k < 4; ++k) writer.write(k, makeFrame(k));
  const std::string log = dir.path() + "/a.lcmlog";
  RunResult r = run("replay " + scan + " --format arkit --out " + log +
                    " --rate max --session s7 --channel MY_FRAMES");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ScanOptions options;
  options.session_id = "s7";
  auto reader = openScan(scan, "arkit", options);
  EXPECT_EQ(expectLogMatchesReader(log, *reader, {0, 1, 2, 3}, "MY_FRAMES"), 4u);

  // --format lcmlog: the frames come back unchanged (their own rig and session).
  const std::string log2 = dir.path() + "/b.lcmlog";
  r = run("replay " + log + " --format lcmlog --out " + log2);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto log_reader = openScan(log, "lcmlog", {});
  ASSERT_EQ(log_reader->size(), 4u);
  EXPECT_EQ(log_reader->read(2).session_id, "s7");
  EXPECT_EQ(expectLogMatchesReader(log2, *log_reader, {0, 1, 2, 3}, "CHANGEMON_FRAMES"), 4u);
}

TEST(Replay, BrokenFrameIsSkippedNamedAndGivesExitCode1) {
  TempDir dir;
  const std::string scan = dir.path() + "/broken";
  FramesScanWriter writer(scan);
  for (int k = 0; k < 4; ++k) writer.write(k, makeFrame(k));
  {
    FILE* f = std::fopen((scan + "/frame-000002.depth.png").c_str(), "wb");
    ASSERT_NE(f, nullptr);
    std::fputs("truncated", f);
    std::fclose(f);
  }
  const std::string log = dir.path() + "/x.lcmlog";
  const RunResult r = run("replay " + scan + " --format frames --out " + log + " --rate max");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("error: " + scan + "/frame-000002.depth.png"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("skipped    1 frames"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("skipped " + scan + "/frame-000002.depth.png"), std::string::npos)
      << r.output;
  auto reader = openScan(scan, "frames", {});
  EXPECT_EQ(expectLogMatchesReader(log, *reader, {0, 1, 3}, "CHANGEMON_FRAMES"), 3u);
}

TEST(Replay, FrameTheDecoderWouldRejectIsSkippedWithItsReason) {
  TempDir dir;
  const std::string scan = dir.path() + "/scan";
  FramesScanWriter writer(scan);
  writer.write(0, makeFrame(0));
  RawFrame bad = makeFrame(1);
  bad.world_T_camera[0] = 2;  // not a rotation
  writer.write(1, bad);
  const RunResult r = run("replay " + scan + " --out " + dir.path() + "/x.lcmlog");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("frame-000001.depth.png: bad_pose"), std::string::npos) << r.output;
  const RunResult all = run("replay " + scan + " --out " + dir.path() + "/y.lcmlog --no-validate");
  EXPECT_EQ(all.exit_code, 0) << all.output;
}

TEST(Replay, RateMultipleFollowsTheFrameTimestamps) {
  TempDir dir;
  const std::string scan = dir.path() + "/scan";
  FramesScanWriter writer(scan);
  for (int k = 0; k < 5; ++k) writer.write(k, makeFrame(k));
  // 5 frames at 10 fps span 0.4 s of scan time: at 2x that is at least 0.2 s of wall time.
  const auto start = std::chrono::steady_clock::now();
  const RunResult r =
      run("replay " + scan + " --fps 10 --rate 2x --quiet --out " + dir.path() + "/x.lcmlog");
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_GE(s, 0.2);
  EXPECT_EQ(r.output, "");  // --quiet, and nothing went wrong
}

TEST(Replay, LogSourceSkipsTruncatedFramesAndIgnoresOtherTypes) {
  TempDir dir;
  const std::string log = dir.path() + "/in.lcmlog";
  {
    LcmLogWriter w(log);
    RawFrame f = makeFrame(0);
    f.utime = 10;
    f.session_id = "rec";
    w.write(10, "CHANGEMON_FRAMES", toFrameMessage(f));
    std::vector<uint8_t> buf(toFrameMessage(f).getEncodedSize());
    toFrameMessage(f).encode(buf.data(), 0, static_cast<int>(buf.size()));
    w.write(20, "CHANGEMON_FRAMES", buf.data(), 100);  // truncated frame
    query_t q;
    q.utime = 30;
    q.request_id = 1;
    w.write(30, "CHANGEMON_QUERY", q);  // another type: not a frame
    f.utime = 40;
    w.write(40, "OTHER_FRAMES", toFrameMessage(f));
  }
  auto reader = openScan(log, "auto", {});
  ASSERT_EQ(reader->size(), 3u);  // every rgbd_frame_t, whatever its channel
  EXPECT_EQ(reader->read(2).utime, 40);
  EXPECT_EQ(reader->read(0).session_id, "rec");  // recorded ids are kept
  EXPECT_THROW(reader->read(1), ScanError);
  const RunResult r = run("replay " + log + " --out " + dir.path() + "/out.lcmlog");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find(log + ": message 2 on CHANGEMON_FRAMES is not a well-formed"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("published  2 frames"), std::string::npos) << r.output;
}

TEST(Replay, PublishesToAnLcmUrl) {
  TempDir dir;
  const std::string scan = dir.path() + "/scan";
  FramesScanWriter writer(scan);
  for (int k = 0; k < 3; ++k) writer.write(k, makeFrame(k));
  const RunResult r = run("replay " + scan + " --lcm-url memq:// --rate max");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("-> memq://"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("published  3 frames"), std::string::npos) << r.output;
  const RunResult bad = run("replay " + scan + " --lcm-url nosuch://x --rate max");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("nosuch://x"), std::string::npos) << bad.output;
}

TEST(Replay, UsageErrorsAndEmptyScansExitWith2) {
  TempDir dir;
  fs::create_directories(dir.path() + "/empty/RGB");
  EXPECT_EQ(run("replay " + dir.path() + "/empty --format arkit --out " + dir.path() + "/x.lcmlog")
                .exit_code,
            2);
  const RunResult bad_rate = run("replay " + dir.path() + "/empty --rate fast");
  EXPECT_EQ(bad_rate.exit_code, 2);
  EXPECT_NE(bad_rate.output.find("--rate"), std::string::npos) << bad_rate.output;
  EXPECT_EQ(run("replay " + dir.path() + "/nothing_here --format frames").exit_code, 2);
  EXPECT_EQ(run("replay " + dir.path() + "/empty --format kinect").exit_code, 2);
  EXPECT_EQ(run("replay").exit_code, 2);
}

}  // namespace
}  // namespace changemon
