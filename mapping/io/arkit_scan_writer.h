#pragma once
// Writes RawFrames as an RGB-D-Scan-with-ARKit folder (see arkit_scan_reader.h), exactly the
// inverse of ArkitScanReader: write(k, frame) then ArkitScanReader::read gives back the frame's
// depth (float32 metres), intrinsics, pose (in AXES_ARKIT, see arkitWorldTCameraFromViewMatrix),
// confidence, labels, segments and JPEG colour. Used by the simulator and the tests.

#include <cstdint>
#include <string>

#include "mapping/core/frame.h"

namespace changemon {

struct ArkitWriterOptions {
  // Landscape resolution of the RGB camera that the written "intrinsic" refers to (the app's is
  // 1920x1440). 0: the size of the frame's colour image (portrait) if it has one, else the depth
  // resolution.
  int rgb_width = 0;
  int rgb_height = 0;
  // The app writes confidence at JPEG quality 0, which can destroy the 0/1/2 levels (see the
  // field notes); 100 keeps them. Set 0 to reproduce the app's files.
  int confidence_jpeg_quality = 100;
  int rgb_jpeg_quality = 90;  // for colour that is not already JPEG
};

class ArkitScanWriter {
 public:
  // Creates dir/{RGB,Confidence,Frame,Panoptic} as needed; throws ScanError naming a folder that
  // cannot be created.
  explicit ArkitScanWriter(const std::string& dir, ArkitWriterOptions options = {});

  // Writes frame number k. The frame's pose may be in either camera_axes; its colour, if any,
  // must be the portrait image (as ArkitScanReader returns it): JPEG is written byte for byte,
  // PNG is re-encoded, none gives a grey image of the RGB resolution. A frame without
  // confidence gets no confidence file, one without labels no panoptic files. Throws ScanError
  // (naming the file) for frames that cannot be written (bad sizes, ids beyond 24 bits).
  void write(int64_t k, const RawFrame& frame) const;

 private:
  std::string dir_;
  ArkitWriterOptions options_;
};

}  // namespace changemon
