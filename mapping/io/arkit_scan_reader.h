#pragma once
// Reader of the folders the RGB-D-Scan-with-ARKit app writes (the paper's scanner):
//   RGB/rgb_<k>.jpg                portrait colour image (landscape sensor image rotated 90 deg
//                                  clockwise), quality-0 JPEG
//   Confidence/confidence_<k>.jpg  portrait, raw levels 0/1/2 in a quality-0 JPEG (optional)
//   Frame/frame_<k>.json           {"intrinsic": 3x3 column-major for the landscape RGB
//                                  resolution, "view_matrix": 4x4 column-major world-to-camera
//                                  for the portrait orientation, "depth_map": {width, height,
//                                  values: landscape row-major float32 metres}}
//   Panoptic/panoptic_<k>.png+json COCO panoptic labels in the portrait orientation (optional)
// The app saves no timestamps (utime comes from ScanOptions::fps) and writes the JSON in an async
// task after the JPEGs, so a JSON may belong to a slightly later ARKit frame: nothing in the
// files allows to detect that.

#include <Eigen/Core>

#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "mapping/io/scan_reader.h"

namespace changemon {

// The pose convention, derived once (the chain of the paper's own reader):
//   world = inverse(V) * diag(1,-1,-1,1) * Rz(90) * [d * K^-1 (x, y, 1); 1]
// with V the view_matrix, K the landscape intrinsics and Rz(90) = [[0,-1,0],[1,0,0],[0,0,1]].
// The decoder converts an AXES_ARKIT pose W with world_T_cv = W * F, F = diag(1,-1,-1), and then
// maps the OpenCV camera point p = d * K^-1 (x, y, 1) to W * F * p. Equating for every p:
//   W * F = inverse(V) * F * Rz(90)   =>   W = inverse(V) * F * Rz(90) * F = inverse(V) * Rz(-90)
// since F * Rz(90) * F = [[0,1,0],[-1,0,0],[0,0,1]] = Rz(-90). W is the landscape ARKit camera
// (x right, y up, looking down -z) to world, i.e. ARKit's camera.transform, so frames are
// emitted with camera_axes = AXES_ARKIT and world_T_camera = W.
Eigen::Matrix4d arkitWorldTCameraFromViewMatrix(const Eigen::Matrix4d& view_matrix);
// The inverse: the view_matrix the app writes for a landscape ARKit-axes camera pose W.
Eigen::Matrix4d arkitViewMatrixFromWorldTCamera(const Eigen::Matrix4d& world_T_arkit);

class ArkitScanReader : public ScanReader {
 public:
  // Throws ScanError when `dir` holds none of RGB/, Frame/, Confidence/.
  ArkitScanReader(const std::string& dir, const ScanOptions& options);

  size_t size() const override { return frames_.size(); }
  RawFrame read(size_t index) const override;
  std::string formatName() const override { return "arkit"; }
  std::string frameSource(size_t index) const override;

 private:
  struct FrameFiles {
    int64_t k = 0;
    std::string rgb, confidence, json, panoptic_png, panoptic_json;  // empty when absent
  };
  std::string pathOf(const std::string& folder, const std::string& stem, int64_t k,
                     const std::string& ext) const;
  void readConfidence(const FrameFiles& files, RawFrame* frame) const;

  std::string dir_;
  ScanOptions options_;
  std::string session_id_;
  std::vector<FrameFiles> frames_;
  mutable std::once_flag warned_flat_confidence_;
};

}  // namespace changemon
