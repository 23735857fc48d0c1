#pragma once
// Reader of 7-Scenes / 3DMatch style scan folders:
//   camera-intrinsics.txt         3x3 pinhole matrix of the depth camera, whitespace separated
//   frame-%06d.depth.png          16-bit, metres = value / depth_scale, 0 = invalid (65535 too:
//                                 7-Scenes marks missing depth with it)
//   frame-%06d.pose.txt           4x4 camera-to-world, OpenCV axes
//   frame-%06d.color.{png,jpg}    optional, passed on as bytes
//   frame-%06d.confidence.png     optional, 8-bit levels 0/1/2
//   frame-%06d.panoptic.{png,json} optional COCO panoptic labels, same orientation as depth
// A frame exists when its depth or its pose exists; the other one missing is an error.

#include <Eigen/Core>

#include <string>
#include <vector>

#include "mapping/io/scan_reader.h"

namespace changemon {

class FramesScanReader : public ScanReader {
 public:
  // Throws ScanError when `dir` is not a folder or camera-intrinsics.txt is missing or bad.
  FramesScanReader(const std::string& dir, const ScanOptions& options);

  size_t size() const override { return frames_.size(); }
  RawFrame read(size_t index) const override;
  std::string formatName() const override { return "frames"; }
  std::string frameSource(size_t index) const override;

 private:
  struct FrameStem {
    int64_t k = 0;
    std::string stem;  // "<dir>/frame-000123"
  };

  std::string dir_;
  ScanOptions options_;
  std::string session_id_;
  Eigen::Matrix3d K_;
  std::vector<FrameStem> frames_;
};

// Reads a whitespace-separated rows x cols matrix of numbers from a text file; throws ScanError
// naming the file (and the line of a bad token).
Eigen::MatrixXd readMatrixFile(const std::string& path, int rows, int cols);

}  // namespace changemon
