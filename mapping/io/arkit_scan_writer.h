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
  // The app writes confidence as a quality-0 JPEG, which can destroy the 0/1/2 levels (see the
  // field notes; even quality 100 changes ~5 % of the levels). By default the writer stores a
  // lossless Confidence/confidence_<k>.png, which the reader accepts too; set
  // confidence_as_jpeg to reproduce the app's lossy files at confidence_jpeg_quality.
  bool confidence_as_jpeg = false;
  int confidence_jpeg_quality = 0;
};

class ArkitScanWriter {
 public:
  // Creates dir/{RGB,Confidence,Frame,Panoptic} as needed; throws ScanError naming a folder that
  // cannot be created.
  explicit ArkitScanWriter(const std::string& dir, ArkitWriterOptions options = {});

  // Writes frame number k. The frame's pose may be in either camera_axes; its colour, if any,
  // must be the portrait image (as ArkitScanReader returns it): JPEG is written byte for byte as
  // RGB/rgb_<k>.jpg, PNG as RGB/rgb_<k>.png, none gives a grey JPEG of the RGB resolution. A frame
  // without confidence gets no confidence file, one without labels no panoptic files. Throws
  // ScanError (naming the file) for frames that cannot be written (bad sizes, ids beyond 24 bits).
  void write(int64_t k, const RawFrame& frame) const;

 private:
  std::string dir_;
  ArkitWriterOptions options_;
};

}  // namespace changemon
