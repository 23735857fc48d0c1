// Validation and decoding of raw frames: every rejection reason next to a valid frame that
// differs from it only in the offending field, per-pixel conversions, label resampling, both
// camera axis conventions and per-rig time ordering.
#include <gtest/gtest.h>

#include <climits>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>

#include "mapping/core/frame_decoder.h"

namespace changemon {
namespace {

void putU16(std::vector<uint8_t>* buf, size_t i, uint16_t v) {
  (*buf)[2 * i] = static_cast<uint8_t>(v);
  (*buf)[2 * i + 1] = static_cast<uint8_t>(v >> 8);
}
void putU32(std::vector<uint8_t>* buf, size_t i, uint32_t v) {
  for (int b = 0; b < 4; ++b) (*buf)[4 * i + b] = static_cast<uint8_t>(v >> (8 * b));
}
void putF32(std::vector<uint8_t>* buf, size_t i, float v) {
  uint32_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  putU32(buf, i, bits);
}
void putI32(std::vector<uint8_t>* buf, size_t i, int32_t v) {
  putU32(buf, i, static_cast<uint32_t>(v));
}

void setPose(RawFrame* f, const Eigen::Matrix3d& r, const Eigen::Vector3d& t) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) f->world_T_camera[4 * i + j] = r(i, j);
    f->world_T_camera[4 * i + 3] = t(i);
  }
  f->world_T_camera[12] = f->world_T_camera[13] = f->world_T_camera[14] = 0;
  f->world_T_camera[15] = 1;
}

// A valid w x h frame: depth 1.5 m everywhere, all confidence high, labels of the same size all
// showing segment 5, identity pose.
RawFrame validFrame(int w = 8, int h = 6) {
  RawFrame f;
  f.utime = 1000;
  f.rig_id = "rig-a";
  f.session_id = "s1";
  f.seq = 1;
  f.depth_camera = {w, h, 10.0, 11.0, (w - 1) / 2.0, (h - 1) / 2.0};
  setPose(&f, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
  f.depth_format = static_cast<int8_t>(DepthFormat::kF32Meters);
  f.depth.resize(size_t(w) * h * 4);
  for (int i = 0; i < w * h; ++i) putF32(&f.depth, i, 1.5f);
  f.confidence.assign(size_t(w) * h, kConfidenceHigh);
  f.label_width = w;
  f.label_height = h;
  f.labels.resize(size_t(w) * h * 4);
  for (int i = 0; i < w * h; ++i) putI32(&f.labels, i, 5);
  f.segments = {{5, 62, "chair", true, 0.9f}, {9, 120, "wall", false, 1.0f}};
  return f;
}

testing::AssertionResult accepted(const RawFrame& f) {
  DecodeResult r = decodeFrame(f);
  if (r.ok()) return testing::AssertionSuccess();
  return testing::AssertionFailure()
         << "rejected: " << rejectReasonName(r.reason) << ": " << r.detail;
}

testing::AssertionResult rejectedWith(const RawFrame& f, RejectReason reason,
                                      const std::string& detail_part = "") {
  DecodeResult r = decodeFrame(f);
  if (r.ok())
    return testing::AssertionFailure() << "accepted, expected " << rejectReasonName(reason);
  if (r.reason != reason)
    return testing::AssertionFailure() << "rejected with " << rejectReasonName(r.reason) << " ("
                                       << r.detail << "), expected " << rejectReasonName(reason);
  if (r.detail.find(detail_part) == std::string::npos)
    return testing::AssertionFailure()
           << "detail '" << r.detail << "' lacks '" << detail_part << "'";
  return testing::AssertionSuccess();
}

TEST(FrameDecoder, AcceptsValidFrameAndCopiesEverything) {
  RawFrame f = validFrame();
  DecodeResult r = decodeFrame(f);
  ASSERT_TRUE(r.ok()) << r.detail;
  const DecodedFrame& d = *r.frame;
  EXPECT_EQ(d.utime, 1000);
  EXPECT_EQ(d.rig_id, "rig-a");
  EXPECT_EQ(d.session_id, "s1");
  EXPECT_EQ(d.seq, 1);
  EXPECT_EQ(d.width(), 8);
  EXPECT_EQ(d.height(), 6);
  EXPECT_EQ(d.camera.fy, 11.0);
  ASSERT_EQ(d.depth_m.size(), 48u);
  ASSERT_EQ(d.confidence.size(), 48u);
  ASSERT_EQ(d.segment_index.size(), 48u);
  for (int i = 0; i < 48; ++i) {
    EXPECT_EQ(d.depth_m[i], 1.5f);
    EXPECT_EQ(d.confidence[i], kConfidenceHigh);
    EXPECT_EQ(d.segment_index[i], 0);  // segment id 5 is segments[0]
  }
  ASSERT_EQ(d.segments.size(), 2u);
  EXPECT_EQ(d.segments[1].category, "wall");
  EXPECT_EQ(d.invalid_depth_pixels, 0);
  EXPECT_EQ(d.unknown_label_pixels, 0);
  EXPECT_TRUE(d.world_T_camera.isApprox(Eigen::Isometry3d::Identity(), 0.0));
}

TEST(FrameDecoder, RejectReasonNamesAreStableAndDistinct) {
  EXPECT_STREQ(rejectReasonName(RejectReason::kBadDimensions), "bad_dimensions");
  EXPECT_STREQ(rejectReasonName(RejectReason::kDepthSizeMismatch), "depth_size_mismatch");
  EXPECT_STREQ(rejectReasonName(RejectReason::kTimeWentBackwards), "time_went_backwards");
  std::set<std::string> names;
  for (int i = 0; i < static_cast<int>(RejectReason::kCount); ++i) {
    std::string name = rejectReasonName(static_cast<RejectReason>(i));
    EXPECT_NE(name, "unknown_reason");
    for (char c : name) EXPECT_TRUE((c >= 'a' && c <= 'z') || c == '_') << name;
    names.insert(name);
  }
  EXPECT_EQ(names.size(), static_cast<size_t>(RejectReason::kCount));
}

// --- One test per rejection reason -------------------------------------------------------------

TEST(FrameDecoder, BadDepthDimensions) {
  RawFrame good = validFrame(kMaxFrameDimension, 1);
  good.labels.clear();
  good.label_width = good.label_height = 0;
  ASSERT_TRUE(accepted(good));
  for (int32_t bad_width : {0, -1, kMaxFrameDimension + 1, INT32_MAX, INT32_MIN}) {
    RawFrame bad = good;
    bad.depth_camera.width = bad_width;
    EXPECT_TRUE(rejectedWith(bad, RejectReason::kBadDimensions, std::to_string(bad_width)))
        << bad_width;
  }
  RawFrame bad = good;
  bad.depth_camera.height = 0;
  EXPECT_TRUE(rejectedWith(bad, RejectReason::kBadDimensions, "4096x0"));
}

TEST(FrameDecoder, BadLabelDimensions) {
  RawFrame good = validFrame();
  ASSERT_TRUE(accepted(good));
  for (auto [lw, lh] : {std::pair{0, 6}, {8, 0}, {-8, 6}, {8, -6}, {4097, 6}, {INT32_MAX, 6}}) {
    RawFrame bad = good;
    bad.label_width = lw;
    bad.label_height = lh;
    EXPECT_TRUE(rejectedWith(bad, RejectReason::kBadDimensions, "label_width")) << lw << "x" << lh;
  }
}

TEST(FrameDecoder, OverflowSizedDimensionsAreRejectedNotMultiplied) {
  RawFrame f = validFrame();
  f.depth_camera.width = INT32_MAX;
  f.depth_camera.height = INT32_MAX;
  EXPECT_TRUE(rejectedWith(f, RejectReason::kBadDimensions, "2147483647x2147483647"));
  f.depth_camera.width = 65536;  // 65536 * 65536 * 4 wraps to 0 in 32 bits
  f.depth_camera.height = 65536;
  f.depth.clear();
  EXPECT_TRUE(rejectedWith(f, RejectReason::kBadDimensions));
  // The largest accepted image: its byte count is computed without wrapping.
  f.depth_camera.width = f.depth_camera.height = kMaxFrameDimension;
  EXPECT_TRUE(rejectedWith(f, RejectReason::kDepthSizeMismatch,
                           "depth_nbytes 0 != 4096*4096*4 = 67108864"));
  RawFrame g = validFrame();
  g.label_width = g.label_height = INT32_MAX;
  EXPECT_TRUE(rejectedWith(g, RejectReason::kBadDimensions));
  g.label_width = 4096;
  g.label_height = 3072;
  EXPECT_TRUE(rejectedWith(g, RejectReason::kLabelSizeMismatch, "4096*3072*4 = 50331648"));
}

TEST(FrameDecoder, DepthSizeMismatch) {
  RawFrame good = validFrame();
  ASSERT_TRUE(accepted(good));
  RawFrame bad = good;
  bad.depth.pop_back();
  EXPECT_TRUE(
      rejectedWith(bad, RejectReason::kDepthSizeMismatch, "depth_nbytes 191 != 8*6*4 = 192"));
  bad = good;
  bad.depth_format = static_cast<int8_t>(DepthFormat::kU16Millimeters);  // needs 96 bytes
  EXPECT_TRUE(rejectedWith(bad, RejectReason::kDepthSizeMismatch, "8*6*2 = 96"));
  bad.depth.resize(96);
  EXPECT_TRUE(accepted(bad));
}

TEST(FrameDecoder, DetailNamesFieldAndValues) {
  RawFrame f = validFrame(256, 192);
  f.depth.resize(1000);
  DecodeResult r = decodeFrame(f);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.detail, "depth_nbytes 1000 != 256*192*4 = 196608");
}

TEST(FrameDecoder, ConfidenceSizeMismatch) {
  RawFrame good = validFrame();
  ASSERT_TRUE(accepted(good));
  RawFrame bad = good;
  bad.confidence.pop_back();
  EXPECT_TRUE(rejectedWith(bad, RejectReason::kConfidenceSizeMismatch, "confidence_nbytes 47"));
  bad.confidence.resize(49);
  EXPECT_TRUE(rejectedWith(bad, RejectReason::kConfidenceSizeMismatch, "confidence_nbytes 49"));
}

TEST(FrameDecoder, ConfidenceLevels) {
  RawFrame f = validFrame();
  f.confidence.clear();  // no confidence map: everything high
  DecodeResult r = decodeFrame(f);
  ASSERT_TRUE(r.ok()) << r.detail;
  for (uint8_t c : r.frame->confidence) EXPECT_EQ(c, kConfidenceHigh);

  f.confidence.assign(48, kConfidenceMedium);
  f.confidence[0] = 0;
  f.confidence[1] = 1;
  f.confidence[2] = 2;
  f.confidence[3] = 3;    // unknown level: not trusted
  f.confidence[4] = 255;  // unknown level: not trusted
  r = decodeFrame(f);
  ASSERT_TRUE(r.ok()) << r.detail;
  EXPECT_EQ(r.frame->confidence[0], kConfidenceLow);
  EXPECT_EQ(r.frame->confidence[1], kConfidenceMedium);
  EXPECT_EQ(r.frame->confidence[2], kConfidenceHigh);
  EXPECT_EQ(r.frame->confidence[3], kConfidenceLow);
  EXPECT_EQ(r.frame->confidence[4], kConfidenceLow);
  EXPECT_EQ(r.frame->confidence[5], kConfidenceMedium);
}

TEST(FrameDecoder, LabelSizeMismatch) {
  RawFrame good = validFrame();
  ASSERT_TRUE(accepted(good));
  RawFrame bad = good;
  bad.labels.pop_back();
  EXPECT_TRUE(
      rejectedWith(bad, RejectReason::kLabelSizeMismatch, "labels_nbytes 191 != 8*6*4 = 192"));
  // Bytes without dimensions are a mismatch too, not silently ignored.
  bad = good;
  bad.label_width = bad.label_height = 0;
  EXPECT_TRUE(rejectedWith(bad, RejectReason::kLabelSizeMismatch, "0*0*4 = 0"));
}

TEST(FrameDecoder, LabelsMayBeAbsent) {
  RawFrame f = validFrame();
  f.label_width = f.label_height = 0;
  f.labels.clear();
  DecodeResult r = decodeFrame(f);
  ASSERT_TRUE(r.ok()) << r.detail;
  for (int16_t s : r.frame->segment_index) EXPECT_EQ(s, -1);
  EXPECT_EQ(r.frame->unknown_label_pixels, 0);
  EXPECT_EQ(r.frame->segments.size(), 2u);
}

TEST(FrameDecoder, LabelAspectMismatch) {
  RawFrame good = validFrame();
  good.label_width = 4;
  good.label_height = 3;
  good.labels.assign(4 * 3 * 4, 0);
  ASSERT_TRUE(accepted(good));
  RawFrame bad = good;
  bad.label_height = 2;  // 4x2 is 2:1, depth 8x6 is 4:3
  bad.labels.assign(4 * 2 * 4, 0);
  EXPECT_TRUE(rejectedWith(bad, RejectReason::kLabelAspectMismatch, "4x2"));
  bad.label_width = 6;  // 6x6 against 8x6
  bad.label_height = 6;
  bad.labels.assign(6 * 6 * 4, 0);
  EXPECT_TRUE(rejectedWith(bad, RejectReason::kLabelAspectMismatch, "8x6"));

  // Within the rounding of one label pixel: 256x191 depth with 128x96 labels (95.5 rounded up).
  RawFrame odd = validFrame(256, 191);
  odd.label_width = 128;
  odd.label_height = 96;
  odd.labels.assign(128 * 96 * 4, 0);
  EXPECT_TRUE(accepted(odd));
  odd.label_height = 98;  // 2.5 label pixels off
  odd.labels.assign(128 * 98 * 4, 0);
  EXPECT_TRUE(rejectedWith(odd, RejectReason::kLabelAspectMismatch));
}

TEST(FrameDecoder, BadIntrinsics) {
  RawFrame good = validFrame();
  ASSERT_TRUE(accepted(good));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    double CameraIntrinsics::*field;
    double value;
    const char* detail;
  };
  for (const Case& c : {Case{&CameraIntrinsics::fx, 0.0, "depth_camera.fx 0 <= 0"},
                        Case{&CameraIntrinsics::fx, -10.0, "depth_camera.fx -10 <= 0"},
                        Case{&CameraIntrinsics::fy, 0.0, "depth_camera.fy 0 <= 0"},
                        Case{&CameraIntrinsics::fy, nan, "depth_camera.fy nan is not finite"},
                        Case{&CameraIntrinsics::cx, inf, "depth_camera.cx inf is not finite"},
                        Case{&CameraIntrinsics::cy, -inf, "depth_camera.cy -inf is not finite"}}) {
    RawFrame bad = good;
    bad.depth_camera.*c.field = c.value;
    EXPECT_TRUE(rejectedWith(bad, RejectReason::kBadIntrinsics, c.detail));
  }
  RawFrame other = good;  // negative principal points are legal (a cropped image)
  other.depth_camera.cx = -3;
  EXPECT_TRUE(accepted(other));
}

TEST(FrameDecoder, BadPose) {
  RawFrame good = validFrame();
  const Eigen::Matrix3d rot =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).matrix();
  setPose(&good, rot, Eigen::Vector3d(1, -2, 3));
  ASSERT_TRUE(accepted(good));

  RawFrame bad = good;
  bad.world_T_camera[7] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(rejectedWith(bad, RejectReason::kBadPose, "world_T_camera[7] nan is not finite"));
  bad = good;
  bad.world_T_camera[0] = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(rejectedWith(bad, RejectReason::kBadPose, "world_T_camera[0] inf"));
  bad = good;
  bad.world_T_camera[13] = 1e-6;
  EXPECT_TRUE(rejectedWith(bad, RejectReason::kBadPose, "last row (0, 1e-06, 0, 1)"));
  bad = good;
  bad.world_T_camera[15] = 2;
  EXPECT_TRUE(rejectedWith(bad, RejectReason::kBadPose, "last row"));
  bad = good;  // a scaled rotation is not rigid
  setPose(&bad, rot * 1.01, Eigen::Vector3d(1, -2, 3));
  EXPECT_TRUE(rejectedWith(bad, RejectReason::kBadPose, "not orthonormal"));
  bad = good;  // a reflection is orthonormal but not a rotation
  setPose(&bad, rot * Eigen::Vector3d(1, 1, -1).asDiagonal(), Eigen::Vector3d(1, -2, 3));
  EXPECT_TRUE(rejectedWith(bad, RejectReason::kBadPose, "determinant -1"));

  // Within tolerance: a rotation rounded to float precision, and a 1e-4 perturbation.
  RawFrame close = good;
  for (double& v : close.world_T_camera) v = static_cast<float>(v);
  close.world_T_camera[15] = 1;
  EXPECT_TRUE(accepted(close));
  close.world_T_camera[1] += 1e-4;
  EXPECT_TRUE(accepted(close));
  close.world_T_camera[1] += 2e-3;
  EXPECT_TRUE(rejectedWith(close, RejectReason::kBadPose, "not orthonormal"));
}

TEST(FrameDecoder, UnknownCameraAxes) {
  RawFrame good = validFrame();
  good.camera_axes = static_cast<int8_t>(CameraAxes::kArkit);
  ASSERT_TRUE(accepted(good));
  for (int8_t axes : {int8_t{2}, int8_t{-1}, int8_t{127}}) {
    RawFrame bad = good;
    bad.camera_axes = axes;
    EXPECT_TRUE(rejectedWith(bad, RejectReason::kUnknownCameraAxes,
                             "camera_axes " + std::to_string(axes) + " is neither"));
  }
}

TEST(FrameDecoder, UnknownDepthFormat) {
  RawFrame good = validFrame();
  ASSERT_TRUE(accepted(good));
  for (int8_t format : {int8_t{2}, int8_t{-128}}) {
    RawFrame bad = good;
    bad.depth_format = format;
    EXPECT_TRUE(rejectedWith(bad, RejectReason::kUnknownDepthFormat,
                             "depth_format " + std::to_string(format)));
  }
}

TEST(FrameDecoder, DuplicateSegmentId) {
  RawFrame good = validFrame();
  good.segments.push_back({11, 1, "cup", true, 0.5f});
  ASSERT_TRUE(accepted(good));
  RawFrame bad = good;
  bad.segments[2].id = 5;
  EXPECT_TRUE(rejectedWith(bad, RejectReason::kDuplicateSegmentId,
                           "segment id 5 appears twice (segments[0] and segments[2])"));
}

TEST(FrameDecoder, TooManySegments) {
  RawFrame good = validFrame();
  good.segments.clear();
  for (int32_t i = 0; i < static_cast<int32_t>(kMaxFrameSegments); ++i)
    good.segments.push_back({1000 + i, 1, "thing", true, 1.0f});
  // The last segment's index still fits the frame's int16 index.
  for (int i = 0; i < 48; ++i) putI32(&good.labels, i, 1000 + 32766);
  DecodeResult r = decodeFrame(good);
  ASSERT_TRUE(r.ok()) << r.detail;
  EXPECT_EQ(r.frame->segment_index[0], 32766);

  RawFrame bad = good;
  bad.segments.push_back({999, 1, "thing", true, 1.0f});
  EXPECT_TRUE(rejectedWith(bad, RejectReason::kTooManySegments, "num_segments 32768 > 32767"));
}

TEST(FrameDecoder, TimeWentBackwardsPerRig) {
  FrameDecoder decoder;
  auto frame = [](const std::string& rig, int64_t utime) {
    RawFrame f = validFrame();
    f.rig_id = rig;
    f.utime = utime;
    return f;
  };
  EXPECT_TRUE(decoder.decode(frame("a", 100)).ok());
  EXPECT_TRUE(decoder.decode(frame("a", 200)).ok());
  DecodeResult r = decoder.decode(frame("a", 150));
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.reason, RejectReason::kTimeWentBackwards);
  EXPECT_NE(r.detail.find("utime 150 < 200"), std::string::npos) << r.detail;
  EXPECT_NE(r.detail.find("'a'"), std::string::npos) << r.detail;
  // Another rig has its own clock.
  EXPECT_TRUE(decoder.decode(frame("b", 150)).ok());
  EXPECT_TRUE(decoder.decode(frame("b", 50)).reason == RejectReason::kTimeWentBackwards);
  // An equal utime is not backwards; the rejected 150 did not move rig a's clock.
  EXPECT_TRUE(decoder.decode(frame("a", 200)).ok());
  EXPECT_FALSE(decoder.decode(frame("a", 199)).ok());
  EXPECT_TRUE(decoder.decode(frame("a", 201)).ok());
  // A malformed frame does not move the clock either.
  RawFrame broken = frame("a", 5000);
  broken.depth.clear();
  EXPECT_EQ(decoder.decode(broken).reason, RejectReason::kDepthSizeMismatch);
  EXPECT_TRUE(decoder.decode(frame("a", 300)).ok());

  EXPECT_EQ(decoder.accepted(), 6);
  EXPECT_EQ(decoder.rejectCount(RejectReason::kTimeWentBackwards), 3);
  EXPECT_EQ(decoder.rejectCount(RejectReason::kDepthSizeMismatch), 1);
  EXPECT_EQ(decoder.rejected(), 4);
  EXPECT_EQ(decoder.rejectCounts()[static_cast<int>(RejectReason::kBadPose)], 0);
}

// --- Per-pixel decoding ------------------------------------------------------------------------

TEST(FrameDecoder, InvalidDepthPixelsAreZeroedAndCounted) {
  RawFrame f = validFrame();
  putF32(&f.depth, 0, std::numeric_limits<float>::quiet_NaN());
  putF32(&f.depth, 1, std::numeric_limits<float>::infinity());
  putF32(&f.depth, 2, -std::numeric_limits<float>::infinity());
  putF32(&f.depth, 3, -1.0f);
  putF32(&f.depth, 4, 0.0f);
  putF32(&f.depth, 5, -0.0f);
  putF32(&f.depth, 6, 0.25f);
  putF32(&f.depth, 47, std::numeric_limits<float>::denorm_min());  // tiny but positive: valid
  DecodeResult r = decodeFrame(f);
  ASSERT_TRUE(r.ok()) << r.detail;
  EXPECT_EQ(r.frame->invalid_depth_pixels, 6);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(r.frame->depth_m[i], 0.0f) << i;
  EXPECT_FALSE(std::signbit(r.frame->depth_m[5]));
  EXPECT_EQ(r.frame->depth_m[6], 0.25f);
  EXPECT_EQ(r.frame->depth_m[7], 1.5f);
  EXPECT_EQ(r.frame->depth_m[47], std::numeric_limits<float>::denorm_min());
}

TEST(FrameDecoder, U16MillimetresBecomeMetres) {
  RawFrame f = validFrame();
  f.depth_format = static_cast<int8_t>(DepthFormat::kU16Millimeters);
  f.depth.assign(48 * 2, 0);
  for (int i = 0; i < 48; ++i) putU16(&f.depth, i, 1500);
  putU16(&f.depth, 1, 0);  // 0 = invalid
  putU16(&f.depth, 2, 1);
  putU16(&f.depth, 3, 65535);
  putU16(&f.depth, 4, 1234);
  DecodeResult r = decodeFrame(f);
  ASSERT_TRUE(r.ok()) << r.detail;
  EXPECT_EQ(r.frame->depth_m[0], 1.5f);
  EXPECT_EQ(r.frame->depth_m[1], 0.0f);
  EXPECT_EQ(r.frame->depth_m[2], 0.001f);
  EXPECT_EQ(r.frame->depth_m[3], 65.535f);
  EXPECT_EQ(r.frame->depth_m[4], 1.234f);
  EXPECT_EQ(r.frame->invalid_depth_pixels, 1);
}

TEST(FrameDecoder, UnknownLabelIdsAreUnlabelledAndCounted) {
  RawFrame f = validFrame();
  putI32(&f.labels, 0, 7);   // not in the table
  putI32(&f.labels, 1, 7);   // not in the table
  putI32(&f.labels, 2, -3);  // not in the table
  putI32(&f.labels, 3, 0);   // unlabelled, not unknown
  putI32(&f.labels, 4, 9);   // segments[1]
  putI32(&f.labels, 5, 7);
  DecodeResult r = decodeFrame(f);
  ASSERT_TRUE(r.ok()) << r.detail;
  const auto& s = r.frame->segment_index;
  EXPECT_EQ(s[0], -1);
  EXPECT_EQ(s[1], -1);
  EXPECT_EQ(s[2], -1);
  EXPECT_EQ(s[3], -1);
  EXPECT_EQ(s[4], 1);
  EXPECT_EQ(s[5], -1);
  EXPECT_EQ(s[6], 0);
  EXPECT_EQ(r.frame->unknown_label_pixels, 4);

  // Id 0 is unlabelled even when a segment claims it.
  RawFrame z = validFrame();
  z.segments.push_back({0, 0, "void", false, 1.0f});
  putI32(&z.labels, 0, 0);
  r = decodeFrame(z);
  ASSERT_TRUE(r.ok()) << r.detail;
  EXPECT_EQ(r.frame->segment_index[0], -1);
  EXPECT_EQ(r.frame->unknown_label_pixels, 0);
}

// A label image of lw x lh where the pixel (lx, ly) shows segment id 1 + lx + ly * lw; the
// frame's table holds all of them in order, so segment index = id - 1.
RawFrame frameWithLabelGrid(int lw, int lh) {
  RawFrame f = validFrame();
  f.label_width = lw;
  f.label_height = lh;
  f.labels.assign(size_t(lw) * lh * 4, 0);
  f.segments.clear();
  for (int i = 0; i < lw * lh; ++i) {
    putI32(&f.labels, i, 1 + i);
    f.segments.push_back({1 + i, 1, "thing", true, 1.0f});
  }
  return f;
}

TEST(FrameDecoder, ResamplesLabelsTwiceAsLarge) {
  RawFrame f = frameWithLabelGrid(16, 12);  // depth is 8x6
  DecodeResult r = decodeFrame(f);
  ASSERT_TRUE(r.ok()) << r.detail;
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 8; ++x) {
      // Depth pixel centre (x + 0.5) lands in label pixel floor(2x + 1) = 2x + 1.
      const int lx = 2 * x + 1, ly = 2 * y + 1;
      EXPECT_EQ(r.frame->segment_index[y * 8 + x], lx + ly * 16) << x << "," << y;
    }
  EXPECT_EQ(r.frame->unknown_label_pixels, 0);
}

TEST(FrameDecoder, ResamplesLabelsHalfAsLarge) {
  RawFrame f = frameWithLabelGrid(4, 3);  // depth is 8x6
  DecodeResult r = decodeFrame(f);
  ASSERT_TRUE(r.ok()) << r.detail;
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 8; ++x)
      EXPECT_EQ(r.frame->segment_index[y * 8 + x], x / 2 + (y / 2) * 4) << x << "," << y;
}

// --- Geometry ----------------------------------------------------------------------------------

// An 8x6 frame whose centre pixel (4, 3) lies on the optical axis, every pixel 2 m deep.
RawFrame centredFrame() {
  RawFrame f = validFrame();
  f.depth_camera.cx = 4;
  f.depth_camera.cy = 3;
  for (int i = 0; i < 48; ++i) putF32(&f.depth, i, 2.0f);
  return f;
}

Eigen::Vector3d backProject(const DecodedFrame& d, int u, int v) {
  const double depth = d.depth_m[v * d.width() + u];
  return d.world_T_camera * pixelToCamera(d.camera, u, v, depth);
}

TEST(FrameDecoder, PointInFrontOfOpenCvCamera) {
  // Camera at (1, 2, 3) looking along world +x; image x right = world -y, image y down = world -z.
  RawFrame f = centredFrame();
  Eigen::Matrix3d r;
  r.col(0) << 0, -1, 0;
  r.col(1) << 0, 0, -1;
  r.col(2) << 1, 0, 0;
  setPose(&f, r, Eigen::Vector3d(1, 2, 3));
  f.camera_axes = static_cast<int8_t>(CameraAxes::kOpenCv);
  DecodeResult res = decodeFrame(f);
  ASSERT_TRUE(res.ok()) << res.detail;
  EXPECT_EQ(backProject(*res.frame, 4, 3), Eigen::Vector3d(3, 2, 3));
  // One pixel up in the image (v smaller) is higher in the world, one pixel right is world -y.
  const Eigen::Vector3d up = backProject(*res.frame, 4, 2), right = backProject(*res.frame, 5, 3);
  EXPECT_EQ(up.x(), 3);
  EXPECT_GT(up.z(), 3);
  EXPECT_LT(right.y(), 2);
}

TEST(FrameDecoder, PointInFrontOfArkitCamera) {
  // The same physical camera in ARKit axes: x right = world -y, y up = world +z, and the camera
  // looks down its -z, so its z axis is world -x.
  RawFrame f = centredFrame();
  Eigen::Matrix3d r;
  r.col(0) << 0, -1, 0;
  r.col(1) << 0, 0, 1;
  r.col(2) << -1, 0, 0;
  setPose(&f, r, Eigen::Vector3d(1, 2, 3));
  f.camera_axes = static_cast<int8_t>(CameraAxes::kArkit);
  DecodeResult res = decodeFrame(f);
  ASSERT_TRUE(res.ok()) << res.detail;
  EXPECT_EQ(backProject(*res.frame, 4, 3), Eigen::Vector3d(3, 2, 3));  // in front: +x
  const Eigen::Vector3d up = backProject(*res.frame, 4, 2), right = backProject(*res.frame, 5, 3);
  EXPECT_EQ(up.x(), 3);
  EXPECT_GT(up.z(), 3);
  EXPECT_LT(right.y(), 2);
  // The decoded pose is in OpenCV axes: the same matrix as the OpenCV frame's.
  Eigen::Matrix3d cv;
  cv.col(0) << 0, -1, 0;
  cv.col(1) << 0, 0, -1;
  cv.col(2) << 1, 0, 0;
  EXPECT_EQ(res.frame->world_T_camera.linear(), cv);
  EXPECT_EQ(res.frame->world_T_camera.translation(), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(res.frame->world_T_camera.matrix().row(3), Eigen::RowVector4d(0, 0, 0, 1));
}

TEST(FrameDecoder, ArkitGeneralRotationLooksAlongMinusZ) {
  RawFrame f = centredFrame();
  const Eigen::Matrix3d r = Eigen::AngleAxisd(1.1, Eigen::Vector3d(-1, 3, 2).normalized()).matrix();
  const Eigen::Vector3d t(0.5, -1, 2);
  setPose(&f, r, t);
  f.camera_axes = static_cast<int8_t>(CameraAxes::kArkit);
  DecodeResult res = decodeFrame(f);
  ASSERT_TRUE(res.ok()) << res.detail;
  const Eigen::Vector3d expected = t + 2.0 * -r.col(2);
  EXPECT_LT((backProject(*res.frame, 4, 3) - expected).norm(), 1e-12);
}

TEST(FrameDecoder, PinholeRoundTrip) {
  const CameraIntrinsics k{256, 192, 211.5, 212.5, 127.25, 95.75};
  const Eigen::Vector3d p = pixelToCamera(k, 10.5, 170.25, 3.0);
  EXPECT_EQ(p.z(), 3.0);
  EXPECT_NEAR(p.x(), (10.5 - 127.25) / 211.5 * 3.0, 1e-15);
  double u = 0, v = 0;
  ASSERT_TRUE(cameraToPixel(k, p, &u, &v));
  EXPECT_NEAR(u, 10.5, 1e-12);
  EXPECT_NEAR(v, 170.25, 1e-12);
  EXPECT_FALSE(cameraToPixel(k, Eigen::Vector3d(0.1, 0.1, -1), &u, &v));
  EXPECT_FALSE(cameraToPixel(k, Eigen::Vector3d(0.1, 0.1, 0), &u, &v));
}

}  // namespace
}  // namespace changemon
