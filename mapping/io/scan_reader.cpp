#include "mapping/io/scan_reader.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "mapping/io/arkit_scan_reader.h"
#include "mapping/io/frames_scan_reader.h"

namespace changemon {

int64_t frameUtime(const ScanOptions& options, int64_t k) {
  return options.start_utime + static_cast<int64_t>(std::llround(double(k) * 1e6 / options.fps));
}

std::string scanSessionId(const std::string& path, const ScanOptions& options) {
  if (!options.session_id.empty()) return options.session_id;
  std::filesystem::path p(path);
  if (p.filename().empty()) p = p.parent_path();  // "scan/" -> "scan"
  std::string name = p.filename().string();
  if (name == "." || name == ".." || name.empty())
    name = std::filesystem::weakly_canonical(p).filename().string();
  return name;
}

void scanWarning(const ScanOptions& options, const std::string& message) {
  if (options.on_warning)
    options.on_warning(message);
  else
    std::fprintf(stderr, "warning: %s\n", message.c_str());
}

std::unique_ptr<ScanReader> openFolderScan(const std::string& dir, const std::string& format,
                                           const ScanOptions& options) {
  if (!(options.fps > 0) || !std::isfinite(options.fps))
    throw ScanError(dir, "frame rate " + std::to_string(options.fps) + " is not positive");
  if (format == "arkit") return std::make_unique<ArkitScanReader>(dir, options);
  if (format == "frames") return std::make_unique<FramesScanReader>(dir, options);
  throw ScanError(dir, "unknown scan format '" + format + "' (arkit or frames)");
}

}  // namespace changemon
