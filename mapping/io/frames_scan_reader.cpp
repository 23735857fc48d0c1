#include "mapping/io/frames_scan_reader.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>
#include <sstream>

#include "mapping/io/image_files.h"
#include "mapping/io/panoptic_labels.h"
#include "mapping/io/raw_frame_access.h"
#include "mapping/io/scan_folder_listing.h"

namespace changemon {

Eigen::MatrixXd readMatrixFile(const std::string& path, int rows, int cols) {
  const std::vector<uint8_t> bytes = readScanFile(path);
  std::istringstream in(std::string(bytes.begin(), bytes.end()));
  std::vector<double> values;
  std::string line, token;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream tokens(line);
    while (tokens >> token) {
      errno = 0;
      char* end = nullptr;
      const double v = std::strtod(token.c_str(), &end);
      if (*end != '\0' || errno == ERANGE)
        throw ScanError(path,
                        "line " + std::to_string(line_no) + ": '" + token + "' is not a number");
      values.push_back(v);
    }
  }
  if (values.size() != size_t(rows) * cols)
    throw ScanError(path, "has " + std::to_string(values.size()) + " numbers, expected a " +
                              std::to_string(rows) + "x" + std::to_string(cols) + " matrix (" +
                              std::to_string(rows * cols) + ")");
  Eigen::MatrixXd m(rows, cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) m(r, c) = values[size_t(r) * cols + c];
  return m;
}

FramesScanReader::FramesScanReader(const std::string& dir, const ScanOptions& options)
    : dir_(dir), options_(options), session_id_(scanSessionId(dir, options)) {
  if (!isDirectory(dir)) throw ScanError(dir, "not a folder");
  if (!(options.depth_scale > 0) || !std::isfinite(options.depth_scale))
    throw ScanError(
        dir, "depth scale " + std::to_string(options.depth_scale) + " is not a positive number");
  const std::string kpath = dir + "/camera-intrinsics.txt";
  K_ = readMatrixFile(kpath, 3, 3);
  if (!K_.allFinite() || K_(0, 1) != 0 || K_(1, 0) != 0 || K_(2, 0) != 0 || K_(2, 1) != 0 ||
      K_(2, 2) != 1)
    throw ScanError(kpath, "not a pinhole matrix [[fx 0 cx] [0 fy cy] [0 0 1]] without skew");
  if (!(K_(0, 0) > 0) || !(K_(1, 1) > 0)) throw ScanError(kpath, "focal lengths must be positive");

  std::map<int64_t, std::string> stems;
  for (const char* suffix : {".depth.png", ".pose.txt"})
    for (const auto& [k, name] : listNumberedFiles(dir, "frame-", suffix))
      stems.emplace(k, dir + "/" + name.substr(0, name.size() - std::strlen(suffix)));
  for (const auto& [k, stem] : stems) frames_.push_back({k, stem});
}

std::string FramesScanReader::frameSource(size_t index) const {
  return frames_.at(index).stem + ".depth.png";
}

RawFrame FramesScanReader::read(size_t index) const {
  const FrameStem& f = frames_.at(index);
  const std::string depth_path = f.stem + ".depth.png";

  cv::Mat depth = decodeImage(readScanFile(depth_path), cv::IMREAD_UNCHANGED, depth_path);
  if (depth.type() != CV_16UC1)
    throw ScanError(depth_path, "depth must be a 16-bit single-channel PNG (got " +
                                    std::to_string(depth.channels()) + " channel(s) of " +
                                    (depth.depth() == CV_8U ? "8" : "other than 16") + " bits)");
  const int w = depth.cols, h = depth.rows;
  const size_t n = size_t(w) * size_t(h);

  RawFrame frame;
  frame.utime = frameUtime(options_, f.k);
  frame.seq = f.k;
  frame.rig_id = options_.rig_id;
  frame.session_id = session_id_;
  frame.depth_camera = {w, h, K_(0, 0), K_(1, 1), K_(0, 2), K_(1, 2)};

  const Eigen::Matrix4d pose = readMatrixFile(f.stem + ".pose.txt", 4, 4);
  setWorldTCamera(pose, CameraAxes::kOpenCv, &frame);

  // Millimetre PNGs pass through as DEPTH_U16_MM; other scales become float metres.
  const bool millimetres = options_.depth_scale == 1000;
  frame.depth_format =
      static_cast<int8_t>(millimetres ? DepthFormat::kU16Millimeters : DepthFormat::kF32Meters);
  frame.depth.resize(n * (millimetres ? 2 : 4));
  for (int y = 0; y < h; ++y) {
    const uint16_t* row = depth.ptr<uint16_t>(y);
    for (int x = 0; x < w; ++x) {
      const size_t i = size_t(y) * w + x;
      const uint16_t v = row[x] == 65535 ? 0 : row[x];
      if (millimetres) {
        frame.depth[2 * i] = static_cast<uint8_t>(v & 0xff);
        frame.depth[2 * i + 1] = static_cast<uint8_t>(v >> 8);
      } else {
        const float m = static_cast<float>(v / options_.depth_scale);
        std::memcpy(&frame.depth[4 * i], &m, 4);
      }
    }
  }

  for (const auto& [ext, format] : {std::pair{".color.png", "png"}, {".color.jpg", "jpeg"}}) {
    const std::string path = f.stem + ext;
    if (!fileExists(path)) continue;
    frame.color = readScanFile(path);
    frame.color_format = format;
    break;
  }

  const std::string conf_path = f.stem + ".confidence.png";
  if (fileExists(conf_path)) {
    cv::Mat conf = decodeImage(readScanFile(conf_path), cv::IMREAD_UNCHANGED, conf_path);
    if (conf.type() != CV_8UC1)
      throw ScanError(conf_path, "confidence must be an 8-bit single-channel PNG");
    if (std::abs(double(conf.cols) * h - double(w) * conf.rows) > double(std::min(w, h)))
      throw ScanError(conf_path, "confidence " + std::to_string(conf.cols) + "x" +
                                     std::to_string(conf.rows) +
                                     " has not the aspect ratio of the depth image " +
                                     std::to_string(w) + "x" + std::to_string(h));
    if (conf.cols != w || conf.rows != h) {
      cv::Mat resized;
      cv::resize(conf, resized, cv::Size(w, h), 0, 0, cv::INTER_NEAREST_EXACT);
      conf = resized;
    }
    frame.confidence.resize(n);
    for (int y = 0; y < h; ++y) {
      const uint8_t* row = conf.ptr<uint8_t>(y);
      for (int x = 0; x < w; ++x) {
        // A lossless PNG has exact levels: anything else is a wrong file (e.g. a 0/255 mask).
        if (row[x] > kConfidenceHigh)
          throw ScanError(conf_path, "value " + std::to_string(row[x]) + " at (" +
                                         std::to_string(x) + ", " + std::to_string(y) +
                                         ") is not a confidence level 0, 1 or 2");
        frame.confidence[size_t(y) * w + x] = row[x];
      }
    }
  }

  const std::string pano_png = f.stem + ".panoptic.png", pano_json = f.stem + ".panoptic.json";
  const bool has_png = fileExists(pano_png), has_json = fileExists(pano_json);
  if (has_png != has_json)
    throw ScanError(has_png ? pano_json : pano_png,
                    "missing (its " + std::string(has_png ? "PNG" : "JSON") + " exists)");
  if (has_png) {
    setLabelImage(readPanopticPng(pano_png), &frame);
    frame.segments = readPanopticSegments(pano_json);
  }
  return frame;
}

}  // namespace changemon
