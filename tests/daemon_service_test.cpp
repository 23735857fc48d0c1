// changemond as a service, run as a real process on a simulated two-pass scan read from a
// file:// LCM log (no network): journal before publish, bad input counted while the daemon goes
// on, SIGTERM drains and saves, a restart continues from the saved state, and kill -9 at random
// moments loses no event and announces none twice.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <random>
#include <set>
#include <thread>

#include "daemon/lcm/event_message.h"
#include "daemon/lcm/frame_message.h"
#include "daemon/lcm/lcm_log.h"
#include "detection/io/event_json.h"
#include "tests/support/daemon_process.h"
#include "tests/support/test_util.h"

namespace changemon {
namespace {

namespace fs = std::filesystem;

class DaemonServiceTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new test::TempDir;
    auto r = test::runCommand(std::string(CHANGEMON_BIN) + " sim --preset office --seed 23 " +
                              "--frames-per-session 90 --format lcmlog --out " +
                              test::shellQuote(scene_->path()));
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static void TearDownTestSuite() {
    delete scene_;
    scene_ = nullptr;
  }
  static std::string scanLog() { return scene_->path() + "/scan.lcmlog"; }

  // The daemon's command line for a file:// input and output; `speed` 0 = as fast as possible.
  static std::vector<std::string> daemonArgs(const std::string& input, const std::string& output,
                                             const std::string& state, double speed = 0,
                                             std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {
        CHANGEMOND_BIN,
        "--set",
        "lcm.input_url=file://" + input + "?speed=" + std::to_string(speed),
        "--set",
        "lcm.output_url=file://" + output + "?mode=w",
        "--set",
        "state.directory=" + state,
        "--set",
        "service.status_period_s=0.2"};
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  }

  static pid_t spawn(const std::vector<std::string>& args, const std::string& log) {
    return test::spawnProcess(args, log);
  }
  static int waitFor(pid_t pid, double timeout_s) { return test::waitForProcess(pid, timeout_s); }

  static int runDaemon(const std::vector<std::string>& args, const std::string& log,
                       double timeout_s = 300) {
    return waitFor(spawn(args, log), timeout_s);
  }

  static std::vector<status_t> statuses(const std::string& output_log) {
    return test::statusesInLog(output_log);
  }
  static int64_t rejectCount(const status_t& s, const std::string& reason) {
    return test::rejectCountOf(s, reason);
  }

  static test::TempDir* scene_;
};
test::TempDir* DaemonServiceTest::scene_ = nullptr;

// Event sequence numbers that reached the bus in one run's output log (it may be missing or
// end in a torn message when the run was killed).
void collectPublished(const std::string& output_log, std::set<int64_t>* seqs) {
  if (!fs::exists(output_log)) return;
  try {
    LcmLogReader reader(output_log);
    while (auto m = reader.next()) {
      change_event_t msg;
      if (m->channel == "CHANGEMON_EVENTS" && decodeMessage(m->data, &msg))
        seqs->insert(msg.event_seq);
    }
  } catch (const std::exception&) {
  }
}

// Identity of a decision: which instance changed how, decided at which frame.
std::string changeKey(const ChangeEvent& e) {
  return std::to_string(e.instance_id) + "/" + changeKindName(e.kind) + "@" +
         std::to_string(e.utime);
}

TEST_F(DaemonServiceTest, JournalsEveryEventBeforePublishingIt) {
  test::TempDir run;
  ASSERT_EQ(runDaemon(daemonArgs(scanLog(), run / "out.lcmlog", run / "state"), run / "log"), 0);
  auto journal = readEventsJsonl(run / "state/events.jsonl");
  auto published = readEventsFromLcmLog(run / "out.lcmlog");
  ASSERT_FALSE(journal.empty()) << "a two-pass scan with removals gave no events";
  ASSERT_EQ(journal.size(), published.size());
  for (size_t i = 0; i < journal.size(); ++i) {
    EXPECT_EQ(journal[i].event_seq, static_cast<int64_t>(i + 1));
    EXPECT_EQ(eventToJsonLine(journal[i]), eventToJsonLine(published[i]));
  }
  auto st = statuses(run / "out.lcmlog");
  ASSERT_FALSE(st.empty());
  EXPECT_EQ(st.back().frames_received, 180);
  EXPECT_EQ(st.back().frames_integrated, 180);
  EXPECT_EQ(st.back().frames_dropped, 0);  // a file input waits instead of dropping
  EXPECT_EQ(st.back().events_published, static_cast<int64_t>(journal.size()));
  EXPECT_GT(st.back().instances_confirmed, 0);
  EXPECT_GT(st.back().last_save_utime, 0);
  EXPECT_TRUE(st.back().state_error.empty()) << st.back().state_error;
  EXPECT_FALSE(fs::is_empty(run / "state"));
}

TEST_F(DaemonServiceTest, CountsEveryKindOfBadInputAndGoesOn) {
  test::TempDir run;
  // The first 20 good frames, with every kind of bad message mixed in.
  std::vector<RawFrame> good;
  {
    LcmLogReader reader(scanLog());
    while (auto m = reader.next()) {
      rgbd_frame_t msg;
      if (m->channel == "CHANGEMON_FRAMES" && decodeMessage(m->data, &msg))
        good.push_back(toRawFrame(msg));
      if (good.size() == 20) break;
    }
  }
  ASSERT_EQ(good.size(), 20u);
  std::map<std::string, std::function<void(RawFrame&)>> breakers = {
      {"bad_dimensions", [](RawFrame& f) { f.depth_camera.width = 0; }},
      {"depth_size_mismatch", [](RawFrame& f) { f.depth.resize(f.depth.size() - 4); }},
      {"confidence_size_mismatch", [](RawFrame& f) { f.confidence.resize(7); }},
      {"label_size_mismatch", [](RawFrame& f) { f.labels.resize(f.labels.size() - 4); }},
      {"label_aspect_mismatch",
       [](RawFrame& f) {
         f.label_width = f.depth_camera.width;
         f.label_height = f.depth_camera.width;
         f.labels.assign(static_cast<size_t>(f.label_width) * f.label_height * 4, 0);
       }},
      {"bad_intrinsics", [](RawFrame& f) { f.depth_camera.fx = -1; }},
      {"bad_pose", [](RawFrame& f) { f.world_T_camera[0] = 2.0; }},
      {"unknown_camera_axes", [](RawFrame& f) { f.camera_axes = 7; }},
      {"unknown_depth_format", [](RawFrame& f) { f.depth_format = 9; }},
      {"duplicate_segment_id",
       [](RawFrame& f) {
         if (f.segments.size() < 2) f.segments.resize(2);
         f.segments[1].id = f.segments[0].id;
       }},
      {"time_went_backwards", [](RawFrame& f) { f.utime -= 10'000'000; }},
  };
  std::string input = run / "bad.lcmlog";
  {
    LcmLogWriter w(input);
    int k = 0;
    auto it = breakers.begin();
    for (const RawFrame& f : good) {
      w.write(f.utime, "CHANGEMON_FRAMES", toFrameMessage(f));
      if (it == breakers.end()) continue;
      RawFrame bad = f;
      it->second(bad);
      w.write(f.utime, "CHANGEMON_FRAMES", toFrameMessage(bad));
      ++it;
      ++k;
    }
    // A message of another type and a truncated frame on the frames channel.
    query_t q;
    q.utime = 1;
    q.request_id = 2;
    w.write(good.back().utime, "CHANGEMON_FRAMES", q);
    rgbd_frame_t msg = toFrameMessage(good.back());
    std::vector<uint8_t> buf(msg.getEncodedSize());
    msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
    w.write(good.back().utime, "CHANGEMON_FRAMES", buf.data(),
            static_cast<int32_t>(buf.size() / 2));
  }
  ASSERT_EQ(runDaemon(daemonArgs(input, run / "out.lcmlog", run / "state"), run / "log"), 0)
      << test::runCommand("cat " + run / "log").output;
  auto st = statuses(run / "out.lcmlog");
  ASSERT_FALSE(st.empty());
  const status_t& s = st.back();
  EXPECT_EQ(s.frames_integrated, 20);
  for (const auto& [reason, _] : breakers) EXPECT_EQ(rejectCount(s, reason), 1) << reason;
  EXPECT_EQ(rejectCount(s, "unknown_message_type"), 1);
  EXPECT_EQ(rejectCount(s, "malformed_message"), 1);
  EXPECT_EQ(s.frames_rejected, static_cast<int64_t>(breakers.size()) + 2);
  EXPECT_EQ(s.frames_received, 20 + static_cast<int64_t>(breakers.size()) + 2);
  std::string log = test::runCommand("cat " + run / "log").output;
  EXPECT_NE(log.find("rejected frame: bad_pose"), std::string::npos) << log;
}

TEST_F(DaemonServiceTest, SigtermDrainsAndSavesAndTheNextStartContinues) {
  test::TempDir run;
  // Real-time input so the daemon is still busy when the signal comes.
  pid_t pid = spawn(daemonArgs(scanLog(), run / "out1.lcmlog", run / "state", 1.0), run / "log1");
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  ASSERT_EQ(kill(pid, SIGTERM), 0);
  ASSERT_EQ(waitFor(pid, 30), 0) << test::runCommand("cat " + run / "log1").output;
  auto first = statuses(run / "out1.lcmlog");
  ASSERT_FALSE(first.empty());
  int64_t integrated_first = first.back().frames_integrated;
  EXPECT_GT(integrated_first, 0);
  EXPECT_LT(integrated_first, 180);
  EXPECT_GT(first.back().last_save_utime, 0);  // snapshot at shutdown

  ASSERT_EQ(runDaemon(daemonArgs(scanLog(), run / "out2.lcmlog", run / "state"), run / "log2"), 0);
  auto second = statuses(run / "out2.lcmlog");
  ASSERT_FALSE(second.empty());
  // The frames of the first run are recognised as already in the map, the rest integrated.
  EXPECT_EQ(rejectCount(second.back(), "already_integrated"), integrated_first);
  EXPECT_EQ(second.back().frames_integrated, 180 - integrated_first);
  auto journal = readEventsJsonl(run / "state/events.jsonl");
  std::set<int64_t> seqs;
  for (const auto& e : journal) EXPECT_TRUE(seqs.insert(e.event_seq).second) << e.event_seq;

  // The snapshot carried the detectors' evidence too: stopped and restarted, the daemon decides
  // exactly what an uninterrupted run decides, field for field.
  test::TempDir reference;
  ASSERT_EQ(runDaemon(daemonArgs(scanLog(), reference / "out.lcmlog", reference / "state"),
                      reference / "log"),
            0);
  auto expected = readEventsJsonl(reference / "state/events.jsonl");
  ASSERT_EQ(journal.size(), expected.size());
  for (size_t i = 0; i < journal.size(); ++i)
    EXPECT_EQ(eventToJsonLine(journal[i]), eventToJsonLine(expected[i])) << "event " << i;
}

// The kill -9 test publishes over udpm, recorded by lcm-logger, so "reached the bus" means what
// it says (a file:// output loses its buffered tail at a kill). udpm is only allowed inside a
// private network namespace: the outer test re-runs this binary inside one.
TEST_F(DaemonServiceTest, KillNineAtRandomMomentsLosesNoEventAndRepeatsNone) {
  if (!std::getenv("CHANGEMON_IN_NETNS")) {
    char self[4096];
    ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    ASSERT_GT(n, 0);
    self[n] = 0;
    auto r = test::runCommand(test::inPrivateNetworkNamespace(
        "CHANGEMON_IN_NETNS=1 " + test::shellQuote(self) +
        " --gtest_filter=DaemonServiceTest.KillNineAtRandomMomentsLosesNoEventAndRepeatsNone"));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("[  PASSED  ] 1 test"), std::string::npos) << r.output;
    return;
  }
  const std::string bus = "udpm://239.255.76.69:7669?ttl=0";
  test::TempDir reference, run;
  ASSERT_EQ(runDaemon(daemonArgs(scanLog(), reference / "out.lcmlog", reference / "state", 0,
                                 {"--set", "state.snapshot_period_s=0.5"}),
                      reference / "log"),
            0);
  auto expected = readEventsJsonl(reference / "state/events.jsonl");
  ASSERT_FALSE(expected.empty());

  pid_t logger = spawn({"/usr/bin/lcm-logger", "--lcm-url=" + bus, "-c", "CHANGEMON_EVENTS", "-f",
                        run / "bus.lcmlog"},
                       run / "logger.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  auto args = [&](double snapshot_s) {
    auto a = daemonArgs(scanLog(), run / "unused.lcmlog", run / "state", 0,
                        {"--set", "state.snapshot_period_s=" + std::to_string(snapshot_s)});
    for (auto& x : a)
      if (x.rfind("lcm.output_url=", 0) == 0) x = "lcm.output_url=" + bus;
    return a;
  };
  std::mt19937_64 rng(20261213);
  std::uniform_int_distribution<int> delay_ms(150, 1500);
  int kills = 0;
  for (int attempt = 0; attempt < 60 && kills < 20; ++attempt) {
    pid_t pid = spawn(args(0.3), run / "log");
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms(rng)));
    if (kill(pid, SIGKILL) == 0 && waitFor(pid, 10) == -SIGKILL) ++kills;
  }
  EXPECT_EQ(kills, 20);
  ASSERT_EQ(runDaemon(args(60), run / "log"), 0)
      << test::runCommand("tail -30 " + run / "log").output;
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  kill(logger, SIGINT);
  waitFor(logger, 10);

  auto journal = readEventsJsonl(run / "state/events.jsonl");
  std::vector<std::string> got, want;
  for (size_t i = 0; i < journal.size(); ++i) {
    EXPECT_EQ(journal[i].event_seq, static_cast<int64_t>(i + 1)) << "event_seq reused or skipped";
    got.push_back(changeKey(journal[i]));
  }
  for (const auto& e : expected) want.push_back(changeKey(e));
  EXPECT_EQ(got, want) << "the interrupted run decided differently";
  // ... and with the same evidence behind each decision (the snapshots carry the detectors'
  // state, so a restart does not start gathering evidence afresh).
  if (journal.size() == expected.size()) {
    for (size_t i = 0; i < journal.size(); ++i)
      EXPECT_EQ(eventToJsonLine(journal[i]), eventToJsonLine(expected[i])) << "event " << i;
  }
  std::set<int64_t> published_seqs;
  collectPublished(run / "bus.lcmlog", &published_seqs);
  for (const auto& e : journal) EXPECT_TRUE(published_seqs.count(e.event_seq)) << e.event_seq;
}

}  // namespace
}  // namespace changemon
