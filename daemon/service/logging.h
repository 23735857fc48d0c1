#pragma once
// spdlog set-up of both binaries: the journal when running under systemd, else the console;
// optionally a rotating file (reopened on SIGHUP, for logrotate and for a deleted log directory).

#include <spdlog/spdlog.h>

#include <memory>
#include <string>

namespace spdlog::sinks {
template <class Mutex>
class dist_sink;
}

namespace changemon {

struct LoggingConfig;

class Logging {
 public:
  // Installs the default logger named `name`. Throws std::runtime_error for a bad level.
  Logging(const std::string& name, const LoggingConfig& config);
  // Closes and reopens the log file (SIGHUP). Never throws; failures are logged.
  void reopen();

 private:
  std::shared_ptr<spdlog::sinks::dist_sink<std::mutex>> file_;
  std::string path_;
  size_t max_bytes_ = 0;
  size_t files_ = 0;
};

}  // namespace changemon
