// Scan folder readers against the formats as specified (issue 2, "Scan replay"). The scans are
// written by the tests themselves with OpenCV and hand-written JSON, not with the scan writers,
// so the readers are checked against the spec independently; the writers get round-trip tests.

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "mapping/core/frame_decoder.h"
#include "mapping/io/arkit_scan_reader.h"
#include "mapping/io/arkit_scan_writer.h"
#include "mapping/io/frames_scan_reader.h"
#include "mapping/io/frames_scan_writer.h"
#include "mapping/io/panoptic_labels.h"
#include "mapping/io/raw_frame_access.h"
#include "mapping/io/scan_reader.h"

#include "tests/support/test_util.h"

namespace changemon {
namespace {

namespace fs = std::filesystem;

using test::TempDir;

void writeText(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

void writeImage(const std::string& path, const cv::Mat& image, std::vector<int> params = {}) {
  fs::create_directories(fs::path(path).parent_path());
  ASSERT_TRUE(cv::imwrite(path, image, params)) << path;
}

// Runs `fn`, expects a ScanError whose message names `file`.
void expectScanError(const std::function<void()>& fn, const std::string& file,
                     const std::string& problem = "") {
  try {
    fn();
    ADD_FAILURE() << "no ScanError, expected one naming " << file;
  } catch (const ScanError& e) {
    EXPECT_NE(std::string(e.what()).find(file), std::string::npos)
        << "message '" << e.what() << "' does not name " << file;
    EXPECT_NE(std::string(e.what()).find(problem), std::string::npos)
        << "message '" << e.what() << "' does not say '" << problem << "'";
  }
}

// World position of depth pixel (x, y) after the decoder, the way mapping uses a frame.
Eigen::Vector3d decodedWorldPoint(const RawFrame& raw, int x, int y) {
  DecodeResult r = decodeFrame(raw);
  EXPECT_TRUE(r.ok()) << r.detail;
  if (!r.ok()) return Eigen::Vector3d::Constant(NAN);
  const DecodedFrame& f = *r.frame;
  const double d = f.depth_m[size_t(y) * f.width() + x];
  return f.world_T_camera * pixelToCamera(f.camera, x, y, d);
}

// ---------------------------------------------------------------------------------------------
// ARKit folders. Landscape depth 8x6; landscape RGB 16x12 stored as a 12x16 portrait JPEG.

constexpr int kDw = 8, kDh = 6;
constexpr int kRgbW = 16, kRgbH = 12;  // landscape
// Intrinsics for the landscape RGB resolution; halved for the depth grid.
constexpr double kFx = 20, kFy = 22, kCx = 7, kCy = 5;

double depthAt(int x, int y) { return 1.0 + 0.125 * x + 0.25 * y; }

// The app's view_matrix: world-to-portrait-camera. Built from a chosen portrait camera pose.
Eigen::Matrix4d chosenViewMatrix() {
  Eigen::Isometry3d world_T_portrait = Eigen::Isometry3d::Identity();
  world_T_portrait.linear() = (Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
  world_T_portrait.translation() = Eigen::Vector3d(1.0, 1.5, -2.0);
  return world_T_portrait.inverse().matrix();
}

std::string columnsJson(const Eigen::MatrixXd& m) {
  std::ostringstream s;
  s.precision(17);
  s << "[";
  for (int c = 0; c < m.cols(); ++c) {
    s << (c ? ", [" : "[");
    for (int r = 0; r < m.rows(); ++r) s << (r ? ", " : "") << m(r, c);
    s << "]";
  }
  s << "]";
  return s.str();
}

// Frame JSON as the app writes it (pretty printed, values landscape row-major).
std::string arkitFrameJson(const Eigen::Matrix4d& view, int w = kDw, int h = kDh,
                           int n_values = kDw * kDh, bool with_depth_map = true) {
  Eigen::Matrix3d K;
  K << kFx, 0, kCx, 0, kFy, kCy, 0, 0, 1;
  std::ostringstream s;
  s.precision(9);
  s << "{\n  \"frame_number\" : 0,\n  \"intrinsic\" : " << columnsJson(K)
    << ",\n  \"view_matrix\" : " << columnsJson(view);
  if (with_depth_map) {
    s << ",\n  \"depth_map\" : {\n    \"width\" : " << w << ",\n    \"height\" : " << h
      << ",\n    \"values\" : [\n";
    for (int i = 0; i < n_values; ++i) s << (i ? ",\n      " : "      ") << depthAt(i % w, i / w);
    s << "\n    ]\n  }";
  }
  s << "\n}\n";
  return s.str();
}

cv::Mat portraitRgb() {
  cv::Mat rgb(kRgbW, kRgbH, CV_8UC3);  // rows = landscape width
  for (int y = 0; y < rgb.rows; ++y)
    for (int x = 0; x < rgb.cols; ++x) rgb.at<cv::Vec3b>(y, x) = cv::Vec3b(x * 10, y * 10, 77);
  return rgb;
}

void writeArkitFrame(const std::string& dir, int k, const Eigen::Matrix4d& view) {
  writeImage(dir + "/RGB/rgb_" + std::to_string(k) + ".jpg", portraitRgb(),
             {cv::IMWRITE_JPEG_QUALITY, 0});
  writeText(dir + "/Frame/frame_" + std::to_string(k) + ".json", arkitFrameJson(view));
}

// The chain of the spec, computed literally.
Eigen::Vector3d arkitChain(const Eigen::Matrix4d& view, int x, int y, double d) {
  Eigen::Matrix3d K;  // scaled to the depth resolution
  K << kFx * kDw / kRgbW, 0, kCx * kDw / kRgbW, 0, kFy * kDh / kRgbH, kCy * kDh / kRgbH, 0, 0, 1;
  const Eigen::Vector3d p = d * (K.inverse() * Eigen::Vector3d(x, y, 1));
  Eigen::Matrix4d flip = Eigen::Vector4d(1, -1, -1, 1).asDiagonal();
  Eigen::Matrix4d rz90 = Eigen::Matrix4d::Identity();
  rz90.topLeftCorner<3, 3>() << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  const Eigen::Vector4d w = view.inverse() * flip * rz90 * p.homogeneous();
  return w.head<3>() / w(3);
}

TEST(ArkitScanReader, KnownPixelLandsAtTheSpecifiedWorldPositionInFrontOfTheCamera) {
  TempDir dir;
  const Eigen::Matrix4d view = chosenViewMatrix();
  writeArkitFrame(dir.path(), 0, view);
  writeArkitFrame(dir.path(), 2, view);  // a gap: frame 1 is missing
  ScanOptions options;
  options.fps = 10;
  options.start_utime = 5'000'000;
  auto reader = openFolderScan(dir.path(), "arkit", options);
  ASSERT_EQ(reader->size(), 2u);
  EXPECT_EQ(reader->formatName(), "arkit");

  const RawFrame raw = reader->read(1);
  EXPECT_EQ(raw.seq, 2);
  EXPECT_EQ(raw.utime, 5'000'000 + 200'000);
  EXPECT_EQ(raw.rig_id, "replay");
  EXPECT_EQ(raw.session_id, fs::path(dir.path()).filename().string());
  EXPECT_EQ(raw.depth_camera.width, kDw);
  EXPECT_EQ(raw.depth_camera.height, kDh);
  EXPECT_DOUBLE_EQ(raw.depth_camera.fx, kFx / 2);
  EXPECT_DOUBLE_EQ(raw.depth_camera.cy, kCy / 2);
  EXPECT_EQ(raw.depth_format, static_cast<int8_t>(DepthFormat::kF32Meters));
  EXPECT_EQ(raw.color_format, "jpeg");
  EXPECT_TRUE(raw.confidence.empty());

  const Eigen::Matrix4d world_T_portrait = view.inverse();
  const Eigen::Vector3d centre = world_T_portrait.block<3, 1>(0, 3);
  const Eigen::Vector3d forward = -world_T_portrait.block<3, 1>(0, 2);  // ARKit looks down -z
  for (auto [x, y] : {std::pair{5, 2}, {0, 0}, {7, 5}, {3, 4}}) {
    const double d = depthAt(x, y);
    const Eigen::Vector3d expected = arkitChain(view, x, y, d);
    const Eigen::Vector3d got = decodedWorldPoint(raw, x, y);
    EXPECT_LT((got - expected).norm(), 1e-5)
        << "pixel " << x << "," << y << " got " << got.transpose() << " expected "
        << expected.transpose();
    // In front of the camera, at the depth along its viewing direction.
    EXPECT_NEAR((got - centre).dot(forward), d, 1e-5);
  }
  // The landscape image's right (+x) is the portrait image's down (-y up axis of ARKit): the
  // sensor is rotated 90 degrees clockwise into portrait.
  const Eigen::Vector3d step = decodedWorldPoint(raw, 4, 3) - decodedWorldPoint(raw, 3, 3);
  EXPECT_LT(step.dot(world_T_portrait.block<3, 1>(0, 1)), 0);
}

TEST(ArkitScanReader, ConfidenceJpegIsRoundedClampedAndRotatedToLandscape) {
  TempDir dir;
  writeArkitFrame(dir.path(), 0, chosenViewMatrix());
  // One 8x8 JPEG block per depth pixel (the map is 8x the depth grid), so every block is
  // constant and survives JPEG exactly; the reader must resize it nearest to the depth grid.
  // Levels above 2 (JPEG noise) clamp to 2. The pattern is not symmetric.
  auto level = [](int x, int y) { return (x + 2 * y) % 5 == 4 ? 9 : (x * 3 + y) % 4; };
  cv::Mat portrait(kDw * 8, kDh * 8, CV_8UC1);  // rows = landscape width
  for (int y = 0; y < kDh; ++y)
    for (int x = 0; x < kDw; ++x)  // landscape (x, y) -> portrait (H - 1 - y, x)
      portrait(cv::Rect((kDh - 1 - y) * 8, x * 8, 8, 8)).setTo(level(x, y));
  writeImage(dir.path() + "/Confidence/confidence_0.jpg", portrait,
             {cv::IMWRITE_JPEG_QUALITY, 100});
  auto reader = openFolderScan(dir.path(), "arkit", {});
  const RawFrame raw = reader->read(0);
  ASSERT_EQ(raw.confidence.size(), size_t(kDw * kDh));
  for (int y = 0; y < kDh; ++y)
    for (int x = 0; x < kDw; ++x)
      EXPECT_EQ(int(raw.confidence[y * kDw + x]), std::min(level(x, y), 2)) << x << "," << y;
}

TEST(ArkitScanReader, ConfidenceWithoutAnyHighPixelIsTreatedAsAbsentAndSaidOnce) {
  TempDir dir;
  for (int k = 0; k < 2; ++k) {
    writeArkitFrame(dir.path(), k, chosenViewMatrix());
    // What quality 0 does to a 0/1/2 map: a near-constant map of 0s and 1s.
    cv::Mat flat(kDw, kDh, CV_8UC1, cv::Scalar(1));
    flat(cv::Rect(0, 0, 2, 2)).setTo(0);
    writeImage(dir.path() + "/Confidence/confidence_" + std::to_string(k) + ".jpg", flat,
               {cv::IMWRITE_JPEG_QUALITY, 0});
  }
  std::vector<std::string> warnings;
  ScanOptions options;
  options.on_warning = [&](const std::string& w) { warnings.push_back(w); };
  auto reader = openFolderScan(dir.path(), "arkit", options);
  EXPECT_TRUE(reader->read(0).confidence.empty());
  EXPECT_TRUE(reader->read(1).confidence.empty());
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("confidence_0.jpg"), std::string::npos) << warnings[0];
}

// Panoptic PNG id of landscape pixel (x, y): not symmetric, uses all three channels.
int32_t labelId(int x, int y) { return 1 + x + 300 * y + (x == 7 && y == 0 ? 70000 : 0); }

cv::Mat panopticPng(const std::function<int32_t(int, int)>& id_at_landscape, int w, int h,
                    bool portrait) {
  cv::Mat bgr(portrait ? w : h, portrait ? h : w, CV_8UC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int32_t id = id_at_landscape(x, y);
      const int px = portrait ? h - 1 - y : x, py = portrait ? x : y;
      bgr.at<cv::Vec3b>(py, px) = cv::Vec3b(id >> 16, (id >> 8) & 255, id & 255);  // B, G, R
    }
  return bgr;
}

const char* kSegmentsJson = R"({"segments_info": [
  {"id": 1, "category_id": 56, "category": "chair", "isthing": 1, "score": 0.75},
  {"id": 302, "category_id": 73, "isthing": true},
  {"id": 70008, "category_id": 200, "category": "wall", "isthing": 0}
]})";

TEST(ArkitScanReader, PanopticLabelsAreRotatedBackToLandscapeWithTheirSegments) {
  TempDir dir;
  writeArkitFrame(dir.path(), 0, chosenViewMatrix());
  writeImage(dir.path() + "/Panoptic/panoptic_0.png", panopticPng(labelId, kDw, kDh, true));
  writeText(dir.path() + "/Panoptic/panoptic_0.json", kSegmentsJson);
  const RawFrame raw = openFolderScan(dir.path(), "arkit", {})->read(0);
  ASSERT_EQ(raw.label_width, kDw);
  ASSERT_EQ(raw.label_height, kDh);
  const cv::Mat ids = labelImage(raw);
  for (int y = 0; y < kDh; ++y)
    for (int x = 0; x < kDw; ++x) EXPECT_EQ(ids.at<int32_t>(y, x), labelId(x, y)) << x << "," << y;
  ASSERT_EQ(raw.segments.size(), 3u);
  EXPECT_EQ(raw.segments[0].category, "chair");
  EXPECT_TRUE(raw.segments[0].is_thing);
  EXPECT_FLOAT_EQ(raw.segments[0].score, 0.75f);
  EXPECT_EQ(raw.segments[1].id, 302);
  EXPECT_EQ(raw.segments[1].category, "");
  EXPECT_TRUE(raw.segments[1].is_thing);
  EXPECT_FLOAT_EQ(raw.segments[1].score, 1.0f);  // optional: 1 when unknown
  EXPECT_EQ(raw.segments[2].category_id, 200);
  EXPECT_FALSE(raw.segments[2].is_thing);
  // The decoder finds the segment of a pixel through the rotated labels.
  DecodeResult r = decodeFrame(raw);
  ASSERT_TRUE(r.ok()) << r.detail;
  EXPECT_EQ(r.frame->segment_index[0], 0);            // (0,0) id 1: chair
  EXPECT_EQ(r.frame->segment_index[1 * kDw + 1], 1);  // (1,1) id 302
  EXPECT_EQ(r.frame->segment_index[7], 2);            // (7,0) id 70008: wall
}

TEST(ArkitScanReader, BrokenInputsGiveScanErrorsNamingTheFile) {
  TempDir dir;
  const std::string d = dir.path();
  const Eigen::Matrix4d view = chosenViewMatrix();
  for (int k = 0; k < 7; ++k)
    writeImage(d + "/RGB/rgb_" + std::to_string(k) + ".jpg", portraitRgb());
  // 0: no JSON at all.
  writeText(d + "/Frame/frame_1.json", arkitFrameJson(view, kDw, kDh, kDw * kDh, false));
  writeText(d + "/Frame/frame_2.json", arkitFrameJson(view, kDw, kDh, kDw * kDh - 1));
  writeText(d + "/Frame/frame_3.json", "{\"intrinsic\": [[1, 0, 0], [0, 1");  // truncated
  writeText(d + "/Frame/frame_4.json", arkitFrameJson(view));
  writeText(d + "/Panoptic/panoptic_4.png", "this is not a png");
  writeText(d + "/Panoptic/panoptic_4.json", kSegmentsJson);
  writeText(d + "/Frame/frame_5.json", arkitFrameJson(view));
  writeImage(d + "/Panoptic/panoptic_5.png", panopticPng(labelId, kDw, kDh, true));  // no JSON
  writeText(d + "/Frame/frame_6.json", arkitFrameJson(view));
  writeText(d + "/RGB/rgb_6.jpg", "garbage");
  writeText(d + "/Frame/frame_7.json", arkitFrameJson(view));  // no RGB
  // A non-number in the values: not the plain form, so yaml-cpp's general path reports it.
  writeImage(d + "/RGB/rgb_8.jpg", portraitRgb());
  std::string with_null = arkitFrameJson(view);
  with_null.replace(with_null.find("1.125"), 5, "null");
  writeText(d + "/Frame/frame_8.json", with_null);
  // A broken number inside the plain form: the fast path reports it.
  writeImage(d + "/RGB/rgb_9.jpg", portraitRgb());
  std::string bad_number = arkitFrameJson(view);
  bad_number.replace(bad_number.find("1.125"), 5, "1.1.2");
  writeText(d + "/Frame/frame_9.json", bad_number);
  auto reader = openFolderScan(d, "arkit", {});
  ASSERT_EQ(reader->size(), 10u);
  expectScanError([&] { reader->read(0); }, "Frame/frame_0.json", "missing");
  expectScanError([&] { reader->read(1); }, "Frame/frame_1.json", "depth_map");
  expectScanError([&] { reader->read(2); }, "Frame/frame_2.json", "47 values");
  expectScanError([&] { reader->read(3); }, "Frame/frame_3.json", "JSON");
  expectScanError([&] { reader->read(4); }, "Panoptic/panoptic_4.png", "not a readable image");
  expectScanError([&] { reader->read(5); }, "Panoptic/panoptic_5.json", "missing");
  expectScanError([&] { reader->read(6); }, "RGB/rgb_6.jpg", "image");
  expectScanError([&] { reader->read(7); }, "RGB/rgb_7.jpg", "missing");
  expectScanError([&] { reader->read(8); }, "Frame/frame_8.json", "[1] is not a number");
  expectScanError([&] { reader->read(9); }, "Frame/frame_9.json", "\"depth_map.values\"");
  expectScanError([&] { openFolderScan(d + "/nope", "arkit", {}); }, d + "/nope");
  expectScanError([&] { openFolderScan(d, "kinect", {}); }, d, "kinect");
}

// ---------------------------------------------------------------------------------------------
// Frames folders (7-Scenes / 3DMatch). Depth 8x6, intrinsics for that grid.

Eigen::Matrix4d chosenCameraToWorld() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(-0.5, 2.0, 0.25);
  return T.matrix();
}

std::string matrixText(const Eigen::MatrixXd& m) {
  std::ostringstream s;
  s.precision(17);
  for (int r = 0; r < m.rows(); ++r) {
    for (int c = 0; c < m.cols(); ++c) s << m(r, c) << (c + 1 < m.cols() ? "\t" : "\n");
  }
  return s.str();
}

uint16_t depthRaw(int x, int y) { return static_cast<uint16_t>(800 + 100 * x + 37 * y); }

void writeFramesFrame(const std::string& dir, int k) {
  char stem[32];
  std::snprintf(stem, sizeof stem, "/frame-%06d", k);
  cv::Mat depth(kDh, kDw, CV_16UC1);
  for (int y = 0; y < kDh; ++y)
    for (int x = 0; x < kDw; ++x) depth.at<uint16_t>(y, x) = depthRaw(x, y);
  depth.at<uint16_t>(0, 1) = 0;      // invalid
  depth.at<uint16_t>(0, 2) = 65535;  // 7-Scenes' invalid
  writeImage(dir + stem + ".depth.png", depth);
  writeText(dir + stem + ".pose.txt", matrixText(chosenCameraToWorld()));
}

void writeFramesIntrinsics(const std::string& dir) {
  writeText(dir + "/camera-intrinsics.txt", "10 0 3.5\n0 11 2.5\n0 0 1\n");
}

TEST(FramesScanReader, KnownPixelLandsAtTheRightWorldPositionInFrontOfTheCamera) {
  for (double scale : {1000.0, 5000.0}) {
    TempDir dir;
    writeFramesIntrinsics(dir.path());
    writeFramesFrame(dir.path(), 3);
    writeFramesFrame(dir.path(), 10);
    ScanOptions options;
    options.depth_scale = scale;
    options.session_id = "s1";
    options.rig_id = "rigA";
    auto reader = openFolderScan(dir.path(), "frames", options);
    ASSERT_EQ(reader->size(), 2u);
    const RawFrame raw = reader->read(1);
    EXPECT_EQ(raw.seq, 10);
    EXPECT_EQ(raw.utime, std::llround(10 * 1e6 / 30));
    EXPECT_EQ(raw.session_id, "s1");
    EXPECT_EQ(raw.rig_id, "rigA");
    EXPECT_EQ(raw.depth_format, static_cast<int8_t>(scale == 1000 ? DepthFormat::kU16Millimeters
                                                                  : DepthFormat::kF32Meters));
    EXPECT_EQ(raw.camera_axes, static_cast<int8_t>(CameraAxes::kOpenCv));
    const Eigen::Matrix4d T = chosenCameraToWorld();
    for (auto [x, y] : {std::pair{5, 2}, {0, 0}, {7, 5}}) {
      const double d = depthRaw(x, y) / scale;
      const Eigen::Vector3d p((x - 3.5) / 10 * d, (y - 2.5) / 11 * d, d);
      const Eigen::Vector3d expected = (T * p.homogeneous()).head<3>();
      const Eigen::Vector3d got = decodedWorldPoint(raw, x, y);
      EXPECT_LT((got - expected).norm(), 1e-6) << scale << " " << x << "," << y;
      EXPECT_NEAR((got - T.block<3, 1>(0, 3)).dot(T.block<3, 1>(0, 2)), d, 1e-6);
    }
    DecodeResult r = decodeFrame(raw);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r.frame->depth_m[1], 0.0f);  // 0 = invalid
    EXPECT_EQ(r.frame->depth_m[2], 0.0f);  // 65535 = invalid
  }
}

TEST(FramesScanReader, OptionalColorConfidenceAndPanopticAreRead) {
  TempDir dir;
  writeFramesIntrinsics(dir.path());
  writeFramesFrame(dir.path(), 0);
  cv::Mat color(kDh, kDw, CV_8UC3, cv::Scalar(1, 2, 3));
  writeImage(dir.path() + "/frame-000000.color.png", color);
  cv::Mat conf(kDh, kDw, CV_8UC1);
  for (int i = 0; i < kDw * kDh; ++i) conf.data[i] = i % 3;
  writeImage(dir.path() + "/frame-000000.confidence.png", conf);
  // Labels at twice the depth resolution, same orientation.
  auto id = [](int x, int y) { return labelId(x / 2, y / 2); };
  writeImage(dir.path() + "/frame-000000.panoptic.png", panopticPng(id, 2 * kDw, 2 * kDh, false));
  writeText(dir.path() + "/frame-000000.panoptic.json", kSegmentsJson);
  const RawFrame raw = openFolderScan(dir.path(), "frames", {})->read(0);
  EXPECT_EQ(raw.color_format, "png");
  EXPECT_FALSE(raw.color.empty());
  ASSERT_EQ(raw.confidence.size(), size_t(kDw * kDh));
  for (int i = 0; i < kDw * kDh; ++i) EXPECT_EQ(raw.confidence[i], i % 3);
  ASSERT_EQ(raw.label_width, 2 * kDw);
  const cv::Mat ids = labelImage(raw);
  EXPECT_EQ(ids.at<int32_t>(1, 15), labelId(7, 0));
  EXPECT_EQ(ids.at<int32_t>(11, 0), labelId(0, 5));
  EXPECT_EQ(raw.segments.size(), 3u);
}

TEST(FramesScanReader, BrokenInputsGiveScanErrorsNamingTheFile) {
  TempDir dir;
  const std::string d = dir.path();
  writeText(d + "/camera-intrinsics.txt", "10 0 3.5\n0 eleven 2.5\n0 0 1\n");
  writeFramesFrame(d, 0);
  expectScanError([&] { openFolderScan(d, "frames", {}); }, "camera-intrinsics.txt", "line 2");
  writeText(d + "/camera-intrinsics.txt", "10 0 3.5\n0 11 2.5\n");
  expectScanError([&] { openFolderScan(d, "frames", {}); }, "camera-intrinsics.txt", "6 numbers");
  fs::remove(d + "/camera-intrinsics.txt");
  expectScanError([&] { openFolderScan(d, "frames", {}); }, "camera-intrinsics.txt", "missing");
  writeFramesIntrinsics(d);

  writeFramesFrame(d, 1);
  writeText(d + "/frame-000001.pose.txt", "1 0 0 0\n0 1 0 0\n0 0 1 x0.5\n0 0 0 1\n");
  writeFramesFrame(d, 2);
  writeText(d + "/frame-000002.depth.png", "not a png at all");
  writeFramesFrame(d, 3);
  fs::remove(d + "/frame-000003.pose.txt");
  writeFramesFrame(d, 4);
  writeImage(d + "/frame-000004.depth.png", cv::Mat(kDh, kDw, CV_8UC1, cv::Scalar(7)));
  writeFramesFrame(d, 5);
  writeImage(d + "/frame-000005.confidence.png", cv::Mat(kDh, kDw, CV_8UC1, cv::Scalar(255)));
  writeFramesFrame(d, 6);
  writeImage(d + "/frame-000006.panoptic.png", panopticPng(labelId, kDw, kDh, false));
  writeText(d + "/frame-000006.panoptic.json", "{\"segments_info\": [{\"category_id\": 3}]}");
  auto reader = openFolderScan(d, "frames", {});
  ASSERT_EQ(reader->size(), 7u);
  EXPECT_NO_THROW(reader->read(0));
  expectScanError([&] { reader->read(1); }, "frame-000001.pose.txt", "'x0.5' is not a number");
  expectScanError([&] { reader->read(2); }, "frame-000002.depth.png", "not a readable image");
  expectScanError([&] { reader->read(3); }, "frame-000003.pose.txt", "missing");
  expectScanError([&] { reader->read(4); }, "frame-000004.depth.png", "16-bit");
  expectScanError([&] { reader->read(5); }, "frame-000005.confidence.png", "value 255");
  expectScanError([&] { reader->read(6); }, "frame-000006.panoptic.json", "missing \"id\"");
}

// ---------------------------------------------------------------------------------------------
// Writers: write -> read gives the frame back.

RawFrame syntheticFrame(bool millimetres) {
  RawFrame f;
  f.depth_camera = {kDw, kDh, 9.5, 10.25, 3.75, 2.5};
  Eigen::Matrix4d pose = chosenCameraToWorld();
  setWorldTCamera(pose, CameraAxes::kOpenCv, &f);
  const size_t n = kDw * kDh;
  if (millimetres) {
    f.depth_format = static_cast<int8_t>(DepthFormat::kU16Millimeters);
    f.depth.resize(2 * n);
    for (size_t i = 0; i < n; ++i) {
      const uint16_t mm = static_cast<uint16_t>(i == 3 ? 0 : 700 + 13 * i);
      f.depth[2 * i] = mm & 0xff;
      f.depth[2 * i + 1] = mm >> 8;
    }
  } else {
    f.depth_format = static_cast<int8_t>(DepthFormat::kF32Meters);
    f.depth.resize(4 * n);
    for (size_t i = 0; i < n; ++i) {
      const float m = 0.7f + 0.0131f * i;
      std::memcpy(&f.depth[4 * i], &m, 4);
    }
  }
  f.confidence.resize(n);
  for (size_t i = 0; i < n; ++i) f.confidence[i] = (i * 7 + i / 5) % 3;
  cv::Mat ids(2 * kDh, 2 * kDw, CV_32SC1);
  for (int y = 0; y < ids.rows; ++y)
    for (int x = 0; x < ids.cols; ++x) ids.at<int32_t>(y, x) = labelId(x / 2, y / 2);
  setLabelImage(ids, &f);
  f.segments = {{1, 56, "chair", true, 0.5f}, {70008, 200, "wall", false, 1.0f}};
  return f;
}

void expectSameContent(const RawFrame& a, const RawFrame& b) {
  EXPECT_EQ(a.depth_camera.width, b.depth_camera.width);
  EXPECT_EQ(a.depth_camera.height, b.depth_camera.height);
  EXPECT_NEAR(a.depth_camera.fx, b.depth_camera.fx, 1e-9);
  EXPECT_NEAR(a.depth_camera.fy, b.depth_camera.fy, 1e-9);
  EXPECT_NEAR(a.depth_camera.cx, b.depth_camera.cx, 1e-9);
  EXPECT_NEAR(a.depth_camera.cy, b.depth_camera.cy, 1e-9);
  EXPECT_LT((worldTCameraOpenCv(a) - worldTCameraOpenCv(b)).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(depthMeters(a), depthMeters(b));
  EXPECT_EQ(a.confidence, b.confidence);
  EXPECT_EQ(a.label_width, b.label_width);
  EXPECT_EQ(a.label_height, b.label_height);
  EXPECT_EQ(a.labels, b.labels);
  ASSERT_EQ(a.segments.size(), b.segments.size());
  for (size_t i = 0; i < a.segments.size(); ++i) {
    EXPECT_EQ(a.segments[i].id, b.segments[i].id);
    EXPECT_EQ(a.segments[i].category_id, b.segments[i].category_id);
    EXPECT_EQ(a.segments[i].category, b.segments[i].category);
    EXPECT_EQ(a.segments[i].is_thing, b.segments[i].is_thing);
    EXPECT_EQ(a.segments[i].score, b.segments[i].score);
  }
  EXPECT_EQ(a.color_format, b.color_format);
  EXPECT_EQ(a.color, b.color);
}

TEST(ArkitScanWriter, WriteThenReadRoundTrips) {
  TempDir dir;
  RawFrame f = syntheticFrame(false);
  std::vector<uint8_t> jpg;
  cv::Mat portrait(kRgbW, kRgbH, CV_8UC3, cv::Scalar(10, 200, 30));
  cv::imencode(".jpg", portrait, jpg);
  f.color = jpg;
  f.color_format = "jpeg";
  ArkitScanWriter writer(dir.path());
  writer.write(0, f);
  RawFrame g = syntheticFrame(true);  // millimetres in, float metres out
  g.confidence.clear();
  writer.write(4, g);
  auto reader = openFolderScan(dir.path(), "arkit", {});
  ASSERT_EQ(reader->size(), 2u);
  const RawFrame back = reader->read(0);
  EXPECT_EQ(back.camera_axes, static_cast<int8_t>(CameraAxes::kArkit));
  expectSameContent(f, back);
  // The world position of every pixel is preserved through the view_matrix convention.
  for (auto [x, y] : {std::pair{0, 0}, {6, 4}})
    EXPECT_LT((decodedWorldPoint(f, x, y) - decodedWorldPoint(back, x, y)).norm(), 1e-9);
  const RawFrame back4 = reader->read(1);
  EXPECT_EQ(back4.seq, 4);
  EXPECT_EQ(back4.depth_format, static_cast<int8_t>(DepthFormat::kF32Meters));
  EXPECT_TRUE(back4.confidence.empty());
  const auto mm = depthMeters(g), m = depthMeters(back4);
  for (size_t i = 0; i < mm.size(); ++i) EXPECT_FLOAT_EQ(mm[i], m[i]);
}

TEST(ArkitScanWriter, ViewMatrixIsWhatTheAppWouldHaveWritten) {
  // A frame whose pose came from a known view_matrix gets that view_matrix back.
  TempDir dir;
  writeArkitFrame(dir.path(), 0, chosenViewMatrix());
  const RawFrame raw = openFolderScan(dir.path(), "arkit", {})->read(0);
  TempDir out;
  ArkitScanWriter(out.path(), {kRgbW, kRgbH}).write(0, raw);
  const Eigen::Matrix4d cv_pose = worldTCameraOpenCv(raw);
  Eigen::Matrix4d arkit_pose = cv_pose * Eigen::Vector4d(1, -1, -1, 1).asDiagonal().toDenseMatrix();
  EXPECT_LT((arkitViewMatrixFromWorldTCamera(arkit_pose) - chosenViewMatrix()).norm(), 1e-9);
  const RawFrame again = openFolderScan(out.path(), "arkit", {})->read(0);
  expectSameContent(raw, again);
}

TEST(FramesScanWriter, WriteThenReadRoundTrips) {
  TempDir dir;
  RawFrame f = syntheticFrame(true);
  std::vector<uint8_t> png;
  cv::imencode(".png", cv::Mat(kDh, kDw, CV_8UC3, cv::Scalar(5, 6, 7)), png);
  f.color = png;
  f.color_format = "png";
  FramesScanWriter writer(dir.path());
  writer.write(0, f);
  RawFrame g = syntheticFrame(false);  // float metres at 1 mm steps come back as millimetres
  writer.write(1, g);
  RawFrame other = f;
  other.depth_camera.fx += 1;
  expectScanError([&] { writer.write(2, other); }, "camera-intrinsics.txt", "intrinsics");

  auto reader = openFolderScan(dir.path(), "frames", {});
  ASSERT_EQ(reader->size(), 2u);
  const RawFrame back = reader->read(0);
  expectSameContent(f, back);
  EXPECT_EQ(back.depth, f.depth);  // byte for byte
  const RawFrame back1 = reader->read(1);
  const auto a = depthMeters(g), b = depthMeters(back1);
  for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], 0.5e-3 + 1e-6);
  EXPECT_EQ(back1.labels, g.labels);
  EXPECT_EQ(back1.confidence, g.confidence);
}

TEST(PanopticLabels, WriterRejectsIdsBeyond24Bits) {
  TempDir dir;
  cv::Mat ids(2, 2, CV_32SC1, cv::Scalar(1 << 24));
  expectScanError([&] { writePanopticPng(dir.path() + "/p.png", ids); }, "p.png", "24-bit");
}

}  // namespace
}  // namespace changemon
