#include "daemon/lcm/lcm_log.h"

namespace changemon {

LcmLogWriter::LcmLogWriter(const std::string& path)
    : path_(path), log_(std::make_unique<lcm::LogFile>(path, "w")) {
  if (!log_->good()) throw std::runtime_error("cannot open LCM log for writing: " + path);
}

void LcmLogWriter::write(int64_t timestamp, const std::string& channel, const void* data,
                         int32_t size) {
  lcm::LogEvent ev;
  ev.eventnum = 0;  // assigned by LCM
  ev.timestamp = timestamp;
  ev.channel = channel;
  ev.datalen = size;
  ev.data = const_cast<void*>(data);
  if (log_->writeEvent(&ev) != 0) throw std::runtime_error("cannot write LCM log: " + path_);
}

LcmLogReader::LcmLogReader(const std::string& path)
    : path_(path), log_(std::make_unique<lcm::LogFile>(path, "r")) {
  if (!log_->good()) throw std::runtime_error("cannot open LCM log for reading: " + path);
}

std::optional<LogMessage> LcmLogReader::next() {
  const lcm::LogEvent* ev = log_->readNextEvent();
  if (!ev) return std::nullopt;
  LogMessage m;
  m.timestamp = ev->timestamp;
  m.channel = ev->channel;
  const auto* bytes = static_cast<const uint8_t*>(ev->data);
  m.data.assign(bytes, bytes + ev->datalen);
  return m;
}

}  // namespace changemon
