// `changemon validate` on logs the test writes itself: valid frames, frames with several
// rejection reasons, a truncated message, a message of another type on the frames channel and
// messages on another channel. Runs the real binary and reads its --json summary.
#include <gtest/gtest.h>

#include <cstring>
#include <regex>

#include "daemon/lcm/frame_message.h"
#include "daemon/lcm/frame_wire_check.h"
#include "daemon/lcm/lcm_log.h"
#include "mapping/core/frame_decoder.h"
#include "mapping/io/json_reader.h"
#include "tests/support/test_util.h"

namespace changemon {
namespace {

constexpr const char* kFrames = "CHANGEMON_FRAMES";

// A valid 4x3 frame, 1 m deep everywhere, labels showing segment 5.
RawFrame validFrame(const std::string& rig, int64_t utime) {
  RawFrame f;
  f.utime = utime;
  f.rig_id = rig;
  f.session_id = "s1";
  f.seq = utime / 100;
  f.depth_camera = {4, 3, 5.0, 5.0, 1.5, 1.0};
  for (int i = 0; i < 4; ++i) f.world_T_camera[5 * i] = 1;
  f.depth.resize(4 * 3 * 4);
  const float one = 1.0f;
  for (int i = 0; i < 12; ++i) std::memcpy(&f.depth[4 * i], &one, 4);
  f.label_width = 4;
  f.label_height = 3;
  f.labels.assign(4 * 3 * 4, 0);
  for (int i = 0; i < 12; ++i) f.labels[4 * i] = 5;
  f.segments = {{5, 62, "chair", true, 1.0f}};
  return f;
}

std::vector<uint8_t> encode(const RawFrame& f) {
  rgbd_frame_t msg = toFrameMessage(f);
  std::vector<uint8_t> buf(msg.getEncodedSize());
  msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}

std::string validateCommand(const std::string& args) {
  return test::shellQuote(CHANGEMON_BIN) + " validate " + args;
}

class ValidateCli : public testing::Test {
 protected:
  void writeMixedLog(const std::string& path) {
    LcmLogWriter log(path);
    int64_t t = 0;
    auto put = [&](const RawFrame& f) { log.write(++t, kFrames, toFrameMessage(f)); };
    put(validFrame("a", 100));
    put(validFrame("a", 200));
    // Accepted, with 2 invalid depth pixels and 3 pixels of an unknown segment id.
    RawFrame holes = validFrame("b", 100);
    const float nan = std::nanf(""), minus = -1.0f;
    std::memcpy(&holes.depth[0], &nan, 4);
    std::memcpy(&holes.depth[4], &minus, 4);
    for (int i = 5; i < 8; ++i) holes.labels[4 * i] = 77;
    put(holes);
    RawFrame bad_pose = validFrame("a", 300);
    bad_pose.world_T_camera[0] = 2;  // scaled, not rigid
    put(bad_pose);
    RawFrame short_depth = validFrame("a", 310);
    short_depth.depth.resize(40);
    put(short_depth);
    RawFrame second_short = validFrame("a", 320);
    second_short.depth.clear();
    put(second_short);
    RawFrame aspect = validFrame("a", 330);
    aspect.label_width = 4;  // 4:1 against the depth image's 4:3
    aspect.label_height = 1;
    aspect.labels.assign(4 * 1 * 4, 0);
    put(aspect);
    RawFrame duplicate = validFrame("a", 340);
    duplicate.segments.push_back({5, 1, "cup", true, 1.0f});
    put(duplicate);
    put(validFrame("a", 400));
    put(validFrame("a", 150));  // backwards for rig a (its newest is 400)
    // Truncated: a valid frame without its last 10 bytes.
    std::vector<uint8_t> truncated = encode(validFrame("a", 500));
    truncated.resize(truncated.size() - 10);
    log.write(++t, kFrames, truncated.data(), static_cast<int32_t>(truncated.size()));
    // Another message type on the frames channel.
    query_t query;
    query.utime = 1;
    query.request_id = 7;
    log.write(++t, kFrames, query);
    // Messages on another channel are counted, not decoded.
    log.write(++t, "CHANGEMON_QUERY", query);
    log.write(++t, "CHANGEMON_QUERY", query);
    log.write(++t, "OTHER", query);
  }

  test::TempDir dir_;
};

TEST_F(ValidateCli, JsonSummaryCountsEveryReason) {
  const std::string log = dir_ / "mixed.lcmlog";
  writeMixedLog(log);
  test::CommandResult r = test::runCommand(validateCommand(test::shellQuote(log) + " --json"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  YAML::Node j = parseJson(r.output);
  EXPECT_EQ(j["file"].as<std::string>(), log);
  EXPECT_EQ(j["channel"].as<std::string>(), kFrames);
  EXPECT_EQ(j["frames"].as<int64_t>(), 12);
  EXPECT_EQ(j["accepted"].as<int64_t>(), 4);
  EXPECT_EQ(j["rejected"].as<int64_t>(), 8);
  EXPECT_EQ(j["invalid_depth_pixels"].as<int64_t>(), 2);
  EXPECT_EQ(j["unknown_label_pixels"].as<int64_t>(), 3);
  EXPECT_EQ(j["other_channel_messages"].as<int64_t>(), 3);
  EXPECT_EQ(j["other_channels"]["CHANGEMON_QUERY"].as<int64_t>(), 2);
  EXPECT_EQ(j["other_channels"]["OTHER"].as<int64_t>(), 1);

  const YAML::Node reasons = j["reject_reasons"];
  auto count = [&](const char* reason) { return reasons[reason]["count"].as<int64_t>(); };
  auto example = [&](const char* reason) { return reasons[reason]["example"].as<std::string>(); };
  EXPECT_EQ(count("undecodable_message"), 2);
  EXPECT_EQ(count("bad_pose"), 1);
  EXPECT_EQ(count("depth_size_mismatch"), 2);
  EXPECT_EQ(count("label_aspect_mismatch"), 1);
  EXPECT_EQ(count("duplicate_segment_id"), 1);
  EXPECT_EQ(count("time_went_backwards"), 1);
  EXPECT_EQ(count("bad_dimensions"), 0);
  EXPECT_EQ(count("unknown_camera_axes"), 0);
  // Every reason is listed, so consumers see a stable shape.
  EXPECT_EQ(reasons.size(), static_cast<size_t>(RejectReason::kCount) + 1);
  // The first example of each reason, naming the message and the offending values.
  EXPECT_EQ(example("depth_size_mismatch"),
            "message 5 (rig 'a' seq 3): depth_nbytes 40 != 4*3*4 = 48");
  EXPECT_NE(example("time_went_backwards").find("utime 150 < 400"), std::string::npos);
  EXPECT_NE(example("undecodable_message").find("message 11: "), std::string::npos);
  EXPECT_NE(example("undecodable_message").find("truncated"), std::string::npos);
  EXPECT_EQ(example("bad_dimensions"), "");
}

TEST_F(ValidateCli, TableNamesReasonsAndTotals) {
  const std::string log = dir_ / "mixed.lcmlog";
  writeMixedLog(log);
  test::CommandResult r = test::runCommand(validateCommand(test::shellQuote(log)));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("depth_size_mismatch"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("depth_nbytes 40 != 4*3*4 = 48"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("undecodable_message"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("bad_dimensions"), std::string::npos) << r.output;  // zero: not listed
  EXPECT_TRUE(std::regex_search(r.output, std::regex("\naccepted +4\n"))) << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex("\nrejected +8\n"))) << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex("\ninvalid depth pixels +2 "))) << r.output;
}

TEST_F(ValidateCli, AllValidExitsZero) {
  const std::string log = dir_ / "good.lcmlog";
  {
    LcmLogWriter w(log);
    for (int i = 1; i <= 5; ++i) w.write(i, kFrames, toFrameMessage(validFrame("a", 100 * i)));
  }
  test::CommandResult r = test::runCommand(validateCommand(test::shellQuote(log) + " --json"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  YAML::Node j = parseJson(r.output);
  EXPECT_EQ(j["frames"].as<int64_t>(), 5);
  EXPECT_EQ(j["accepted"].as<int64_t>(), 5);
  EXPECT_EQ(j["rejected"].as<int64_t>(), 0);
}

TEST_F(ValidateCli, ChannelOption) {
  const std::string log = dir_ / "renamed.lcmlog";
  {
    LcmLogWriter w(log);
    w.write(1, "RIG7_FRAMES", toFrameMessage(validFrame("a", 100)));
    RawFrame bad = validFrame("a", 200);
    bad.camera_axes = 5;
    w.write(2, "RIG7_FRAMES", toFrameMessage(bad));
  }
  test::CommandResult r =
      test::runCommand(validateCommand(test::shellQuote(log) + " --channel RIG7_FRAMES --json"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  YAML::Node j = parseJson(r.output);
  EXPECT_EQ(j["frames"].as<int64_t>(), 2);
  EXPECT_EQ(j["reject_reasons"]["unknown_camera_axes"]["count"].as<int64_t>(), 1);
  // On the default channel there are no frames; the report says which channels exist.
  r = test::runCommand(validateCommand(test::shellQuote(log)));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("no messages on channel CHANGEMON_FRAMES"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("RIG7_FRAMES (2)"), std::string::npos) << r.output;
}

TEST_F(ValidateCli, UsageAndFileErrorsExitTwo) {
  const std::string missing = dir_ / "missing.lcmlog";
  test::CommandResult r = test::runCommand(validateCommand(test::shellQuote(missing)));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find(missing), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("no such file"), std::string::npos) << r.output;

  r = test::runCommand(validateCommand(""));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("missing FILE.lcmlog"), std::string::npos) << r.output;

  r = test::runCommand(validateCommand("x.lcmlog --bogus"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown option --bogus"), std::string::npos) << r.output;

  const std::string not_a_log = dir_ / "notes.txt";
  FILE* f = std::fopen(not_a_log.c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fputs("this is not an LCM log\n", f);
  std::fclose(f);
  r = test::runCommand(validateCommand(test::shellQuote(not_a_log)));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("holds no LCM events"), std::string::npos) << r.output;
}

// The wire check in front of LCM's decoder: lengths that would make it allocate gigabytes, or
// throw, are reported by name instead.
TEST(FrameWireCheck, RejectsHostileLengthsByName) {
  std::vector<uint8_t> good = encode(validFrame("a", 100));
  EXPECT_EQ(frameWireProblem(good.data(), good.size()), "");
  rgbd_frame_t msg;
  std::string problem;
  ASSERT_TRUE(decodeFrameMessage(good, &msg, &problem)) << problem;
  EXPECT_EQ(msg.rig_id, "a");

  // rig_id's length field sits right after the 8-byte fingerprint and the 8-byte utime.
  auto withInt32At = [&](size_t offset, int32_t v) {
    std::vector<uint8_t> b = good;
    for (int i = 0; i < 4; ++i) b[offset + i] = static_cast<uint8_t>(uint32_t(v) >> (24 - 8 * i));
    return b;
  };
  std::vector<uint8_t> b = withInt32At(16, 0);
  EXPECT_EQ(frameWireProblem(b.data(), b.size()), "rig_id length 0 < 1");
  EXPECT_FALSE(decodeFrameMessage(b, &msg, &problem));
  // depth_nbytes: after rig_id "a" (4+2), session_id "s1" (4+3), seq, camera, pose, axes, format.
  const size_t depth_nbytes_at = 16 + 6 + 7 + 8 + 40 + 128 + 2;
  b = withInt32At(depth_nbytes_at, 2000000000);
  EXPECT_NE(frameWireProblem(b.data(), b.size()).find("depth_nbytes 2000000000 > "),
            std::string::npos)
      << frameWireProblem(b.data(), b.size());
  b = withInt32At(depth_nbytes_at, -4);
  EXPECT_EQ(frameWireProblem(b.data(), b.size()), "depth_nbytes -4 < 0");
  b = good;
  b.push_back(0);
  EXPECT_EQ(frameWireProblem(b.data(), b.size()), "1 bytes after the message");
  b = good;
  b[0] ^= 1;
  EXPECT_NE(frameWireProblem(b.data(), b.size()).find("fingerprint"), std::string::npos);
  // Every truncation is reported, never decoded.
  for (size_t n = 0; n < good.size(); ++n) {
    std::vector<uint8_t> cut(good.begin(), good.begin() + n);
    EXPECT_NE(frameWireProblem(cut.data(), cut.size()), "") << n;
    EXPECT_FALSE(decodeFrameMessage(cut, &msg, &problem)) << n;
  }
}

}  // namespace
}  // namespace changemon
