#pragma once
// Validation and decoding of a RawFrame into a DecodedFrame. Never crashes on bad input: every
// rejection has a named reason with its own counter (see RejectReason).

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>

#include "mapping/core/frame.h"

namespace changemon {

// Largest accepted width or height of the depth and label images.
constexpr int32_t kMaxFrameDimension = 4096;
// Most segments a frame may carry: DecodedFrame::segment_index is int16_t with -1 = unlabelled.
constexpr size_t kMaxFrameSegments = 32767;

enum class RejectReason : int {
  kBadDimensions = 0,       // width/height zero, negative or above 4096 (depth or labels)
  kDepthSizeMismatch,       // depth bytes != width * height * bytes per pixel
  kConfidenceSizeMismatch,  // confidence neither empty nor width * height bytes
  kLabelSizeMismatch,       // label bytes != label_width * label_height * 4
  kLabelAspectMismatch,     // label image aspect ratio differs from the depth image
  kBadIntrinsics,           // fx, fy, cx, cy not finite, or fx/fy not positive
  kBadPose,             // not finite, rotation not orthonormal within 1e-3, last row not 0 0 0 1
  kUnknownCameraAxes,   // camera_axes not AXES_OPENCV or AXES_ARKIT
  kUnknownDepthFormat,  // depth_format not DEPTH_F32_M or DEPTH_U16_MM
  kDuplicateSegmentId,  // two segments share an id
  kTooManySegments,     // more segments than a frame can index (32767)
  kTimeWentBackwards,   // utime older than the previous frame of the same rig
  kCount
};

// Stable snake_case name of a reason, used in logs, status messages and summaries.
const char* rejectReasonName(RejectReason reason);

struct DecodeResult {
  std::optional<DecodedFrame> frame;           // set when accepted
  RejectReason reason = RejectReason::kCount;  // set when rejected
  std::string detail;  // human-readable: what exactly was wrong, with the offending values
  bool ok() const { return frame.has_value(); }
};

// Stateless checks and conversion of one frame (everything except per-rig ordering), in this
// order: depth dimensions, depth_format, camera_axes, intrinsics, pose, depth size, confidence
// size, label dimensions, label size, label aspect, segment count, duplicate segment ids. An
// accepted frame is decoded in one pass over the pixels: invalid depth becomes 0, confidence
// levels above kHigh become kLow, labels are sampled nearest-neighbour onto the depth grid and
// ids that are 0 or not in the segment table become -1 (the latter counted). Labels may be absent
// (label_width = label_height = 0, no bytes): every pixel is then unlabelled.
DecodeResult decodeFrame(const RawFrame& raw);

// Per-rig ordering on top of decodeFrame: a frame whose utime is strictly older than the newest
// accepted frame of its rig is rejected with kTimeWentBackwards (checked first, so such a frame
// costs no pixel pass). An equal utime is accepted: it is not time going backwards, and sensor
// clocks with coarse ticks can stamp two frames alike. Rejected frames never move the rig's
// clock. Rigs are independent. One instance per input stream.
class FrameDecoder {
 public:
  DecodeResult decode(const RawFrame& raw);
  const std::array<int64_t, static_cast<int>(RejectReason::kCount)>& rejectCounts() const {
    return reject_counts_;
  }
  int64_t rejectCount(RejectReason reason) const {
    return reject_counts_[static_cast<int>(reason)];
  }
  int64_t accepted() const { return accepted_; }
  int64_t rejected() const;

  // Newest accepted utime per rig: saved with the daemon's state so that, after a restart,
  // frames the map already holds are recognised as old.
  const std::map<std::string, int64_t>& rigClocks() const { return last_utime_by_rig_; }
  void restoreRigClocks(std::map<std::string, int64_t> clocks) {
    last_utime_by_rig_ = std::move(clocks);
  }

 private:
  std::map<std::string, int64_t> last_utime_by_rig_;
  std::array<int64_t, static_cast<int>(RejectReason::kCount)> reject_counts_{};
  int64_t accepted_ = 0;
};

// Pinhole camera model in OpenCV axes (x right, y down, z forward); (u, v) are pixel
// coordinates with the centre of pixel (0, 0) at (0, 0).
Eigen::Vector3d pixelToCamera(const CameraIntrinsics& k, double u, double v, double depth);
// Returns false when the point is behind the camera (z <= 0).
bool cameraToPixel(const CameraIntrinsics& k, const Eigen::Vector3d& p, double* u, double* v);

}  // namespace changemon
