// changemond: the change-monitoring service.
#include <changemon/version.h>

#include <pthread.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <memory>
#include <thread>

#include "daemon/config/config_options.h"
#include "daemon/service/change_daemon.h"
#include "daemon/service/logging.h"
#include "daemon/util/arg_parser.h"

int main(int argc, char** argv) {
  using namespace changemon;
  ArgParser args("changemond",
                 "Builds a labelled map from RGB-D frames received over LCM and publishes "
                 "change events.");
  ConfigOptions config_options;
  config_options.addTo(args);
  bool print_config = false, version = false;
  args.flag("print-config", "print the effective configuration as YAML and exit", &print_config);
  args.flag("version", "print the version and exit", &version);
  if (auto code = args.parse(argc, argv)) return *code;
  if (version) {
    std::printf("changemond %s\n", CHANGEMON_VERSION);
    return 0;
  }
  AppConfig config;
  try {
    config = config_options.load();
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "changemond: configuration error:\n%s\n", e.what());
    return 2;
  }
  if (print_config) {
    std::fputs(printConfig(config).c_str(), stdout);
    return 0;
  }
  // Signals are taken by one thread with sigwait(): block them before any thread starts.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  std::signal(SIGPIPE, SIG_IGN);

  std::unique_ptr<Logging> logging;
  try {
    logging = std::make_unique<Logging>("changemond", config.logging);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "changemond: %s\n", e.what());
    return 2;
  }
  spdlog::info("changemond {} starting", CHANGEMON_VERSION);
  ChangeDaemon daemon(config);
  std::atomic<bool> done{false};
  std::thread signal_thread([&] {
    while (!done) {
      timespec timeout{0, 200 * 1000 * 1000};
      int sig = sigtimedwait(&signals, nullptr, &timeout);
      if (sig == SIGHUP) {
        spdlog::info("SIGHUP: reopening log files");
        logging->reopen();
      } else if (sig == SIGTERM || sig == SIGINT) {
        spdlog::info("{}: stopping", sig == SIGTERM ? "SIGTERM" : "SIGINT");
        daemon.requestStop();
      }
    }
  });
  int code = daemon.run();
  done = true;
  signal_thread.join();
  return code;
}
