#pragma once
// The one entry point for every command that reads scans: a scan folder (arkit, frames) or an
// LCM log of frames (lcmlog), as a ScanReader.

#include <memory>
#include <string>

#include "mapping/io/scan_reader.h"

namespace changemon {

// format: "arkit", "frames", "lcmlog", or "auto" / "" (a regular file is an lcmlog, a folder
// with camera-intrinsics.txt is frames, one with RGB/ or Frame/ is arkit). Throws ScanError.
std::unique_ptr<ScanReader> openScan(const std::string& path, const std::string& format,
                                     const ScanOptions& options);

// The format "auto" resolves to for `path`; throws ScanError when it cannot tell.
std::string detectScanFormat(const std::string& path);

}  // namespace changemon
