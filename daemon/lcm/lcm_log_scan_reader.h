#pragma once
// An LCM log of rgbd_frame_t messages as a ScanReader, so that every command that reads scans
// (replay, map, eval) takes logs like scan folders. Frames keep their recorded utime and seq;
// rig_id and session_id are replaced only with ScanOptions::replace_recorded_ids.

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "daemon/lcm/lcm_log.h"
#include "mapping/io/scan_reader.h"

namespace changemon {

class LcmLogScanReader : public ScanReader {
 public:
  // Indexes the log in one pass: the frames are the messages on options.lcm_channel, or, when
  // that is empty, every message whose fingerprint is rgbd_frame_t's. Throws ScanError naming
  // the file when it is missing or not an LCM log.
  LcmLogScanReader(const std::string& path, const ScanOptions& options);

  size_t size() const override { return ordinals_.size(); }
  // Sequential reads cost one message each; going backwards re-reads the log from the start.
  // A message that does not decode as a well-formed rgbd_frame_t is a ScanError.
  RawFrame read(size_t index) const override;
  std::string formatName() const override { return "lcmlog"; }
  std::string frameSource(size_t index) const override;

 private:
  std::string path_;
  ScanOptions options_;
  std::string session_id_;
  std::vector<int64_t> ordinals_;  // 0-based position in the log of each frame's message

  mutable std::mutex mutex_;
  mutable std::unique_ptr<LcmLogReader> log_;
  mutable int64_t next_ordinal_ = 0;  // position of the message log_->next() returns
};

}  // namespace changemon
