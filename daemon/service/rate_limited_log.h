#pragma once
// Logs a bad-input warning at most once per `period` per key (e.g. per reject reason), saying
// how many were suppressed in between, so a misbehaving rig cannot flood the journal.

#include <spdlog/spdlog.h>

#include <chrono>
#include <map>
#include <string>

namespace changemon {

class RateLimitedLog {
 public:
  explicit RateLimitedLog(std::chrono::steady_clock::duration period = std::chrono::seconds(10))
      : period_(period) {}

  void warn(const std::string& key, const std::string& message) {
    log(spdlog::level::warn, key, message);
  }
  void error(const std::string& key, const std::string& message) {
    log(spdlog::level::err, key, message);
  }

  void log(spdlog::level::level_enum level, const std::string& key, const std::string& message) {
    auto now = std::chrono::steady_clock::now();
    Entry& e = entries_[key];
    if (e.logged_once && now - e.last < period_) {
      ++e.suppressed;
      return;
    }
    if (e.suppressed > 0)
      spdlog::log(level, "{} ({} more like it in the last {} s)", message, e.suppressed,
                  std::chrono::duration_cast<std::chrono::seconds>(now - e.last).count());
    else
      spdlog::log(level, "{}", message);
    e.logged_once = true;
    e.last = now;
    e.suppressed = 0;
  }

 private:
  struct Entry {
    bool logged_once = false;
    std::chrono::steady_clock::time_point last;
    long suppressed = 0;
  };
  std::chrono::steady_clock::duration period_;
  std::map<std::string, Entry> entries_;
};

}  // namespace changemon
