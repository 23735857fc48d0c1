#include "mapping/core/frame_decoder.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <utility>
#include <vector>

namespace changemon {
namespace {

DecodeResult reject(RejectReason reason, std::string detail) {
  DecodeResult r;
  r.reason = reason;
  r.detail = std::move(detail);
  return r;
}

// Shortest text that reads back as the same double (so details show the offending value).
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  double back = 0;
  for (int digits = 6; digits < 17; ++digits) {
    char shorter[32];
    std::snprintf(shorter, sizeof shorter, "%.*g", digits, v);
    if (std::sscanf(shorter, "%lf", &back) == 1 && back == v) return shorter;
  }
  return buf;
}
std::string num(int64_t v) { return std::to_string(v); }

bool validDimension(int32_t v) { return v > 0 && v <= kMaxFrameDimension; }

// Little-endian loads assembled from bytes: independent of host byte order and alignment.
inline uint16_t loadU16(const uint8_t* p) {
  return static_cast<uint16_t>(p[0] | (static_cast<uint16_t>(p[1]) << 8));
}
inline uint32_t loadU32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) |
         (static_cast<uint32_t>(p[2]) << 16) | (static_cast<uint32_t>(p[3]) << 24);
}
inline float loadF32(const uint8_t* p) {
  uint32_t bits = loadU32(p);
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}
inline int32_t loadI32(const uint8_t* p) {
  uint32_t bits = loadU32(p);
  int32_t i;
  std::memcpy(&i, &bits, sizeof i);
  return i;
}

std::optional<DecodeResult> checkIntrinsics(const CameraIntrinsics& k) {
  const std::pair<const char*, double> fields[] = {
      {"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy}};
  for (const auto& [name, v] : fields)
    if (!std::isfinite(v))
      return reject(RejectReason::kBadIntrinsics,
                    std::string("depth_camera.") + name + " " + num(v) + " is not finite");
  if (k.fx <= 0)
    return reject(RejectReason::kBadIntrinsics, "depth_camera.fx " + num(k.fx) + " <= 0");
  if (k.fy <= 0)
    return reject(RejectReason::kBadIntrinsics, "depth_camera.fy " + num(k.fy) + " <= 0");
  return std::nullopt;
}

std::optional<DecodeResult> checkPose(const std::array<double, 16>& m) {
  for (int i = 0; i < 16; ++i)
    if (!std::isfinite(m[i]))
      return reject(RejectReason::kBadPose,
                    "world_T_camera[" + std::to_string(i) + "] " + num(m[i]) + " is not finite");
  constexpr double kLastRowTolerance = 1e-9;
  if (std::abs(m[12]) > kLastRowTolerance || std::abs(m[13]) > kLastRowTolerance ||
      std::abs(m[14]) > kLastRowTolerance || std::abs(m[15] - 1) > kLastRowTolerance)
    return reject(RejectReason::kBadPose, "world_T_camera last row (" + num(m[12]) + ", " +
                                              num(m[13]) + ", " + num(m[14]) + ", " + num(m[15]) +
                                              ") != (0, 0, 0, 1)");
  Eigen::Matrix3d r;
  r << m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10];
  const double off = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  constexpr double kOrthonormalTolerance = 1e-3;
  if (off > kOrthonormalTolerance)
    return reject(RejectReason::kBadPose,
                  "world_T_camera rotation not orthonormal: max |R^T R - I| = " + num(off) + " > " +
                      num(kOrthonormalTolerance));
  const double det = r.determinant();
  if (det <= 0)
    return reject(RejectReason::kBadPose,
                  "world_T_camera rotation determinant " + num(det) + " <= 0 (a reflection)");
  return std::nullopt;
}

// Checks the label image's size and shape; sets *has_labels when the frame carries labels.
std::optional<DecodeResult> checkLabels(const RawFrame& raw, bool* has_labels) {
  const int32_t w = raw.depth_camera.width, h = raw.depth_camera.height;
  const int32_t lw = raw.label_width, lh = raw.label_height;
  *has_labels = !(lw == 0 && lh == 0);
  if (*has_labels && (!validDimension(lw) || !validDimension(lh)))
    return reject(RejectReason::kBadDimensions,
                  "label_width x label_height " + num(int64_t{lw}) + "x" + num(int64_t{lh}) +
                      " outside 1.." + num(int64_t{kMaxFrameDimension}) + " (0x0 = no labels)");
  const int64_t expected = *has_labels ? int64_t{lw} * lh * 4 : 0;
  if (static_cast<int64_t>(raw.labels.size()) != expected)
    return reject(RejectReason::kLabelSizeMismatch,
                  "labels_nbytes " + num(static_cast<int64_t>(raw.labels.size())) +
                      " != " + num(int64_t{lw}) + "*" + num(int64_t{lh}) + "*4 = " + num(expected));
  if (!*has_labels) return std::nullopt;
  // Same aspect ratio within the rounding of one label pixel in each direction:
  // |lh - lw*h/w| <= 1 and |lw - lh*w/h| <= 1, i.e. |lw*h - lh*w| <= min(w, h).
  const int64_t cross = std::abs(int64_t{lw} * h - int64_t{lh} * w);
  if (cross > std::min(w, h))
    return reject(RejectReason::kLabelAspectMismatch,
                  "label image " + num(int64_t{lw}) + "x" + num(int64_t{lh}) +
                      " has not the aspect ratio of the depth image " + num(int64_t{w}) + "x" +
                      num(int64_t{h}));
  return std::nullopt;
}

// Segment ids sorted for lookup, with their index in the frame's table.
using SegmentLookup = std::vector<std::pair<int32_t, int16_t>>;

std::optional<DecodeResult> buildSegmentLookup(const std::vector<Segment>& segments,
                                               SegmentLookup* lookup) {
  if (segments.size() > kMaxFrameSegments)
    return reject(RejectReason::kTooManySegments,
                  "num_segments " + num(static_cast<int64_t>(segments.size())) + " > " +
                      num(static_cast<int64_t>(kMaxFrameSegments)));
  lookup->resize(segments.size());
  for (size_t i = 0; i < segments.size(); ++i)
    (*lookup)[i] = {segments[i].id, static_cast<int16_t>(i)};
  std::sort(lookup->begin(), lookup->end());
  for (size_t i = 1; i < lookup->size(); ++i)
    if ((*lookup)[i].first == (*lookup)[i - 1].first)
      return reject(RejectReason::kDuplicateSegmentId,
                    "segment id " + num(int64_t{(*lookup)[i].first}) + " appears twice (segments[" +
                        num(int64_t{(*lookup)[i - 1].second}) + "] and segments[" +
                        num(int64_t{(*lookup)[i].second}) + "])");
  return std::nullopt;
}

int16_t findSegment(const SegmentLookup& lookup, int32_t id) {
  auto it = std::lower_bound(lookup.begin(), lookup.end(), std::make_pair(id, int16_t{-1}));
  return it != lookup.end() && it->first == id ? it->second : int16_t{-1};
}

Eigen::Isometry3d toOpenCvPose(const std::array<double, 16>& m, CameraAxes axes) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // last row stays exactly 0 0 0 1
  pose.linear() << m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10];
  pose.translation() << m[3], m[7], m[11];
  // ARKit's camera looks down -z with y up: world_T_cv = world_T_arkit * diag(1, -1, -1).
  if (axes == CameraAxes::kArkit) {
    pose.linear().col(1) *= -1;
    pose.linear().col(2) *= -1;
  }
  return pose;
}

}  // namespace

const char* rejectReasonName(RejectReason reason) {
  switch (reason) {
    case RejectReason::kBadDimensions:
      return "bad_dimensions";
    case RejectReason::kDepthSizeMismatch:
      return "depth_size_mismatch";
    case RejectReason::kConfidenceSizeMismatch:
      return "confidence_size_mismatch";
    case RejectReason::kLabelSizeMismatch:
      return "label_size_mismatch";
    case RejectReason::kLabelAspectMismatch:
      return "label_aspect_mismatch";
    case RejectReason::kBadIntrinsics:
      return "bad_intrinsics";
    case RejectReason::kBadPose:
      return "bad_pose";
    case RejectReason::kUnknownCameraAxes:
      return "unknown_camera_axes";
    case RejectReason::kUnknownDepthFormat:
      return "unknown_depth_format";
    case RejectReason::kDuplicateSegmentId:
      return "duplicate_segment_id";
    case RejectReason::kTooManySegments:
      return "too_many_segments";
    case RejectReason::kTimeWentBackwards:
      return "time_went_backwards";
    case RejectReason::kCount:
      break;
  }
  return "unknown_reason";
}

DecodeResult decodeFrame(const RawFrame& raw) {
  const CameraIntrinsics& k = raw.depth_camera;
  if (!validDimension(k.width) || !validDimension(k.height))
    return reject(RejectReason::kBadDimensions,
                  "depth_camera width x height " + num(int64_t{k.width}) + "x" +
                      num(int64_t{k.height}) + " outside 1.." + num(int64_t{kMaxFrameDimension}));
  // Both dimensions are in 1..4096 from here on, so pixel counts and byte sizes fit easily in
  // int64 (and in int32 for the pixel count).
  const int32_t w = k.width, h = k.height;
  const int64_t pixels = int64_t{w} * h;

  if (raw.depth_format != static_cast<int8_t>(DepthFormat::kF32Meters) &&
      raw.depth_format != static_cast<int8_t>(DepthFormat::kU16Millimeters))
    return reject(RejectReason::kUnknownDepthFormat,
                  "depth_format " + num(int64_t{raw.depth_format}) +
                      " is neither DEPTH_F32_M (0) nor DEPTH_U16_MM (1)");
  if (raw.camera_axes != static_cast<int8_t>(CameraAxes::kOpenCv) &&
      raw.camera_axes != static_cast<int8_t>(CameraAxes::kArkit))
    return reject(RejectReason::kUnknownCameraAxes,
                  "camera_axes " + num(int64_t{raw.camera_axes}) +
                      " is neither AXES_OPENCV (0) nor AXES_ARKIT (1)");
  if (auto bad = checkIntrinsics(k)) return std::move(*bad);
  if (auto bad = checkPose(raw.world_T_camera)) return std::move(*bad);

  const bool f32 = raw.depth_format == static_cast<int8_t>(DepthFormat::kF32Meters);
  const int64_t bpp = f32 ? 4 : 2;
  if (static_cast<int64_t>(raw.depth.size()) != pixels * bpp)
    return reject(RejectReason::kDepthSizeMismatch,
                  "depth_nbytes " + num(static_cast<int64_t>(raw.depth.size())) +
                      " != " + num(int64_t{w}) + "*" + num(int64_t{h}) + "*" + num(bpp) + " = " +
                      num(pixels * bpp));
  const bool has_confidence = !raw.confidence.empty();
  if (has_confidence && static_cast<int64_t>(raw.confidence.size()) != pixels)
    return reject(RejectReason::kConfidenceSizeMismatch,
                  "confidence_nbytes " + num(static_cast<int64_t>(raw.confidence.size())) + " != " +
                      num(int64_t{w}) + "*" + num(int64_t{h}) + " = " + num(pixels) + " (nor 0)");
  bool has_labels = false;
  if (auto bad = checkLabels(raw, &has_labels)) return std::move(*bad);
  SegmentLookup lookup;
  if (auto bad = buildSegmentLookup(raw.segments, &lookup)) return std::move(*bad);

  DecodeResult result;
  DecodedFrame& out = result.frame.emplace();
  out.utime = raw.utime;
  out.rig_id = raw.rig_id;
  out.session_id = raw.session_id;
  out.seq = raw.seq;
  out.camera = k;
  out.world_T_camera = toOpenCvPose(raw.world_T_camera, static_cast<CameraAxes>(raw.camera_axes));
  out.segments = raw.segments;
  out.depth_m.resize(pixels);
  out.confidence.resize(pixels);
  out.segment_index.resize(pixels);

  // Nearest label column of each depth column: the label pixel under the depth pixel's centre,
  // floor((x + 0.5) * lw / w), in integers.
  const int32_t lw = raw.label_width, lh = raw.label_height;
  std::vector<int32_t> label_column(has_labels ? w : 0);
  for (int32_t x = 0; has_labels && x < w; ++x)
    label_column[x] = static_cast<int32_t>((int64_t{2} * x + 1) * lw / (int64_t{2} * w));

  const uint8_t* depth = raw.depth.data();
  const uint8_t* confidence = raw.confidence.data();
  // Labels come in blobs: remembering the last id skips most lookups.
  int32_t last_id = 0;
  int16_t last_index = -1;
  int64_t invalid_depth = 0, unknown_labels = 0;
  for (int32_t y = 0; y < h; ++y) {
    const int64_t row = int64_t{y} * w;
    const uint8_t* label_row =
        has_labels ? raw.labels.data() + ((int64_t{2} * y + 1) * lh / (int64_t{2} * h)) * lw * 4
                   : nullptr;
    for (int32_t x = 0; x < w; ++x) {
      const int64_t i = row + x;
      float d = f32 ? loadF32(depth + 4 * i) : static_cast<float>(loadU16(depth + 2 * i)) / 1000.0f;
      // !(d > 0) is also true for NaN.
      if (!(d > 0) || !std::isfinite(d)) {
        d = 0;
        ++invalid_depth;
      }
      out.depth_m[i] = d;
      // A level above kHigh is none of ARKit's: an unknown level is not trusted, so it is low.
      const uint8_t c = has_confidence ? confidence[i] : uint8_t{kConfidenceHigh};
      out.confidence[i] = c > kConfidenceHigh ? uint8_t{kConfidenceLow} : c;
      int16_t index = -1;
      if (has_labels) {
        const int32_t id = loadI32(label_row + 4 * int64_t{label_column[x]});
        if (id != last_id) {
          last_id = id;
          last_index = id == 0 ? int16_t{-1} : findSegment(lookup, id);
        }
        index = last_index;
        if (index < 0 && id != 0) ++unknown_labels;
      }
      out.segment_index[i] = index;
    }
  }
  out.invalid_depth_pixels = invalid_depth;
  out.unknown_label_pixels = unknown_labels;
  return result;
}

DecodeResult FrameDecoder::decode(const RawFrame& raw) {
  auto last = last_utime_by_rig_.find(raw.rig_id);
  DecodeResult r;
  if (last != last_utime_by_rig_.end() && raw.utime < last->second) {
    r = reject(RejectReason::kTimeWentBackwards,
               "utime " + num(raw.utime) + " < " + num(last->second) +
                   ", the newest accepted utime of rig '" + raw.rig_id + "'");
  } else {
    r = decodeFrame(raw);
  }
  if (!r.ok()) {
    ++reject_counts_[static_cast<int>(r.reason)];
    return r;
  }
  if (last != last_utime_by_rig_.end())
    last->second = raw.utime;
  else
    last_utime_by_rig_.emplace(raw.rig_id, raw.utime);
  ++accepted_;
  return r;
}

int64_t FrameDecoder::rejected() const {
  int64_t total = 0;
  for (int64_t c : reject_counts_) total += c;
  return total;
}

Eigen::Vector3d pixelToCamera(const CameraIntrinsics& k, double u, double v, double depth) {
  return {(u - k.cx) / k.fx * depth, (v - k.cy) / k.fy * depth, depth};
}

bool cameraToPixel(const CameraIntrinsics& k, const Eigen::Vector3d& p, double* u, double* v) {
  if (!(p.z() > 0)) return false;
  *u = k.fx * p.x() / p.z() + k.cx;
  *v = k.fy * p.y() / p.z() + k.cy;
  return true;
}

}  // namespace changemon
