#pragma once
// Writes RawFrames as a 7-Scenes / 3DMatch style folder (see frames_scan_reader.h), exactly the
// inverse of FramesScanReader: camera-intrinsics.txt (once), frame-%06d.depth.png (16-bit, value
// = round(metres * depth_scale), 0 = invalid), frame-%06d.pose.txt (camera-to-world, OpenCV
// axes), and when the frame has them .color.{png,jpg}, .confidence.png, .panoptic.{png,json}.

#include <cstdint>
#include <optional>
#include <string>

#include "mapping/core/frame.h"

namespace changemon {

struct FramesWriterOptions {
  double depth_scale = 1000;  // png value per metre
};

class FramesScanWriter {
 public:
  // Creates `dir` if needed; throws ScanError when it cannot.
  explicit FramesScanWriter(const std::string& dir, FramesWriterOptions options = {});

  // Writes frame number k. The format has one camera for all frames: a frame whose intrinsics
  // differ from the first written one is an error. Depth that does not fit 16 bits at
  // depth_scale (or is not finite / positive) is written as 0 (invalid). Throws ScanError.
  void write(int64_t k, const RawFrame& frame);

 private:
  std::string dir_;
  FramesWriterOptions options_;
  std::optional<CameraIntrinsics> camera_;
};

}  // namespace changemon
