// changemond with its state directory on a disk that fills up and frees again, inside a private
// user, mount and network namespace (so the test can mount a tmpfs and fill it without root, and
// use udpm): while the disk is full the daemon goes on deciding and publishing, reports the
// state error in its status and loudly in its log; once there is space again it writes the
// pending journal lines and a new snapshot by itself. At the end the journal is complete (equal
// to an undisturbed run's), the bus carried every event once, and nothing stored before the disk
// filled was lost.

#include <gtest/gtest.h>

#include <map>
#include <set>

#include "daemon/lcm/event_message.h"
#include "daemon/lcm/frame_message.h"
#include "detection/io/event_json.h"
#include "mapping/io/state_store.h"
#include "tests/support/daemon_process.h"

namespace changemon {
namespace {

const char* kBus = "udpm://239.255.76.74:7674?ttl=0&recv_buf_size=8388608";
constexpr int kFrames = 180;

std::vector<std::string> daemonArgs(const std::string& input, const std::string& output,
                                    const std::string& state) {
  // The live run ends with a stop, which does not end the pass; so must the reference's log.
  return test::daemonCommand(
      input, output, state,
      {"mapping.n_discard=200", "service.queue_capacity=" + std::to_string(kFrames),
       "service.status_period_s=0.2", "state.snapshot_period_s=0.5",
       "service.input_end_ends_pass=false"});
}

TEST(DaemonFullDisk, KeepsPublishingWhileTheStateDiskIsFullAndCatchesUpWhenItIsFreed) {
  if (test::rerunInPrivateNetworkNamespace(
          "DaemonFullDisk.KeepsPublishingWhileTheStateDiskIsFullAndCatchesUpWhenItIsFreed",
          /*mount_namespace=*/true))
    return;
  test::TempDir dir;
  const std::string scan = test::simulateLabScene(dir.path());
  ASSERT_FALSE(scan.empty());

  // The undisturbed run gives the events to expect, and the frames where they are decided.
  ASSERT_EQ(test::waitForProcess(
                test::spawnProcess(daemonArgs("file://" + scan + "?speed=0",
                                              "file://" + dir / "reference.lcmlog" + "?mode=w",
                                              dir / "reference-state"),
                                   dir / "reference.log"),
                120),
            0);
  auto expected = readEventsJsonl(dir / "reference-state/events.jsonl");
  ASSERT_GE(expected.size(), 4u) << "the scene must decide a few events for this test";
  std::map<int64_t, int> frame_of_utime;  // utime -> 1-based frame count when integrated
  {
    LcmLogReader reader(scan);
    int k = 0;
    while (auto m = reader.next()) {
      rgbd_frame_t msg;
      if (m->channel == "CHANGEMON_FRAMES" && decodeMessage(m->data, &msg))
        frame_of_utime[msg.utime] = ++k;
    }
  }
  // Fill the disk right after the first event is journalled; free it before the last one.
  const int fill_at = frame_of_utime.at(expected.front().utime) + 1;
  const int free_at = frame_of_utime.at(expected.back().utime) - 1;
  ASSERT_LT(fill_at + 20, free_at);

  const std::string state = dir / "state";
  std::filesystem::create_directories(state);
  auto mount = test::runCommand("mount -t tmpfs -o size=64m tmpfs " + test::shellQuote(state));
  ASSERT_EQ(mount.exit_code, 0) << "cannot mount a tmpfs in the namespace: " << mount.output;

  test::StatusWatch watch(kBus);
  ASSERT_TRUE(watch.good());
  pid_t logger = test::spawnProcess({"/usr/bin/lcm-logger", std::string("--lcm-url=") + kBus, "-c",
                                     "CHANGEMON_EVENTS", "-f", dir / "bus.lcmlog"},
                                    dir / "logger.log");
  pid_t daemon = test::spawnProcess(daemonArgs(kBus, kBus, state), dir / "daemon.log");
  ASSERT_TRUE(test::waitForLogLine(dir / "daemon.log", "changemond: listening", 30));
  // Paced so that the phases below are several status periods long.
  std::thread replay([&] {
    auto r = test::runCommand(std::string(CHANGEMON_BIN) + " replay " + test::shellQuote(scan) +
                              " --format lcmlog --rate 15fps --quiet --lcm-url " +
                              test::shellQuote(kBus));
    EXPECT_EQ(r.exit_code, 0) << r.output;
  });

  // Phase 1: room on the disk; the first event is journalled and a snapshot is written.
  ASSERT_TRUE(watch.until(
      [&](const status_t& s) {
        return s.frames_integrated >= fill_at && s.events_published >= 1 && s.last_save_utime > 0;
      },
      60));
  const status_t before_fill = watch.seen().back();
  const auto journal_before = test::readTextFile(state + "/events.jsonl");
  const int64_t generation_before = StateStore(state).loadNewestValid().generation;
  ASSERT_GT(generation_before, 0);
  // The daemon may be halfway through a snapshot's temporary file when the filler takes the last
  // block; it then deletes that file, which frees its blocks again. So top the filler up until
  // the disk reads full: after that, no snapshot fits (it needs more than the part that failed).
  long long avail_kb = -1;
  for (int attempt = 0; attempt < 50; ++attempt) {
    test::runCommand("dd if=/dev/zero of=" + test::shellQuote(state + "/filler") +
                     " bs=64k oflag=append conv=notrunc 2>/dev/null; sync");
    auto df = test::runCommand("df --output=avail -k " + test::shellQuote(state) + " | tail -1");
    avail_kb = std::stoll(df.output);
    if (avail_kb <= 64) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_LE(avail_kb, 64) << "the disk did not fill";

  // Phase 2: full. The status must say so, and events must still be published.
  ASSERT_TRUE(watch.until([](const status_t& s) { return !s.state_error.empty(); }, 30))
      << "no state error reported with a full disk";
  const status_t first_error = watch.seen().back();
  ASSERT_TRUE(watch.until([&](const status_t& s) { return s.frames_integrated >= free_at; }, 60));
  const status_t while_full = watch.seen().back();
  EXPECT_FALSE(while_full.state_error.empty());
  EXPECT_NE(while_full.state_error.find("No space left"), std::string::npos)
      << while_full.state_error;
  EXPECT_GT(while_full.events_published, before_fill.events_published)
      << "no event was published while the disk was full";
  EXPECT_EQ(while_full.last_save_utime, first_error.last_save_utime) << "a snapshot fit?";

  // Phase 3: space again. The daemon retries by itself: the error clears and a snapshot is saved.
  std::filesystem::remove(state + "/filler");
  EXPECT_TRUE(watch.until(
      [&](const status_t& s) {
        return s.state_error.empty() && s.last_save_utime > while_full.last_save_utime &&
               s.frames_integrated == kFrames;
      },
      60))
      << "state error: " << watch.seen().back().state_error;
  replay.join();
  ASSERT_EQ(kill(daemon, SIGTERM), 0);
  EXPECT_EQ(test::waitForProcess(daemon, 30), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  kill(logger, SIGINT);
  test::waitForProcess(logger, 10);

  std::set<std::string> errors;
  for (const status_t& s : watch.seen())
    if (!s.state_error.empty()) errors.insert(s.state_error);
  for (const auto& e : errors) std::printf("state error reported: %s\n", e.c_str());
  const std::string log = test::readTextFile(dir / "daemon.log");
  EXPECT_NE(log.find("STATE DIRECTORY PROBLEM"), std::string::npos) << log;
  EXPECT_NE(log.find("state directory usable again"), std::string::npos) << log;

  // The journal is complete, in order and what the undisturbed run decided; it starts with what
  // was stored before the disk filled; the bus carried each event exactly once.
  auto journal = readEventsJsonl(state + "/events.jsonl");
  ASSERT_EQ(journal.size(), expected.size());
  for (size_t i = 0; i < journal.size(); ++i) {
    EXPECT_EQ(journal[i].event_seq, static_cast<int64_t>(i + 1));
    EXPECT_EQ(eventToJsonLine(journal[i]), eventToJsonLine(expected[i])) << "event " << i;
  }
  EXPECT_EQ(test::readTextFile(state + "/events.jsonl").rfind(journal_before, 0), 0u);
  auto recorded = readEventsFromLcmLog(dir / "bus.lcmlog", "CHANGEMON_EVENTS");
  ASSERT_EQ(recorded.size(), journal.size());
  for (size_t i = 0; i < journal.size(); ++i)
    EXPECT_EQ(eventToJsonLine(recorded[i]), eventToJsonLine(journal[i])) << "event " << i;
  LoadResult loaded = StateStore(state).loadNewestValid();
  ASSERT_TRUE(loaded.loaded);
  EXPECT_TRUE(loaded.problems.empty());
  EXPECT_GT(loaded.generation, generation_before);
  EXPECT_EQ(loaded.snapshot.meta.last_event_seq, static_cast<int64_t>(expected.size()));
  EXPECT_TRUE(loaded.snapshot.sections.count("detection"));

  test::runCommand("umount " + test::shellQuote(state));
}

}  // namespace
}  // namespace changemon
