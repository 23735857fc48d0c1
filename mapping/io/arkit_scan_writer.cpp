#include "mapping/io/arkit_scan_writer.h"

#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <stdexcept>

#include "mapping/io/arkit_scan_reader.h"
#include "mapping/io/image_files.h"
#include "mapping/io/json_writer.h"
#include "mapping/io/panoptic_labels.h"
#include "mapping/io/raw_frame_access.h"
#include "mapping/io/scan_reader.h"

namespace changemon {

namespace fs = std::filesystem;

ArkitScanWriter::ArkitScanWriter(const std::string& dir, ArkitWriterOptions options)
    : dir_(dir), options_(options) {
  for (const char* sub : {"RGB", "Confidence", "Frame", "Panoptic"}) {
    std::error_code ec;
    fs::create_directories(fs::path(dir) / sub, ec);
    if (ec) throw ScanError((fs::path(dir) / sub).string(), "cannot create: " + ec.message());
  }
}

namespace {

// Matrices are written as the app's simd Codable does: an array of columns.
template <class Matrix>
void writeColumns(JsonWriter& w, const Matrix& m) {
  w.beginArray();
  for (int c = 0; c < m.cols(); ++c) {
    w.beginArray();
    for (int r = 0; r < m.rows(); ++r) w.value(m(r, c));
    w.endArray();
  }
  w.endArray();
}

}  // namespace

void ArkitScanWriter::write(int64_t k, const RawFrame& frame) const {
  const std::string n = std::to_string(k);
  const bool png_color = !frame.color.empty() && frame.color_format == "png";
  const std::string rgb_path = dir_ + "/RGB/rgb_" + n + (png_color ? ".png" : ".jpg");
  const std::string json_path = dir_ + "/Frame/frame_" + n + ".json";
  const std::string conf_path =
      dir_ + "/Confidence/confidence_" + n + (options_.confidence_as_jpeg ? ".jpg" : ".png");
  const std::string pano_png = dir_ + "/Panoptic/panoptic_" + n + ".png";
  const std::string pano_json = dir_ + "/Panoptic/panoptic_" + n + ".json";

  const int dw = frame.depth_camera.width, dh = frame.depth_camera.height;
  std::vector<float> depth;
  try {
    depth = depthMeters(frame);
  } catch (const std::invalid_argument& e) {
    throw ScanError(json_path, std::string("cannot write frame: ") + e.what());
  }

  // RGB: the portrait JPEG, and from it (or the options) the landscape RGB resolution.
  std::vector<uint8_t> rgb_bytes;
  int rgb_w = options_.rgb_width, rgb_h = options_.rgb_height;
  if (!frame.color.empty()) {
    cv::Mat color = decodeImage(frame.color, cv::IMREAD_COLOR | cv::IMREAD_IGNORE_ORIENTATION,
                                rgb_path + " (frame colour)");
    if (rgb_w <= 0 || rgb_h <= 0) {
      rgb_w = color.rows;  // portrait rows = landscape width
      rgb_h = color.cols;
    } else if (color.rows != rgb_w || color.cols != rgb_h) {
      throw ScanError(rgb_path, "frame colour is " + std::to_string(color.cols) + "x" +
                                    std::to_string(color.rows) + ", not the portrait of the " +
                                    std::to_string(rgb_w) + "x" + std::to_string(rgb_h) +
                                    " RGB resolution");
    }
    if (frame.color_format != "jpeg" && frame.color_format != "png")
      throw ScanError(rgb_path, "unknown color_format '" + frame.color_format + "'");
    rgb_bytes = frame.color;
  } else {
    if (rgb_w <= 0 || rgb_h <= 0) {
      rgb_w = dw;
      rgb_h = dh;
    }
    cv::Mat grey(rgb_w, rgb_h, CV_8UC3, cv::Scalar(128, 128, 128));  // portrait: rows = width
    rgb_bytes = encodeImage(grey, ".jpg", rgb_path, {cv::IMWRITE_JPEG_QUALITY, 50});
  }
  writeScanFile(rgb_path, rgb_bytes);

  // Intrinsics for the landscape RGB resolution (the reader scales them back to the depth grid).
  const double sx = double(rgb_w) / dw, sy = double(rgb_h) / dh;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  K(0, 0) = frame.depth_camera.fx * sx;
  K(1, 1) = frame.depth_camera.fy * sy;
  K(0, 2) = frame.depth_camera.cx * sx;
  K(1, 2) = frame.depth_camera.cy * sy;

  // Pose: the decoder's world_T_cv = world_T_arkit * diag(1,-1,-1) backwards, then the app's
  // portrait view matrix.
  Eigen::Matrix4d world_T_arkit = worldTCameraOpenCv(frame);
  world_T_arkit.block<4, 2>(0, 1) *= -1;
  const Eigen::Matrix4d view = arkitViewMatrixFromWorldTCamera(world_T_arkit);

  JsonWriter w(false);
  w.beginObject().field("frame_number", int64_t{0});  // the app always writes 0
  w.key("intrinsic");
  writeColumns(w, K);
  w.key("view_matrix");
  writeColumns(w, view);
  w.key("depth_map").beginObject().field("width", int64_t{dw}).field("height", int64_t{dh});
  w.key("values").beginArray();
  for (float d : depth) w.value(d);
  w.endArray().endObject().endObject();
  writeScanTextFile(json_path, w.str() + "\n");

  if (!frame.confidence.empty()) {
    if (frame.confidence.size() != size_t(dw) * size_t(dh))
      throw ScanError(conf_path, "frame confidence has " + std::to_string(frame.confidence.size()) +
                                     " bytes, not one per depth pixel");
    cv::Mat landscape(dh, dw, CV_8UC1, const_cast<uint8_t*>(frame.confidence.data()));
    const cv::Mat portrait = landscapeToPortrait(landscape);
    writeScanFile(conf_path,
                  options_.confidence_as_jpeg
                      ? encodeImage(portrait, ".jpg", conf_path,
                                    {cv::IMWRITE_JPEG_QUALITY, options_.confidence_jpeg_quality})
                      : encodeImage(portrait, ".png", conf_path));
  }

  cv::Mat labels;
  try {
    labels = labelImage(frame);
  } catch (const std::invalid_argument& e) {
    throw ScanError(pano_png, e.what());
  }
  if (!labels.empty()) {
    writePanopticPng(pano_png, landscapeToPortrait(labels));
    writePanopticSegments(pano_json, frame.segments);
  }
}

}  // namespace changemon
