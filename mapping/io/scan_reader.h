#pragma once
// A recorded scan as a random-access sequence of RawFrames: the one interface every command that
// reads scans uses (replay, map, eval). Folder formats live in mapping/io (arkit, frames); LCM
// logs in daemon/lcm (lcm_log_scan_reader.h); daemon/lcm/scan_source.h opens any of them.

#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

#include "mapping/core/frame.h"

namespace changemon {

// An unreadable or inconsistent scan input. The message always names the offending file and
// what is wrong with it ("<file>: <problem>").
struct ScanError : std::runtime_error {
  ScanError(const std::string& file, const std::string& problem)
      : std::runtime_error(file + ": " + problem), file(file) {}
  std::string file;
};

struct ScanOptions {
  double fps = 30;            // frame rate for formats without timestamps
  double depth_scale = 1000;  // frames format: depth png value per metre
  std::string rig_id = "replay";
  std::string session_id;   // empty: the scan folder's (or log file's) name
  int64_t start_utime = 0;  // utime of frame k = 0 for formats without timestamps
  // LCM log sources carry their own rig and session: they are replaced by rig_id / session_id
  // above only when this is set (folder formats always use rig_id / session_id).
  bool replace_recorded_ids = false;
  // LCM log sources: channel to read; empty = every rgbd_frame_t message in the log.
  std::string lcm_channel;
  // Non-fatal notes about the input (e.g. a confidence map that carries no information), said
  // once per reader. Default: printed to stderr.
  std::function<void(const std::string&)> on_warning;
};

class ScanReader {
 public:
  virtual ~ScanReader() = default;
  virtual size_t size() const = 0;
  // Frame number `index` (0 .. size()-1). Throws ScanError naming the file when the frame's
  // files are unreadable or inconsistent; other frames stay readable.
  virtual RawFrame read(size_t index) const = 0;
  virtual std::string formatName() const = 0;
  // The main file of a frame (for messages), e.g. "scan/Frame/frame_3.json".
  virtual std::string frameSource(size_t index) const = 0;
};

// utime of frame number k of a scan without timestamps: start_utime + round(k * 1e6 / fps).
int64_t frameUtime(const ScanOptions& options, int64_t k);
// The session of a folder scan: options.session_id, or the folder's name.
std::string scanSessionId(const std::string& path, const ScanOptions& options);
// Reports a warning through options.on_warning (stderr when unset).
void scanWarning(const ScanOptions& options, const std::string& message);

// Opens a scan folder in format "arkit" or "frames". Frames are numbered by the k found in the
// folder's file names (sorted numerically, gaps allowed); utime = frameUtime(k) and seq = k.
// Throws ScanError when the folder is missing, the format unknown, or a file shared by all
// frames (e.g. camera-intrinsics.txt) is unreadable.
std::unique_ptr<ScanReader> openFolderScan(const std::string& dir, const std::string& format,
                                           const ScanOptions& options);

}  // namespace changemon
