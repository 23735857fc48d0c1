// changemond as a service, run as a real process on a simulated two-pass scan read from a
// file:// LCM log (no network): journal before publish, bad input counted while the daemon goes
// on, SIGTERM drains and saves, a restart continues from the saved state, and kill -9 at random
// moments loses no event and announces none twice.

#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/inotify.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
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

  // How the kill -9 test draws its kill moments.
  struct KillSchedule {
    // What each interruption sends: SIGKILL (a crash) or SIGTERM (a stop: the run drains its
    // queue, saves and exits 0).
    int signal = SIGKILL;
    int kills = 20;
    double snapshot_period_s = 0.3;  // of the killed runs
    // Kill k of `kills` waits until the run's status (published every 10 ms) reports a frame
    // drawn from the k-th of `kills` equal parts of the scan, then at most this long (> 0); so
    // the kills land all over the scan however fast a run integrates it (a fixed delay lands
    // after the end of a scan integrated in 150 ms, and one gated on the run's own snapshots
    // landed by the machine's speed). Between these come targeted kills:
    int after_frame_max_ms = 5;
    // after every this many, one the moment the run starts writing a snapshot (inotify) once it
    // has reached a frame of the same part ...
    int snapshot_kill_every = 0;
    // ... and, once the reference has decided, one the moment the run appends to its event
    // journal, between the journal's write and fsync and the event's publish.
    int journal_kill_every = 0;
    // The reference must decide at this many distinct frames at least.
    size_t min_decision_frames = 1;
  };
  static void killNineRun(const std::vector<std::string>& settings, const char* test_name,
                          const KillSchedule& schedule);
  // One kill: what it waits for.
  struct KillMoment {
    enum Kind { kFrame, kSnapshotWrite, kJournalWrite } kind = kFrame;
    size_t frame = 0;  // kFrame, kSnapshotWrite: the scan frame the run must have reached
  };
  // The scan's frames: capture times in order, and where the second session starts.
  struct ScanFrames {
    std::vector<int64_t> utimes;
    std::string first_session;
    size_t second_session = 0;  // index of its first frame
    // Frames integrated once `utime` is (those captured up to and including it).
    size_t countUpTo(int64_t utime) const {
      return std::upper_bound(utimes.begin(), utimes.end(), utime) - utimes.begin();
    }
  };
  static ScanFrames scanFrames();
  // The kill moments of a schedule, in order (none without after_frame_max_ms > 0).
  static std::vector<KillMoment> killPlan(const KillSchedule& schedule, const ScanFrames& scan,
                                          const std::vector<ChangeEvent>& expected,
                                          std::mt19937_64& rng);
  struct KillSpread {
    int before_session_change = 0, after_session_change = 0;  // killed runs, by frame reached
  };
  static KillSpread printKillSpread(const char* test_name, const ScanFrames& scan,
                                    const std::vector<int64_t>& reached,
                                    const std::vector<ChangeEvent>& expected,
                                    const std::vector<size_t>& journaled_at_kill);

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

// The newest snapshot generation in a state directory (state-N.chm appears only once complete),
// -1 when there is none.
int64_t newestGeneration(const std::string& dir) {
  int64_t newest = -1;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("state-", 0) == 0 && name.size() > 10 &&
        name.compare(name.size() - 4, 4, ".chm") == 0)
      newest = std::max<int64_t>(newest, std::atoll(name.c_str() + 6));
  }
  return newest;
}

// Whether a snapshot was being written (its temporary file is there: state-N.chm appears only
// by the rename at the end).
bool snapshotInProgress(const std::string& dir) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (entry.path().filename().string().find(".chm.tmp.") != std::string::npos) return true;
  return false;
}

// Wakes the moment a file in a state directory is written whose name holds `part`
// ("events.jsonl": the journal; ".chm.tmp.": a snapshot being written). inotify on the
// directory, so the file need not exist yet.
class StateWriteWatch {
 public:
  explicit StateWriteWatch(const std::string& dir) {
    fd_ = inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
    fs::create_directories(dir);
    if (fd_ >= 0) inotify_add_watch(fd_, dir.c_str(), IN_MODIFY);
  }
  ~StateWriteWatch() {
    if (fd_ >= 0) close(fd_);
  }
  StateWriteWatch(const StateWriteWatch&) = delete;
  StateWriteWatch& operator=(const StateWriteWatch&) = delete;

  // Forgets the writes so far.
  void discardPending() {
    alignas(inotify_event) char buf[4096];
    while (fd_ >= 0 && read(fd_, buf, sizeof buf) > 0) {
    }
  }

  // True at the first such write, false after the timeout or once `give_up()` holds.
  template <class GiveUp>
  bool waitForWrite(const std::string& part, double timeout_s, GiveUp give_up) {
    auto deadline = std::chrono::steady_clock::now() +
                    std::chrono::milliseconds(static_cast<int64_t>(timeout_s * 1000));
    alignas(inotify_event) char buf[4096];
    while (fd_ >= 0 && std::chrono::steady_clock::now() < deadline && !give_up()) {
      pollfd p{fd_, POLLIN, 0};
      if (poll(&p, 1, 5) <= 0) continue;
      ssize_t n = read(fd_, buf, sizeof buf);
      for (ssize_t at = 0; at < n;) {
        const auto* e = reinterpret_cast<const inotify_event*>(buf + at);
        if (e->len > 0 && std::string(e->name).find(part) != std::string::npos) return true;
        at += static_cast<ssize_t>(sizeof(inotify_event) + e->len);
      }
    }
    return false;
  }

 private:
  int fd_ = -1;
};

// Whether a child has exited, without reaping it.
bool hasExited(pid_t pid) {
  siginfo_t info{};
  return waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 &&
         info.si_pid == pid;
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
  // The later pass's first frames, while its relocalisation error is being corrected.
  EXPECT_GT(st.back().frames_unsettled, 0);
  EXPECT_LT(st.back().frames_unsettled, 30);
  EXPECT_EQ(st.back().events_published, static_cast<int64_t>(journal.size()));
  EXPECT_GT(st.back().instances_confirmed, 0);
  EXPECT_GT(st.back().last_save_utime, 0);
  EXPECT_TRUE(st.back().state_error.empty()) << st.back().state_error;
  EXPECT_FALSE(fs::is_empty(run / "state"));
}

TEST_F(DaemonServiceTest, LogsTheSensorsNoisePerSessionAndWarnsWhenTheModelIsOff) {
  // Configured three times too quiet at 2 m (0.3 mm + 0.8 mm/m^2 against the simulator's 1 mm +
  // 2.5 mm/m^2): each pass's log line says so and names the settings that match the sensor.
  test::TempDir run;
  ASSERT_EQ(runDaemon(daemonArgs(scanLog(), run / "out.lcmlog", run / "state", 0,
                                 {"--set", "detection.depth_noise_base=0.0003", "--set",
                                  "detection.depth_noise_quadratic=0.0008"}),
                      run / "log"),
            0);
  const std::string log = test::runCommand("cat " + run / "log").output;
  for (const std::string session : {"t0", "t1"}) {
    const std::string line = "sensor: rig sim session " + session + ": depth noise sigma(d) = ";
    const size_t at = log.find(line);
    ASSERT_NE(at, std::string::npos) << log;
    const std::string rest = log.substr(at, log.find('\n', at) - at);
    EXPECT_NE(rest.find("(0.30 mm + 0.80 mm/m^2); set detection.depth_noise_base: 0.00"),
              std::string::npos)
        << rest;
    const double ratio = std::stod(rest.substr(rest.find(" times the configured") - 4, 4));
    EXPECT_GT(ratio, 2.5) << rest;
    EXPECT_LT(ratio, 3.7) << rest;
  }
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

// A restart that reads again frames in which an instance was removed and then returned decides
// both again: neither may be announced a second time (the journal's last kind of the instance,
// RETURNED, does not make the replayed REMOVED a duplicate). The k-NN detector deciding every 20
// frames removes some instances at its first decision of the second pass and returns them at
// the next; the run is killed once the return is journalled and before any snapshot, so the
// restart replays the whole scan.
TEST_F(DaemonServiceTest, RestartReplayingARemovalAndItsReturnAnnouncesNeitherAgain) {
  const std::vector<std::string> knn = {"--set", "detection.detector=knn",
                                        "--set", "detection.knn_every_frames=20",
                                        "--set", "state.snapshot_period_s=3600"};
  test::TempDir reference, run;
  ASSERT_EQ(runDaemon(daemonArgs(scanLog(), reference / "out.lcmlog", reference / "state", 0, knn),
                      reference / "log"),
            0);
  auto expected = readEventsJsonl(reference / "state/events.jsonl");
  size_t returned_at = 0;  // journal lines up to the first return of a removed instance
  std::set<int64_t> removed;
  for (size_t i = 0; i < expected.size() && returned_at == 0; ++i) {
    if (expected[i].kind == ChangeKind::kRemoved) removed.insert(expected[i].instance_id);
    if (expected[i].kind == ChangeKind::kReturned && removed.count(expected[i].instance_id))
      returned_at = i + 1;
  }
  ASSERT_GT(returned_at, 0u) << "the reference returns no removed instance";
  ASSERT_LT(returned_at, expected.size());

  pid_t pid = spawn(daemonArgs(scanLog(), run / "out1.lcmlog", run / "state", 0, knn), run / "log");
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  auto journalled = [&] {
    const std::string text = test::readTextFile(run / "state/events.jsonl");
    return static_cast<size_t>(std::count(text.begin(), text.end(), '\n'));
  };
  while (journalled() < returned_at && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  ASSERT_EQ(waitFor(pid, 10), -SIGKILL) << "the run ended before it could be killed";
  const size_t before_restart = journalled();
  ASSERT_GE(before_restart, returned_at);
  ASSERT_LT(before_restart, expected.size()) << "killed too late to replay anything undecided";
  ASSERT_LT(newestGeneration(run / "state"), 0) << "a snapshot was saved: nothing is replayed";

  ASSERT_EQ(
      runDaemon(daemonArgs(scanLog(), run / "out2.lcmlog", run / "state", 0, knn), run / "log"), 0);
  auto journal = readEventsJsonl(run / "state/events.jsonl");
  ASSERT_EQ(journal.size(), expected.size()) << "killed after " << before_restart << " events";
  for (size_t i = 0; i < journal.size(); ++i)
    EXPECT_EQ(eventToJsonLine(journal[i]), eventToJsonLine(expected[i])) << "event " << i;
}

// The kill -9 test publishes over udpm, recorded by lcm-logger, so "reached the bus" means what
// it says (a file:// output loses its buffered tail at a kill). udpm is only allowed inside a
// private network namespace: the outer test re-runs this binary (only `test_name`) inside one.
// `settings` are extra --set pairs for every run, the reference included.
void DaemonServiceTest::killNineRun(const std::vector<std::string>& settings, const char* test_name,
                                    const KillSchedule& schedule) {
  if (!std::getenv("CHANGEMON_IN_NETNS")) {
    char self[4096];
    ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    ASSERT_GT(n, 0);
    self[n] = 0;
    auto r = test::runCommand(
        test::inPrivateNetworkNamespace("CHANGEMON_IN_NETNS=1 " + test::shellQuote(self) +
                                        " --gtest_filter=DaemonServiceTest." + test_name));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("[  PASSED  ] 1 test"), std::string::npos) << r.output;
    // The inner run's account of where the kills landed, for the outer log.
    for (size_t at = r.output.find("kill -9 ["); at != std::string::npos;
         at = r.output.find("kill -9 [", at + 1))
      std::printf("%s\n", r.output.substr(at, r.output.find('\n', at) - at).c_str());
    return;
  }
  auto withSettings = [&](std::vector<std::string> extra) {
    for (const auto& kv : settings) extra.insert(extra.end(), {"--set", kv});
    return extra;
  };
  const std::string bus = "udpm://239.255.76.69:7669?ttl=0";
  test::TempDir reference, run;
  ASSERT_EQ(runDaemon(daemonArgs(scanLog(), reference / "out.lcmlog", reference / "state", 0,
                                 withSettings({"--set", "state.snapshot_period_s=0.5"})),
                      reference / "log"),
            0);
  auto expected = readEventsJsonl(reference / "state/events.jsonl");
  ASSERT_FALSE(expected.empty());
  std::set<int64_t> decision_utimes;
  for (const auto& e : expected) decision_utimes.insert(e.utime);
  ASSERT_GE(decision_utimes.size(), schedule.min_decision_frames)
      << "the reference decides at too few moments for the kills to fall between decisions";

  // The status messages go on the bus log too: their last_frame_utime says how far each killed
  // run got, so the test can show that the kills are spread over the scan.
  pid_t logger = spawn({"/usr/bin/lcm-logger", "--lcm-url=" + bus, "-c",
                        "CHANGEMON_EVENTS|CHANGEMON_STATUS", "-f", run / "bus.lcmlog"},
                       run / "logger.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  auto args = [&](double snapshot_s) {
    auto a = daemonArgs(
        scanLog(), run / "unused.lcmlog", run / "state", 0,
        withSettings({"--set", "state.snapshot_period_s=" + std::to_string(snapshot_s)}));
    for (auto& x : a)
      if (x.rfind("lcm.output_url=", 0) == 0) x = "lcm.output_url=" + bus;
    return a;
  };
  std::mt19937_64 rng(20261213);
  std::uniform_int_distribution<int> after_frame_ms(0, schedule.after_frame_max_ms);
  const ScanFrames scan = scanFrames();
  const std::vector<KillMoment> plan = killPlan(schedule, scan, expected, rng);
  ASSERT_FALSE(plan.empty()) << "a kill schedule needs after_frame_max_ms > 0";
  const int planned = static_cast<int>(plan.size());
  test::StatusWatch watch(bus);
  ASSERT_TRUE(watch.good());
  int kills = 0, journal_kills = 0, snapshot_kills = 0;
  std::vector<size_t> journaled_at_kill;
  std::vector<int64_t> reached;  // per killed run, the frame utime of its last status (-1: none)
  std::string moments;           // per run, what its kill waited for (KillMoment::Kind's initial)
  for (int attempt = 0; attempt < planned; ++attempt) {
    const KillMoment moment = plan[size_t(attempt)];  // a failed one (the run was done) is lost
    std::vector<std::string> run_args = args(schedule.snapshot_period_s);
    run_args.insert(run_args.end(), {"--set", "service.status_period_s=0.01"});
    StateWriteWatch writes(run / "state");
    watch.forget();
    // Below the test's priority, so that on a busy machine the test still reacts to a moment
    // (a status, a write) before the run is past it; nice execs the daemon in the same process.
    run_args.insert(run_args.begin(), {"/usr/bin/nice", "-n", "10"});
    pid_t pid = spawn(run_args, run / "log");
    auto exited = [&] { return hasExited(pid); };
    switch (moment.kind) {
      case KillMoment::kJournalWrite:
        writes.waitForWrite("events.jsonl", 20, exited);
        break;
      case KillMoment::kSnapshotWrite:  // the run's next snapshot once it is at the frame
      case KillMoment::kFrame:
        watch.until(
            [&](const status_t& s) { return s.last_frame_utime >= scan.utimes[moment.frame]; }, 20,
            exited);
        if (moment.kind == KillMoment::kFrame) {
          std::this_thread::sleep_for(std::chrono::milliseconds(after_frame_ms(rng)));
        } else {
          writes.discardPending();
          writes.waitForWrite(".chm.tmp.", 20, exited);
        }
        break;
    }
    // A run that is done before its moment is not interrupted (it exits 0 too).
    const bool done = hasExited(pid);
    const int rc = !done && kill(pid, schedule.signal) == 0 ? waitFor(pid, 30) : -1000;
    const int interrupted = schedule.signal == SIGKILL ? -SIGKILL : 0;
    moments += std::string(" ") + "fsj"[moment.kind];
    if (rc != interrupted || done) moments += "(exited " + std::to_string(rc) + ")";
    if (rc == interrupted && !done) {
      ++kills;
      journal_kills += moment.kind == KillMoment::kJournalWrite;
      snapshot_kills += snapshotInProgress(run / "state");
      const std::string lines = test::readTextFile(run / "state/events.jsonl");
      journaled_at_kill.push_back(std::count(lines.begin(), lines.end(), '\n'));
      watch.until([](const status_t&) { return false; }, 0.03);  // what is still in flight
      reached.push_back(watch.seen().empty() ? -1 : watch.seen().back().last_frame_utime);
    }
  }
  // A planned kill fails when the run is done before its moment (nothing left to write).
  EXPECT_GE(kills, schedule.kills) << "of " << planned << " planned";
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
  if (got != want) {
    // Where the two first part, with the interrupted run's log around the restarts, since the
    // whole lists are too long for a failure message.
    size_t i = 0;
    while (i < got.size() && i < want.size() && got[i] == want[i]) ++i;
    std::string around;
    for (size_t j = i; j < i + 8; ++j)
      around += "\n  #" + std::to_string(j + 1) + " got " + (j < got.size() ? got[j] : "-") +
                ", want " + (j < want.size() ? want[j] : "-");
    ADD_FAILURE() << "the interrupted run decided differently: " << got.size() << " events, "
                  << want.size() << " in the reference; first difference at event " << i + 1
                  << around << "\n"
                  << test::runCommand("cut -c1-200 " + run / "state/events.jsonl").output
                  << test::runCommand("grep -E 'journal|state: loaded|starting' " + run / "log" +
                                      " | tail -60")
                         .output;
  }
  // ... and with the same evidence behind each decision (the snapshots carry the detectors'
  // state, so a restart does not start gathering evidence afresh).
  if (journal.size() == expected.size()) {
    for (size_t i = 0; i < journal.size(); ++i)
      EXPECT_EQ(eventToJsonLine(journal[i]), eventToJsonLine(expected[i])) << "event " << i;
  }
  // For a post-mortem: CHANGEMON_KEEP_KILL_RUN=DIR keeps the interrupted run's files there.
  if (const char* keep = std::getenv("CHANGEMON_KEEP_KILL_RUN"))
    test::runCommand("rm -rf " + std::string(keep) + " && cp -r " + run.path() + " " + keep);
  std::set<int64_t> published_seqs;
  collectPublished(run / "bus.lcmlog", &published_seqs);
  for (const auto& e : journal) EXPECT_TRUE(published_seqs.count(e.event_seq)) << e.event_seq;

  const KillSpread spread = printKillSpread(test_name, scan, reached, expected, journaled_at_kill);
  // A kill after an event's journal write and before its publish: the restart re-publishes it.
  const std::string log = test::readTextFile(run / "log");
  int republished = 0;
  for (size_t at = log.find("re-publishing event #"); at != std::string::npos;
       at = log.find("re-publishing event #", at + 1))
    ++republished;
  std::printf(
      "kill -9 [%s]: %d kills at a journal write, %d during a snapshot; %d events re-published "
      "after a restart; kill moments (f frame, s snapshot write, j journal write):%s\n",
      test_name, journal_kills, snapshot_kills, republished, moments.c_str());
  EXPECT_GE(spread.before_session_change, schedule.kills / 4) << "kills not spread over pass 1";
  EXPECT_GE(spread.after_session_change, schedule.kills / 4) << "kills not spread over pass 2";
  if (schedule.journal_kill_every > 0) {
    EXPECT_GE(republished, 1) << "no kill landed between a journal write and its publish";
  }
}

DaemonServiceTest::ScanFrames DaemonServiceTest::scanFrames() {
  ScanFrames scan;
  for (const RawFrame& f : test::framesInLog(scanLog())) {
    if (!scan.utimes.empty() && scan.second_session == 0 && f.session_id != scan.first_session)
      scan.second_session = scan.utimes.size();
    if (scan.utimes.empty()) scan.first_session = f.session_id;
    scan.utimes.push_back(f.utime);
  }
  return scan;
}

std::vector<DaemonServiceTest::KillMoment> DaemonServiceTest::killPlan(
    const KillSchedule& schedule, const ScanFrames& scan, const std::vector<ChangeEvent>& expected,
    std::mt19937_64& rng) {
  std::vector<KillMoment> plan;
  if (schedule.after_frame_max_ms <= 0) return plan;
  size_t first_decision = scan.utimes.size(), last_decision = 0;
  for (const ChangeEvent& e : expected) {
    first_decision = std::min(first_decision, scan.countUpTo(e.utime));
    last_decision = std::max(last_decision, scan.countUpTo(e.utime));
  }
  const size_t part = scan.utimes.size() / schedule.kills;
  for (int k = 0; k < schedule.kills; ++k) {
    const size_t start = k * part;
    auto in_part = [&] {
      return std::min(scan.utimes.size() - 1,
                      start + std::uniform_int_distribution<size_t>(0, part - 1)(rng));
    };
    plan.push_back({KillMoment::kFrame, in_part()});
    auto last_of_group = [&](int every) { return every > 0 && k % every == every - 1; };
    if (last_of_group(schedule.snapshot_kill_every))
      plan.push_back({KillMoment::kSnapshotWrite, in_part()});
    // Only where events are still to come, so the run writes one.
    if (last_of_group(schedule.journal_kill_every) && start >= first_decision &&
        start < last_decision)
      plan.push_back({KillMoment::kJournalWrite});
  }
  return plan;
}

// Where the kills landed: per killed run that got to publish a status, the scan frame it had
// reached (its last status's last_frame_utime), against the session change and the frames the
// reference decided at.
DaemonServiceTest::KillSpread DaemonServiceTest::printKillSpread(
    const char* test_name, const ScanFrames& scan, const std::vector<int64_t>& reached,
    const std::vector<ChangeEvent>& expected, const std::vector<size_t>& journaled_at_kill) {
  KillSpread spread;
  int without_status = 0;
  std::string frames, journaled;
  for (int64_t utime : reached) {
    if (utime < 0) {
      ++without_status;
      continue;
    }
    const size_t frame = scan.countUpTo(utime);
    (frame > scan.second_session ? spread.after_session_change : spread.before_session_change)++;
    frames += " " + std::to_string(frame);
  }
  for (size_t n : journaled_at_kill) journaled += " " + std::to_string(n);
  std::set<size_t> decided;
  for (const auto& e : expected) decided.insert(scan.countUpTo(e.utime));
  std::string decisions;
  for (size_t f : decided) decisions += " " + std::to_string(f);
  std::printf(
      "kill -9 [%s]: %zu killed runs, %d before publishing a status; frame reached:%s; %d "
      "before the session change (frame %zu), %d after; reference decided at frames:%s; events "
      "journaled at each kill:%s\n",
      test_name, reached.size(), without_status, frames.c_str(), spread.before_session_change,
      scan.second_session, spread.after_session_change, decisions.c_str(), journaled.c_str());
  return spread;
}

// A run integrates the whole scan in a few hundred ms, so the kills follow the run's progress:
// kill k lands at a frame of the k-th of 24 parts of the scan (during integration, during a
// snapshot, during a decision, wherever the run is then); after every fourth comes one the
// moment the run starts writing a snapshot and, after every second in the part of the scan
// where events are decided, one the moment it writes an event to its journal, before it
// publishes it.
TEST_F(DaemonServiceTest, KillNineAtRandomMomentsLosesNoEventAndRepeatsNone) {
  KillSchedule schedule;
  schedule.kills = 24;
  schedule.snapshot_period_s = 0.1;
  schedule.snapshot_kill_every = 4;
  schedule.journal_kill_every = 2;
  schedule.min_decision_frames = 5;
  killNineRun({}, "KillNineAtRandomMomentsLosesNoEventAndRepeatsNone", schedule);
}

// A stop is not the end of the pass. SIGTERM, like the end of a file:// input, drains and saves;
// but only the end of the input decides the parts of instances whose visit is still going on
// (and the k-NN classifier's end of session). Decided at a stop, they would come early, on
// fewer rays, and the run after the restart could not take them back: stops at frames all over
// the scan must leave the decisions of an uninterrupted run, field for field.
TEST_F(DaemonServiceTest, SigtermAtRandomFramesDecidesWhatAnUninterruptedRunDecides) {
  KillSchedule schedule;
  schedule.signal = SIGTERM;
  schedule.kills = 16;
  schedule.snapshot_period_s = 0.1;
  schedule.min_decision_frames = 5;
  // A short queue: a stopped run drains only the frames it had read ahead.
  killNineRun({"service.queue_capacity=2"},
              "SigtermAtRandomFramesDecidesWhatAnUninterruptedRunDecides", schedule);
}

// The k-NN classifier keeps a whole session's fresh points and decides from them, so its
// snapshot section is large (MBs) and its decisions come in bursts. knn_every_frames = 20: it
// decides at frames 20, 40, 60 and 80 of the second pass (the first has nothing to compare
// with) and, since 20 does not divide the pass's 90 frames, once more at the end of input
// (with the session-end-only ADDED check); at session end only, all its decisions would come at
// one moment, after the last frame, and kills during the scan would test none of them. Each kill
// waits for a frame drawn from its 24th of the scan, as in the test above, so the kills land all
// over both passes however fast the machine is. (Kills that waited for the run's own snapshot
// and then up to 700 ms landed by the machine's speed: on a loaded one all 24 in the first pass,
// where the classifier decides nothing; on an idle one the scan was done after 23.) A snapshot
// every 0.25 s leaves decisions journalled after the last snapshot, which a restart decides
// again.
TEST_F(DaemonServiceTest, KillNineWithTheKnnDetectorLosesNoEventAndRepeatsNone) {
  KillSchedule schedule;
  schedule.kills = 24;
  schedule.snapshot_period_s = 0.25;
  schedule.min_decision_frames = 5;
  killNineRun({"detection.detector=knn", "detection.knn_every_frames=20"},
              "KillNineWithTheKnnDetectorLosesNoEventAndRepeatsNone", schedule);
}

}  // namespace
}  // namespace changemon
