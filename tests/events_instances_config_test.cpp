// `changemon events` and `changemon instances` read the daemon's configuration (--config FILE,
// --set key=value; the loader of changemond), so with the daemon's config file they listen on
// its output URL and channels without repeating them; explicit flags still win.

#include <gtest/gtest.h>

#include <fstream>

#include "daemon/lcm/event_message.h"
#include "detection/io/event_json.h"
#include "mapping/io/json_reader.h"
#include "tests/support/daemon_process.h"

namespace changemon {
namespace {

ChangeEvent sampleEvent(int64_t seq, int64_t instance) {
  ChangeEvent e;
  e.event_seq = seq;
  e.utime = 1000 + seq;
  e.rig_id = "rig";
  e.session_id = "t1";
  e.instance_id = instance;
  e.category = "book";
  e.kind = ChangeKind::kRemoved;
  e.confidence = 0.97f;
  e.voxel_count = 40;
  for (int a = 0; a < 3; ++a) {
    e.bbox_min[a] = a;
    e.bbox_max[a] = a + 0.2;
  }
  return e;
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream is(text);
  std::string line;
  while (std::getline(is, line))
    if (!line.empty()) out.push_back(line);
  return out;
}

TEST(EventsCommandConfig, ListensOnTheConfiguredUrlAndChannel) {
  test::TempDir dir;
  const std::string log = dir / "bus.lcmlog";
  {
    LcmLogWriter w(log);
    w.write(1, "MY_EVENTS", toEventMessage(sampleEvent(1, 7)));
    w.write(2, "CHANGEMON_EVENTS", toEventMessage(sampleEvent(2, 8)));  // not the configured one
    w.write(3, "MY_EVENTS", toEventMessage(sampleEvent(3, 9)));
    w.write(4, "OTHER_EVENTS", toEventMessage(sampleEvent(4, 10)));
  }
  std::ofstream(dir / "changemond.yaml")
      << "lcm:\n  output_url: \"file://" << log << "?speed=0\"\n  events_channel: MY_EVENTS\n";
  const std::string events = std::string(CHANGEMON_BIN) + " events --json --config " +
                             test::shellQuote(dir / "changemond.yaml");

  auto r = test::runCommand(events + " 2>/dev/null");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(lines(r.output), (std::vector<std::string>{eventToJsonLine(sampleEvent(1, 7)),
                                                       eventToJsonLine(sampleEvent(3, 9))}));
  // --set after the file, and an explicit --channel over both.
  r = test::runCommand(events + " --set lcm.events_channel=OTHER_EVENTS 2>/dev/null");
  EXPECT_EQ(lines(r.output), std::vector<std::string>{eventToJsonLine(sampleEvent(4, 10))});
  r = test::runCommand(events +
                       " --set lcm.events_channel=OTHER_EVENTS --channel CHANGEMON_EVENTS");
  EXPECT_EQ(lines(r.output), std::vector<std::string>{eventToJsonLine(sampleEvent(2, 8))});

  // A bad configuration is named, exit 2.
  r = test::runCommand(events + " --set lcm.event_channel=X");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("configuration error"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("lcm.event_channel"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("events_channel"), std::string::npos) << "no did-you-mean: " << r.output;
}

// Against a running daemon over udpm (private network namespace): the daemon and both commands
// take one config file with non-default channels.
TEST(InstancesCommandConfig, AsksTheDaemonOfTheConfigFile) {
  if (test::rerunInPrivateNetworkNamespace("InstancesCommandConfig.AsksTheDaemonOfTheConfigFile"))
    return;
  test::TempDir dir;
  // A map with instances to list: the daemon integrates a small scan from a file:// log first.
  auto sim = test::runCommand(std::string(CHANGEMON_BIN) +
                              " sim --preset office --seed 5 --frames-per-session 30 --out " +
                              test::shellQuote(dir / "scene"));
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  ASSERT_EQ(
      test::waitForProcess(
          test::spawnProcess({CHANGEMOND_BIN, "--set",
                              "lcm.input_url=file://" + dir / "scene/scan.lcmlog" + "?speed=0",
                              "--set", "lcm.output_url=file://" + dir / "first.lcmlog" + "?mode=w",
                              "--set", "state.directory=" + dir / "state"},
                             dir / "first.log"),
          120),
      0);
  auto first = test::statusesInLog(dir / "first.lcmlog");
  ASSERT_FALSE(first.empty());
  const int confirmed = first.back().instances_confirmed;
  ASSERT_GT(confirmed, 0);

  const std::string config = dir / "changemond.yaml";
  std::ofstream(config) << "lcm:\n"
                        << "  input_url: \"udpm://239.255.76.76:7676?ttl=0\"\n"
                        << "  output_url: \"udpm://239.255.76.75:7675?ttl=0\"\n"
                        << "  status_channel: MY_STATUS\n"
                        << "  instances_channel: MY_INSTANCES\n"
                        << "  query_channel: MY_QUERY\n"
                        << "service:\n  status_period_s: 0.2\n"
                        << "state:\n  directory: " << dir / "state"
                        << "\n";
  pid_t daemon = test::spawnProcess({CHANGEMOND_BIN, "--config", config}, dir / "daemon.log");
  ASSERT_TRUE(test::waitForLogLine(dir / "daemon.log", "changemond: listening", 30))
      << test::readTextFile(dir / "daemon.log");
  const std::string cli = std::string(CHANGEMON_BIN);
  const std::string with_config = " --config " + test::shellQuote(config);

  auto r = test::runCommand(cli + " instances --json --timeout 10" + with_config + " 2>&1");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  YAML::Node list = parseJson(r.output);
  ASSERT_TRUE(list.IsSequence()) << r.output;
  EXPECT_EQ(static_cast<int>(list.size()), confirmed);
  // --set reaches the command: a query on another channel gets no reply.
  r = test::runCommand(cli + " instances --timeout 1.5" + with_config +
                       " --set lcm.query_channel=NOBODY_LISTENS");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("no reply"), std::string::npos) << r.output;
  // events --status hears the daemon's status on the configured channel.
  r = test::runCommand(cli + " events --status --timeout 1.5" + with_config);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("status: "), std::string::npos) << r.output;

  kill(daemon, SIGTERM);
  EXPECT_EQ(test::waitForProcess(daemon, 30), 0);
}

}  // namespace
}  // namespace changemon
