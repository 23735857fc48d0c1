// `changemon events`: prints the daemon's change events live, one readable line each (or JSON
// lines), and with --status its status line. A restarted daemon may re-publish its last events
// (at-least-once delivery after a crash); repeats are recognised by event_seq and not printed.
// The URL and channels default to the daemon's (its --config FILE and --set, same loader).

#include <chrono>
#include <cstdio>
#include <set>

#include "daemon/cli/command.h"
#include "daemon/config/config_options.h"
#include "daemon/lcm/event_message.h"
#include "daemon/lcm/status_text.h"
#include "daemon/util/arg_parser.h"
#include "detection/io/event_json.h"
#include "detection/io/event_text.h"

namespace changemon {
namespace {

struct EventPrinter {
  bool json = false;
  long long max_events = 0;  // 0 = no limit
  long long printed = 0;
  std::set<int64_t> seen_seq;

  void onEvent(const lcm::ReceiveBuffer*, const std::string&, const change_event_t* msg) {
    ChangeEvent ev;
    try {
      ev = toChangeEvent(*msg);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "changemon events: ignoring a malformed event: %s\n", e.what());
      return;
    }
    if (!seen_seq.insert(ev.event_seq).second) return;
    std::printf("%s\n", json ? eventToJsonLine(ev).c_str() : formatEventLine(ev).c_str());
    std::fflush(stdout);
    ++printed;
  }
  void onStatus(const lcm::ReceiveBuffer*, const std::string&, const status_t* msg) {
    if (json) return;  // JSON lines carry events only
    std::printf("status: %s\n", formatStatusLine(*msg).c_str());
    std::fflush(stdout);
  }
  bool done() const { return max_events > 0 && printed >= max_events; }
};

int runEvents(int argc, char** argv) {
  // Empty: not given, take the configuration's.
  std::string url, channel, status_channel, count = "0", timeout = "0";
  bool json = false, status = false;
  ConfigOptions config_options;
  ArgParser args("changemon events", "Prints change events live as the daemon publishes them.");
  args.option("lcm-url", "URL", "LCM URL to listen on (default: the config's lcm.output_url)",
              &url);
  args.option("channel", "NAME", "events channel (default: the config's lcm.events_channel)",
              &channel);
  args.flag("json", "print JSON lines (the events.jsonl form) instead of readable lines", &json);
  args.flag("status", "also print the daemon's status line", &status);
  args.option("status-channel", "NAME", "status channel (default: the config's lcm.status_channel)",
              &status_channel);
  args.option("count", "N", "exit after N events (default: run until interrupted)", &count);
  args.option("timeout", "S", "exit after S seconds (default: no limit)", &timeout);
  config_options.addTo(args);
  if (auto code = args.parse(argc, argv)) return *code;
  try {
    const LcmConfig lcm_config = config_options.load().lcm;
    if (url.empty()) url = lcm_config.output_url;
    if (channel.empty()) channel = lcm_config.events_channel;
    if (status_channel.empty()) status_channel = lcm_config.status_channel;
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "changemon events: configuration error:\n%s\n", e.what());
    return 2;
  }
  long long max_events = 0;
  double timeout_s = 0;
  if (!parseOptionInteger("count", count, &max_events) ||
      !parseOptionNumber("timeout", timeout, &timeout_s))
    return 2;

  lcm::LCM lcm(url);
  if (!lcm.good()) {
    std::fprintf(stderr, "changemon events: cannot open LCM URL %s\n", url.c_str());
    return 2;
  }
  EventPrinter printer;
  printer.json = json;
  printer.max_events = max_events;
  lcm.subscribe(channel, &EventPrinter::onEvent, &printer)->setQueueCapacity(10000);
  if (status) lcm.subscribe(status_channel, &EventPrinter::onStatus, &printer);
  auto deadline = std::chrono::steady_clock::now() +
                  std::chrono::milliseconds(static_cast<long long>(timeout_s * 1000));
  while (!printer.done()) {
    if (timeout_s > 0 && std::chrono::steady_clock::now() >= deadline) break;
    if (lcm.handleTimeout(100) < 0) break;  // a file:// log ended, or the transport failed
  }
  return 0;
}

}  // namespace
}  // namespace changemon

CHANGEMON_COMMAND("events", "print change events live (readable lines or JSON lines)",
                  changemon::runEvents);
