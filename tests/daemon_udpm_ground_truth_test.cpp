// The whole service over real LCM multicast, inside a private network namespace: changemond
// listens on udpm, `changemon replay` publishes a simulated two-pass scan, lcm-logger records the
// bus. The recorded events must equal the daemon's journal, decide exactly what the same daemon
// decides on the scan read from a file:// log (so the udpm path loses nothing), and score against
// the simulator's ground truth at least what the detector reaches on this scene.

#include <gtest/gtest.h>

#include <set>

#include "daemon/lcm/event_message.h"
#include "detection/evaluation/change_metrics.h"
#include "detection/evaluation/eval_report.h"
#include "detection/io/event_json.h"
#include "mapping/simulation/ground_truth.h"
#include "tests/support/daemon_process.h"

namespace changemon {
namespace {

constexpr int kFrames = 180;  // two passes of 90
// Measured on this scene (lab, seed 1, clean, mapping.n_discard 200) when the test was written:
// 13 REMOVED events, 12 true (precision 0.92), 12 of 18 removals found (recall 0.67).
constexpr double kMinRemovedPrecision = 0.8;
constexpr double kMinRemovedRecall = 0.5;

const char* kBus = "udpm://239.255.76.71:7671?ttl=0&recv_buf_size=8388608";

std::vector<std::string> daemonArgs(const std::string& input, const std::string& output,
                                    const std::string& state) {
  return {CHANGEMOND_BIN, "--set", "lcm.input_url=" + input, "--set", "lcm.output_url=" + output,
          "--set", "state.directory=" + state, "--set", "mapping.n_discard=200", "--set",
          // Room for every frame: this test is about what the bus carries, not about overload.
          "service.queue_capacity=" + std::to_string(kFrames), "--set",
          "service.status_period_s=0.2",
          // The live run ends with a stop, which does not end the pass; so must the offline log.
          "--set", "service.input_end_ends_pass=false"};
}

std::string scoreJson(const GroundTruth& gt, const std::vector<ChangeEvent>& events) {
  return eval::reportToJson(eval::makeReport({eval::scoreScene(gt, events, "lab-1")}));
}

TEST(DaemonUdpmGroundTruth, ReplayOverUdpmIsDecidedAsOfflineAndScoresAgainstGroundTruth) {
  if (test::rerunInPrivateNetworkNamespace(
          "DaemonUdpmGroundTruth.ReplayOverUdpmIsDecidedAsOfflineAndScoresAgainstGroundTruth"))
    return;
  test::TempDir dir;
  const std::string scan = test::simulateLabScene(dir.path());
  ASSERT_FALSE(scan.empty());

  // Offline: the same daemon on the log read through file://.
  ASSERT_EQ(test::waitForProcess(
                test::spawnProcess(daemonArgs("file://" + scan + "?speed=0",
                                              "file://" + dir / "offline.lcmlog" + "?mode=w",
                                              dir / "offline-state"),
                                   dir / "offline.log"),
                120),
            0)
      << test::readTextFile(dir / "offline.log");
  auto offline = readEventsJsonl(dir / "offline-state/events.jsonl");

  // Live: udpm in and out, recorded by lcm-logger.
  pid_t logger = test::spawnProcess({"/usr/bin/lcm-logger", std::string("--lcm-url=") + kBus, "-c",
                                     "CHANGEMON_EVENTS|CHANGEMON_STATUS", "-f", dir / "bus.lcmlog"},
                                    dir / "logger.log");
  pid_t daemon = test::spawnProcess(daemonArgs(kBus, kBus, dir / "state"), dir / "daemon.log");
  ASSERT_TRUE(test::waitForLogLine(dir / "daemon.log", "changemond: listening", 30))
      << test::readTextFile(dir / "daemon.log");
  auto replay =
      test::runCommand(std::string(CHANGEMON_BIN) + " replay " + test::shellQuote(scan) +
                       " --format lcmlog --rate 30fps --quiet --lcm-url " + test::shellQuote(kBus));
  EXPECT_EQ(replay.exit_code, 0) << replay.output;

  // Wait until the daemon has taken every frame (its own status on the bus says so).
  lcm::LCM bus(kBus);
  ASSERT_TRUE(bus.good());
  status_t last;
  bool done = false;
  struct Handler {
    status_t* last;
    bool* done;
    void onStatus(const lcm::ReceiveBuffer*, const std::string&, const status_t* s) {
      *last = *s;
      *done = s->frames_received >= kFrames && s->queue_depth == 0;
    }
  } handler{&last, &done};
  bus.subscribe("CHANGEMON_STATUS", &Handler::onStatus, &handler);
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!done && std::chrono::steady_clock::now() < deadline) bus.handleTimeout(100);
  EXPECT_TRUE(done) << "frames received " << last.frames_received;
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the last frame's events
  ASSERT_EQ(kill(daemon, SIGTERM), 0);
  EXPECT_EQ(test::waitForProcess(daemon, 30), 0) << test::readTextFile(dir / "daemon.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  kill(logger, SIGINT);
  test::waitForProcess(logger, 10);

  // Every frame made it over the bus and was integrated.
  auto st = test::statusesInLog(dir / "bus.lcmlog");
  ASSERT_FALSE(st.empty());
  EXPECT_EQ(st.back().frames_received, kFrames);
  EXPECT_EQ(st.back().frames_integrated, kFrames);
  EXPECT_EQ(st.back().frames_dropped, 0);
  EXPECT_EQ(st.back().frames_rejected, 0);

  // The bus carried exactly the journal.
  auto journal = readEventsJsonl(dir / "state/events.jsonl");
  auto recorded = readEventsFromLcmLog(dir / "bus.lcmlog", "CHANGEMON_EVENTS");
  ASSERT_FALSE(journal.empty());
  ASSERT_EQ(recorded.size(), journal.size());
  for (size_t i = 0; i < journal.size(); ++i)
    EXPECT_EQ(eventToJsonLine(recorded[i]), eventToJsonLine(journal[i])) << "event " << i;
  // ... which is what the offline run decided, field for field.
  ASSERT_EQ(journal.size(), offline.size());
  for (size_t i = 0; i < journal.size(); ++i)
    EXPECT_EQ(eventToJsonLine(journal[i]), eventToJsonLine(offline[i])) << "event " << i;

  // Scored against ground truth: the same report as offline, and at least the measured floors.
  GroundTruth gt = loadGroundTruth(dir / "scene/ground_truth.json");
  EXPECT_EQ(scoreJson(gt, recorded), scoreJson(gt, offline));
  eval::SceneScore score = eval::scoreScene(gt, recorded, "lab-1");
  eval::ChangeRates rates = eval::ratesOf(score.counts);
  ASSERT_TRUE(rates.precision_removed && rates.recall_removed);
  std::printf("removed: %d events, %d true, precision %.3f, recall %.3f (%d of %d)\n",
              score.counts.removed_events, score.counts.removed_events_true,
              *rates.precision_removed, *rates.recall_removed, score.counts.removed_detected,
              score.counts.removed);
  EXPECT_GE(*rates.precision_removed, kMinRemovedPrecision);
  EXPECT_GE(*rates.recall_removed, kMinRemovedRecall);
  EXPECT_EQ(score.counts.false_alarms_unobservable, 0);
}

}  // namespace
}  // namespace changemon
