#include "mapping/io/frames_scan_writer.h"

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "mapping/io/image_files.h"
#include "mapping/io/panoptic_labels.h"
#include "mapping/io/raw_frame_access.h"
#include "mapping/io/scan_reader.h"

namespace changemon {

namespace fs = std::filesystem;

FramesScanWriter::FramesScanWriter(const std::string& dir, FramesWriterOptions options)
    : dir_(dir), options_(options) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw ScanError(dir, "cannot create: " + ec.message());
  if (!(options_.depth_scale > 0) || !std::isfinite(options_.depth_scale))
    throw ScanError(dir, "depth_scale must be a positive number");
}

namespace {

std::string formatMatrix(const double* m, int rows, int cols) {
  std::string s;
  char buf[40];
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      std::snprintf(buf, sizeof buf, "%.17g", m[r * cols + c]);
      s += buf;
      s += c + 1 < cols ? " " : "\n";
    }
  }
  return s;
}

bool sameCamera(const CameraIntrinsics& a, const CameraIntrinsics& b) {
  auto close = [](double x, double y) {
    return std::abs(x - y) <= 1e-9 * std::max(1.0, std::abs(x));
  };
  return a.width == b.width && a.height == b.height && close(a.fx, b.fx) && close(a.fy, b.fy) &&
         close(a.cx, b.cx) && close(a.cy, b.cy);
}

}  // namespace

void FramesScanWriter::write(int64_t k, const RawFrame& frame) {
  char stem[64];
  std::snprintf(stem, sizeof stem, "%s/frame-%06lld", dir_.c_str(), static_cast<long long>(k));
  const std::string base = stem;
  const std::string depth_path = base + ".depth.png";
  const int w = frame.depth_camera.width, h = frame.depth_camera.height;

  std::vector<float> depth;
  try {
    depth = depthMeters(frame);
  } catch (const std::invalid_argument& e) {
    throw ScanError(depth_path, std::string("cannot write frame: ") + e.what());
  }

  const std::string intrinsics_path = dir_ + "/camera-intrinsics.txt";
  if (!camera_) {
    const CameraIntrinsics& c = frame.depth_camera;
    const double K[9] = {c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1};
    writeScanTextFile(intrinsics_path, formatMatrix(K, 3, 3));
    camera_ = c;
  } else if (!sameCamera(*camera_, frame.depth_camera)) {
    throw ScanError(intrinsics_path,
                    "frame " + std::to_string(k) +
                        " has other intrinsics or size than the first frame; the frames format "
                        "has one camera for all frames");
  }

  cv::Mat png(h, w, CV_16UC1);
  const bool raw_mm = frame.depth_format == static_cast<int8_t>(DepthFormat::kU16Millimeters) &&
                      options_.depth_scale == 1000;
  for (int y = 0; y < h; ++y) {
    uint16_t* row = png.ptr<uint16_t>(y);
    for (int x = 0; x < w; ++x) {
      const size_t i = size_t(y) * w + x;
      if (raw_mm) {  // byte for byte, so that a millimetre frame round-trips exactly
        row[x] = static_cast<uint16_t>(frame.depth[2 * i] | (frame.depth[2 * i + 1] << 8));
        continue;
      }
      const double v = std::round(double(depth[i]) * options_.depth_scale);
      row[x] = std::isfinite(v) && v > 0 && v < 65535 ? static_cast<uint16_t>(v) : 0;
    }
  }
  writeScanFile(depth_path, encodeImage(png, ".png", depth_path));

  const Eigen::Matrix4d pose = worldTCameraOpenCv(frame);
  double rows[16];
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) rows[4 * r + c] = pose(r, c);
  writeScanTextFile(base + ".pose.txt", formatMatrix(rows, 4, 4));

  if (!frame.color.empty()) {
    const std::string ext = frame.color_format == "png" ? ".color.png" : ".color.jpg";
    if (frame.color_format != "png" && frame.color_format != "jpeg")
      throw ScanError(base + ext, "unknown color_format '" + frame.color_format + "'");
    writeScanFile(base + ext, frame.color);
  }

  if (!frame.confidence.empty()) {
    const std::string path = base + ".confidence.png";
    if (frame.confidence.size() != size_t(w) * size_t(h))
      throw ScanError(path, "frame confidence has " + std::to_string(frame.confidence.size()) +
                                " bytes, not one per depth pixel");
    cv::Mat conf(h, w, CV_8UC1, const_cast<uint8_t*>(frame.confidence.data()));
    writeScanFile(path, encodeImage(conf, ".png", path));
  }

  cv::Mat labels;
  try {
    labels = labelImage(frame);
  } catch (const std::invalid_argument& e) {
    throw ScanError(base + ".panoptic.png", e.what());
  }
  if (!labels.empty()) {
    writePanopticPng(base + ".panoptic.png", labels);
    writePanopticSegments(base + ".panoptic.json", frame.segments);
  }
}

}  // namespace changemon
