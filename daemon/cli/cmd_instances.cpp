// `changemon instances`: asks a running daemon for its instance list (query_t on
// CHANGEMON_QUERY) and prints the reply (instance_list_t on CHANGEMON_INSTANCES). The URL and
// channels default to the daemon's (its --config FILE and --set, same loader).

#include <unistd.h>

#include <chrono>
#include <cstdio>

#include "daemon/cli/command.h"
#include "daemon/config/config_options.h"
#include "daemon/lcm/instance_message.h"
#include "daemon/lcm/lcm_url.h"
#include "daemon/util/arg_parser.h"

namespace changemon {
namespace {

struct Reply {
  int64_t request_id = 0;
  bool received = false;
  std::vector<InstanceInfo> instances;
  void onList(const lcm::ReceiveBuffer*, const std::string&, const instance_list_t* msg) {
    if (msg->request_id != request_id) return;  // a periodic list, or another client's reply
    for (const auto& m : msg->instances) instances.push_back(toInstanceInfo(m));
    received = true;
  }
};

void printTable(const std::vector<InstanceInfo>& instances) {
  std::printf("%6s  %-12s %-10s %8s %9s %6s  %-27s %-27s %s\n", "id", "category", "state", "voxels",
              "points", "frames", "bbox_min (m)", "bbox_max (m)", "sessions");
  for (const auto& i : instances)
    std::printf(
        "%6lld  %-12s %-10s %8d %9lld %6d  [%6.2f %6.2f %6.2f]  [%6.2f %6.2f %6.2f]  %s..%s\n",
        static_cast<long long>(i.id), i.category.c_str(), instanceStateName(i.state), i.voxel_count,
        static_cast<long long>(i.points_seen), i.frames_seen, i.bbox_min[0], i.bbox_min[1],
        i.bbox_min[2], i.bbox_max[0], i.bbox_max[1], i.bbox_max[2], i.first_session.c_str(),
        i.last_session.c_str());
  std::printf("%zu instances\n", instances.size());
}

int runInstances(int argc, char** argv) {
  // Empty: not given, take the configuration's.
  std::string url, query_channel, list_channel, timeout = "5";
  bool json = false;
  ConfigOptions config_options;
  ArgParser args("changemon instances", "Asks the running daemon for its instance list.");
  args.option("lcm-url", "URL",
              "the daemon's output LCM URL (default: the config's lcm.output_url)", &url);
  args.option("query-channel", "NAME", "query channel (default: the config's lcm.query_channel)",
              &query_channel);
  args.option("channel", "NAME",
              "instance list channel (default: the config's lcm.instances_channel)", &list_channel);
  args.option("timeout", "S", "seconds to wait for the reply (default 5)", &timeout);
  args.flag("json", "print instances.json form (instance_t field names)", &json);
  config_options.addTo(args);
  if (auto code = args.parse(argc, argv)) return *code;
  try {
    const LcmConfig lcm_config = config_options.load().lcm;
    if (url.empty()) url = lcm_config.output_url;
    if (query_channel.empty()) query_channel = lcm_config.query_channel;
    if (list_channel.empty()) list_channel = lcm_config.instances_channel;
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "changemon instances: configuration error:\n%s\n", e.what());
    return 2;
  }
  double timeout_s = 5;
  if (!parseOptionNumber("timeout", timeout, &timeout_s)) return 2;

  std::unique_ptr<lcm::LCM> lcm;
  try {
    lcm = openLcm(url);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "changemon instances: %s\n", e.what());
    return 2;
  }
  auto now_us = std::chrono::duration_cast<std::chrono::microseconds>(
                    std::chrono::system_clock::now().time_since_epoch())
                    .count();
  Reply reply;
  reply.request_id = (now_us << 8) ^ getpid();  // unique enough to tell our reply from others'
  lcm->subscribe(list_channel, &Reply::onList, &reply);
  query_t q;
  q.utime = now_us;
  q.request_id = reply.request_id;
  auto deadline = std::chrono::steady_clock::now() +
                  std::chrono::milliseconds(static_cast<int64_t>(timeout_s * 1000));
  auto next_ask = std::chrono::steady_clock::now();
  while (!reply.received && std::chrono::steady_clock::now() < deadline) {
    if (std::chrono::steady_clock::now() >= next_ask) {  // ask again: udpm may drop a packet
      lcm->publish(query_channel, &q);
      next_ask += std::chrono::seconds(1);
    }
    if (lcm->handleTimeout(100) < 0) break;
  }
  if (!reply.received) {
    std::fprintf(
        stderr,
        "changemon instances: no reply on %s within %.1f s (is changemond running on %s?)\n",
        list_channel.c_str(), timeout_s, url.c_str());
    return 1;
  }
  if (json)
    std::printf("%s\n", instancesToJson(reply.instances).c_str());
  else
    printTable(reply.instances);
  return 0;
}

}  // namespace
}  // namespace changemon

CHANGEMON_COMMAND("instances", "ask the running daemon for its instance list",
                  changemon::runInstances);
