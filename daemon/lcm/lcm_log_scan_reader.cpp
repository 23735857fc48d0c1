#include "daemon/lcm/lcm_log_scan_reader.h"

#include <filesystem>
#include <optional>

#include "daemon/lcm/frame_message.h"
#include "daemon/lcm/frame_wire_check.h"
#include "mapping/io/image_files.h"

namespace changemon {

namespace {

// An LCM message starts with its type's 64-bit fingerprint, big-endian.
bool hasFrameFingerprint(const std::vector<uint8_t>& data) {
  if (data.size() < 8) return false;
  uint64_t hash = 0;
  for (int i = 0; i < 8; ++i) hash = (hash << 8) | data[i];
  return hash == static_cast<uint64_t>(rgbd_frame_t::getHash());
}

std::unique_ptr<LcmLogReader> openLog(const std::string& path) {
  if (!fileExists(path)) throw ScanError(path, "missing (or not a regular file)");
  try {
    return std::make_unique<LcmLogReader>(path);
  } catch (const std::exception& e) {
    throw ScanError(path, e.what());
  }
}

}  // namespace

LcmLogScanReader::LcmLogScanReader(const std::string& path, const ScanOptions& options)
    : path_(path), options_(options) {
  std::filesystem::path p(path);
  session_id_ = options.session_id.empty() ? p.stem().string() : options.session_id;
  auto log = openLog(path);
  int64_t ordinal = 0;
  for (; auto message = log->next(); ++ordinal) {
    const bool wanted = options.lcm_channel.empty() ? hasFrameFingerprint(message->data)
                                                    : message->channel == options.lcm_channel;
    if (wanted) ordinals_.push_back(ordinal);
  }
  if (ordinal == 0) throw ScanError(path, "holds no LCM events (empty, or not an LCM log)");
}

std::string LcmLogScanReader::frameSource(size_t index) const {
  return path_ + " (message " + std::to_string(ordinals_.at(index) + 1) + ")";
}

RawFrame LcmLogScanReader::read(size_t index) const {
  const int64_t want = ordinals_.at(index);
  std::optional<LogMessage> message;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!log_ || next_ordinal_ > want) {
      log_ = openLog(path_);
      next_ordinal_ = 0;
    }
    while (next_ordinal_ <= want) {
      message = log_->next();
      ++next_ordinal_;
      if (!message) {
        log_.reset();
        throw ScanError(path_, "message " + std::to_string(want + 1) +
                                   " is gone (the log was truncated while reading)");
      }
    }
  }
  rgbd_frame_t msg;
  std::string problem;
  if (!decodeFrameMessage(message->data, &msg, &problem))
    throw ScanError(path_, "message " + std::to_string(want + 1) + " on " + message->channel +
                               " is not a well-formed rgbd_frame_t: " + problem);
  RawFrame frame = toRawFrame(msg);
  if (options_.replace_recorded_ids) {
    frame.rig_id = options_.rig_id;
    frame.session_id = session_id_;
  }
  return frame;
}

}  // namespace changemon
