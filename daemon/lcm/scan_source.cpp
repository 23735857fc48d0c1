#include "daemon/lcm/scan_source.h"

#include "daemon/lcm/lcm_log_scan_reader.h"
#include "mapping/io/image_files.h"
#include "mapping/io/scan_folder_listing.h"

namespace changemon {

std::string detectScanFormat(const std::string& path) {
  if (fileExists(path)) return "lcmlog";
  if (!isDirectory(path)) throw ScanError(path, "no such file or folder");
  if (fileExists(path + "/camera-intrinsics.txt")) return "frames";
  if (isDirectory(path + "/RGB") || isDirectory(path + "/Frame")) return "arkit";
  throw ScanError(path,
                  "cannot tell the scan format (no camera-intrinsics.txt, RGB/ or Frame/); "
                  "give --format");
}

std::unique_ptr<ScanReader> openScan(const std::string& path, const std::string& format,
                                     const ScanOptions& options) {
  const std::string f = format.empty() || format == "auto" ? detectScanFormat(path) : format;
  if (f == "lcmlog") return std::make_unique<LcmLogScanReader>(path, options);
  if (f == "arkit" || f == "frames") return openFolderScan(path, f, options);
  throw ScanError(path, "unknown scan format '" + format + "' (arkit, frames or lcmlog)");
}

}  // namespace changemon
