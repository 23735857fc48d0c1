#pragma once
// Reading and writing LCM log files (the format lcm-logger writes and lcm-logplayer replays).
// One place for it: replay, validate, sim --format lcmlog, eval and the tests all use this.

#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "daemon/lcm/lcm_types.h"

namespace changemon {

struct LogMessage {
  int64_t timestamp = 0;  // log time, microseconds
  std::string channel;
  std::vector<uint8_t> data;
};

class LcmLogWriter {
 public:
  explicit LcmLogWriter(const std::string& path);  // throws std::runtime_error naming the path
  void write(int64_t timestamp, const std::string& channel, const void* data, int32_t size);
  template <class Msg>
  void write(int64_t timestamp, const std::string& channel, const Msg& msg) {
    std::vector<uint8_t> buf(msg.getEncodedSize());
    msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
    write(timestamp, channel, buf.data(), static_cast<int32_t>(buf.size()));
  }

 private:
  std::string path_;
  std::unique_ptr<lcm::LogFile> log_;
};

class LcmLogReader {
 public:
  explicit LcmLogReader(const std::string& path);  // throws std::runtime_error naming the path
  // Next message, or nullopt at the end of the log.
  std::optional<LogMessage> next();

 private:
  std::string path_;
  std::unique_ptr<lcm::LogFile> log_;
};

// Decodes an LCM message; false if the payload is truncated or its fingerprint is not Msg's.
template <class Msg>
bool decodeMessage(const std::vector<uint8_t>& data, Msg* out) {
  return out->decode(data.data(), 0, static_cast<int>(data.size())) ==
         static_cast<int>(data.size());
}

}  // namespace changemon
