#pragma once
// sd_notify(3) for Type=notify: READY=1, WATCHDOG=1, STATUS=, STOPPING=1. Every call is a no-op
// when the process was not started by systemd (no $NOTIFY_SOCKET), so the daemon runs the same
// by hand, in tests and under systemd.

#include <chrono>
#include <string>

namespace changemon {

class SystemdNotifier {
 public:
  SystemdNotifier();
  bool active() const { return active_; }
  // Interval at which WATCHDOG=1 is due (half of WatchdogSec), or zero when no watchdog is set.
  std::chrono::microseconds watchdogInterval() const { return watchdog_interval_; }

  void ready(const std::string& status);
  void watchdog();
  void status(const std::string& status);
  void stopping(const std::string& status);

 private:
  bool active_ = false;
  std::chrono::microseconds watchdog_interval_{0};
};

// True when stderr is connected to the journal (systemd sets $JOURNAL_STREAM for the service).
bool runningUnderSystemdJournal();

}  // namespace changemon
