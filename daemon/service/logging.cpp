#include "daemon/service/logging.h"

#include <spdlog/sinks/dist_sink.h>
#include <spdlog/sinks/rotating_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/sinks/systemd_sink.h>

#include <stdexcept>

#include "daemon/config/service_config.h"
#include "daemon/service/systemd_notify.h"

namespace changemon {

Logging::Logging(const std::string& name, const LoggingConfig& config)
    : file_(std::make_shared<spdlog::sinks::dist_sink_mt>()),
      path_(config.file),
      max_bytes_(static_cast<size_t>(config.file_max_mb) * 1024 * 1024),
      files_(static_cast<size_t>(config.file_count)) {
  std::vector<spdlog::sink_ptr> sinks;
  if (runningUnderSystemdJournal()) {
    // The journal records time and priority itself.
    auto journal = std::make_shared<spdlog::sinks::systemd_sink_mt>(name);
    journal->set_pattern("%v");
    sinks.push_back(journal);
  } else {
    auto console = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
    console->set_pattern("%Y-%m-%d %H:%M:%S.%e %^%-5l%$ %v");
    sinks.push_back(console);
  }
  file_->set_pattern("%Y-%m-%d %H:%M:%S.%e %-5l %v");
  sinks.push_back(file_);
  auto logger = std::make_shared<spdlog::logger>(name, sinks.begin(), sinks.end());
  auto level = spdlog::level::from_str(config.level);
  if (level == spdlog::level::off && config.level != "off")
    throw std::runtime_error("logging.level: unknown level '" + config.level + "'");
  logger->set_level(level);
  logger->flush_on(spdlog::level::warn);
  spdlog::set_default_logger(logger);
  reopen();
}

void Logging::reopen() {
  if (path_.empty()) return;
  try {
    auto sink = std::make_shared<spdlog::sinks::rotating_file_sink_mt>(path_, max_bytes_,
                                                                       files_ ? files_ : 1);
    sink->set_pattern("%Y-%m-%d %H:%M:%S.%e %-5l %v");
    file_->set_sinks({sink});
  } catch (const std::exception& e) {
    file_->set_sinks({});
    spdlog::error("cannot open log file {}: {} (logging to the console/journal only)", path_,
                  e.what());
  }
}

}  // namespace changemon
