// changemond under overload, over udpm inside a private network namespace: `changemon replay
// --rate max` publishes a simulated scan again and again (a new rig each time, so every frame is
// valid) several times faster than the daemon can integrate, into a queue of 4 frames. The
// receiver must drop the oldest waiting frames and count them, every frame must be accounted for
// (received = integrated + dropped + rejected), memory must stay bounded by the queue, not by
// the input, status must keep coming, and SIGTERM must still stop it cleanly.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <fstream>
#include <mutex>

#include "tests/support/daemon_process.h"

namespace changemon {
namespace {

const char* kBus = "udpm://239.255.76.73:7673?ttl=0&recv_buf_size=8388608";
constexpr int kQueueCapacity = 4;
constexpr double kOverloadSeconds = 12;
constexpr double kStatusPeriodS = 0.25;

// VmRSS of a process in bytes (0 if it is gone).
int64_t residentBytes(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string key;
  while (in >> key) {
    if (key == "VmRSS:") {
      int64_t kb = 0;
      in >> kb;
      return kb * 1024;
    }
    std::getline(in, key);
  }
  return 0;
}

TEST(DaemonOverload, DropsTheOldestCountsEverythingAndStaysBoundedAndResponsive) {
  if (test::rerunInPrivateNetworkNamespace(
          "DaemonOverload.DropsTheOldestCountsEverythingAndStaysBoundedAndResponsive"))
    return;
  test::TempDir dir;
  auto sim = test::runCommand(std::string(CHANGEMON_BIN) +
                              " sim --preset lab --seed 1 --frames-per-session 90 "
                              "--format lcmlog --out " +
                              test::shellQuote(dir / "scene"));
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  const std::string scan = dir / "scene/scan.lcmlog";
  const int64_t frame_bytes =
      static_cast<int64_t>(std::filesystem::file_size(scan)) / 180;  // one encoded frame

  pid_t logger = test::spawnProcess({"/usr/bin/lcm-logger", std::string("--lcm-url=") + kBus, "-c",
                                     "CHANGEMON_STATUS", "-f", dir / "status.lcmlog"},
                                    dir / "logger.log");
  pid_t daemon = test::spawnProcess(
      {CHANGEMOND_BIN, "--set", std::string("lcm.input_url=") + kBus, "--set",
       std::string("lcm.output_url=") + kBus, "--set", "state.directory=" + dir / "state", "--set",
       "service.queue_capacity=" + std::to_string(kQueueCapacity), "--set",
       "service.status_period_s=" + std::to_string(kStatusPeriodS), "--set",
       // Every pixel: integration several times slower than an unpaced replay publishes.
       "mapping.n_sample=0"},
      dir / "daemon.log");
  ASSERT_TRUE(test::waitForLogLine(dir / "daemon.log", "changemond: listening", 30))
      << test::readTextFile(dir / "daemon.log");

  // Status arrival times, seen by this process on the bus while the overload runs.
  lcm::LCM bus(kBus);
  ASSERT_TRUE(bus.good());
  struct Handler {
    std::vector<std::chrono::steady_clock::time_point> arrivals;
    status_t last;
    void onStatus(const lcm::ReceiveBuffer*, const std::string&, const status_t* s) {
      arrivals.push_back(std::chrono::steady_clock::now());
      last = *s;
    }
  } handler;
  bus.subscribe("CHANGEMON_STATUS", &Handler::onStatus, &handler);

  // Two unpaced replays at once, each rig its own (so no frame is out of order).
  std::atomic<int> feeders_running{2};
  std::atomic<int> replays{0};
  auto feed = [&] {
    auto end = std::chrono::steady_clock::now() +
               std::chrono::milliseconds(static_cast<int64_t>(kOverloadSeconds * 1000));
    while (std::chrono::steady_clock::now() < end) {
      const std::string k = std::to_string(replays++);
      auto r = test::runCommand(std::string(CHANGEMON_BIN) + " replay " + test::shellQuote(scan) +
                                " --format lcmlog --rate max --quiet --rig overload" + k +
                                " --session s" + k + " --lcm-url " + test::shellQuote(kBus));
      EXPECT_EQ(r.exit_code, 0) << r.output;
    }
    --feeders_running;
  };
  std::thread feeder1(feed), feeder2(feed);
  auto feeding = [&] { return feeders_running > 0; };
  // Peak RSS in the first and the second half of the overload: by the second half the map of
  // the (repeated) scene has stopped growing, so what could still grow is what is queued.
  int64_t rss_first_half = 0, rss_second_half = 0;
  const auto start = std::chrono::steady_clock::now();
  auto next_sample = start;
  while (feeding()) {
    bus.handleTimeout(20);
    const auto now = std::chrono::steady_clock::now();
    if (now >= next_sample) {
      const int64_t rss = residentBytes(daemon);
      int64_t& peak = std::chrono::duration<double>(now - start).count() < kOverloadSeconds / 2
                          ? rss_first_half
                          : rss_second_half;
      peak = std::max(peak, rss);
      next_sample += std::chrono::milliseconds(100);
    }
  }
  feeder1.join();
  feeder2.join();
  const status_t during = handler.last;
  const auto arrivals = handler.arrivals;

  ASSERT_EQ(kill(daemon, SIGTERM), 0);
  EXPECT_EQ(test::waitForProcess(daemon, 30), 0) << test::readTextFile(dir / "daemon.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  kill(logger, SIGINT);
  test::waitForProcess(logger, 10);

  // Overloaded: far more frames arrived than were integrated, and the surplus was dropped.
  auto st = test::statusesInLog(dir / "status.lcmlog");
  ASSERT_FALSE(st.empty());
  const status_t& last = st.back();  // after the drain at shutdown
  std::printf(
      "%d replays: received %lld, integrated %lld, dropped %lld, rejected %lld; peak RSS %.1f "
      "MB in the first half, %.1f MB in the second; %zu statuses\n",
      replays.load(), static_cast<long long>(last.frames_received),
      static_cast<long long>(last.frames_integrated), static_cast<long long>(last.frames_dropped),
      static_cast<long long>(last.frames_rejected), rss_first_half / 1e6, rss_second_half / 1e6,
      arrivals.size());
  EXPECT_GE(last.frames_received, 2 * 180);
  EXPECT_GT(last.frames_dropped, 0);
  EXPECT_GE(last.frames_received, 3 * last.frames_integrated) << "not overloaded";
  EXPECT_EQ(last.queue_depth, 0);
  EXPECT_EQ(last.frames_received,
            last.frames_integrated + last.frames_dropped + last.frames_rejected);
  EXPECT_GT(during.frames_dropped, 0);

  // Memory bounded by the queue: the frames held (the queue, the one in the worker, LCM's
  // buffers) are a few queue capacities, whatever was offered. An unbounded queue would hold
  // most of the input: in the second half alone, about half of frames_dropped * frame_bytes.
  ASSERT_GT(rss_first_half, 0);
  ASSERT_GT(rss_second_half, 0);
  const int64_t growth_bound = 4 * kQueueCapacity * frame_bytes + (16 << 20);
  EXPECT_LT(rss_second_half, rss_first_half + growth_bound);
  EXPECT_GT(last.frames_dropped * frame_bytes / 2, 4 * growth_bound)
      << "the input was too small for the memory bound to mean anything";

  // Responsive: status kept coming while the worker was flooded.
  ASSERT_GE(arrivals.size(), static_cast<size_t>(kOverloadSeconds / kStatusPeriodS / 2));
  double max_gap = 0;
  for (size_t i = 1; i < arrivals.size(); ++i)
    max_gap =
        std::max(max_gap, std::chrono::duration<double>(arrivals[i] - arrivals[i - 1]).count());
  EXPECT_LT(max_gap, 2.0) << "status stalled";
}

}  // namespace
}  // namespace changemon
