#include "daemon/service/systemd_notify.h"

#include <sys/stat.h>
#include <systemd/sd-daemon.h>

#include <cstdio>
#include <cstdlib>

namespace changemon {

SystemdNotifier::SystemdNotifier() {
  active_ = std::getenv("NOTIFY_SOCKET") != nullptr;
  uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) > 0) watchdog_interval_ = std::chrono::microseconds(usec / 2);
}

void SystemdNotifier::ready(const std::string& status) {
  if (active_) sd_notifyf(0, "READY=1\nSTATUS=%s", status.c_str());
}
void SystemdNotifier::watchdog() {
  if (active_) sd_notify(0, "WATCHDOG=1");
}
void SystemdNotifier::status(const std::string& status) {
  if (active_) sd_notifyf(0, "STATUS=%s", status.c_str());
}
void SystemdNotifier::stopping(const std::string& status) {
  if (active_) sd_notifyf(0, "STOPPING=1\nSTATUS=%s", status.c_str());
}

bool runningUnderSystemdJournal() {
  // $JOURNAL_STREAM is "device:inode" of the stream systemd connected stderr to; compare it with
  // stderr's so a child that inherited the variable but was redirected is not fooled.
  const char* js = std::getenv("JOURNAL_STREAM");
  if (!js) return false;
  unsigned long long dev = 0, ino = 0;
  if (std::sscanf(js, "%llu:%llu", &dev, &ino) != 2) return false;
  struct stat st;
  if (fstat(2, &st) != 0) return false;
  return static_cast<unsigned long long>(st.st_dev) == dev &&
         static_cast<unsigned long long>(st.st_ino) == ino;
}

}  // namespace changemon
