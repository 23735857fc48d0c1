#include "mapping/io/arkit_scan_reader.h"

#include <Eigen/LU>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <set>

#include "mapping/io/image_files.h"
#include "mapping/io/image_header.h"
#include "mapping/io/json_reader.h"
#include "mapping/io/panoptic_labels.h"
#include "mapping/io/raw_frame_access.h"
#include "mapping/io/scan_folder_listing.h"

namespace changemon {

namespace {

Eigen::Matrix4d rz(double sign) {  // Rz(sign * 90 deg)
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(0, 0) = 0, m(0, 1) = -sign;
  m(1, 0) = sign, m(1, 1) = 0;
  return m;
}

}  // namespace

Eigen::Matrix4d arkitWorldTCameraFromViewMatrix(const Eigen::Matrix4d& view_matrix) {
  return view_matrix.inverse() * rz(-1);
}

Eigen::Matrix4d arkitViewMatrixFromWorldTCamera(const Eigen::Matrix4d& world_T_arkit) {
  return (world_T_arkit * rz(+1)).inverse();
}

namespace {

// Extensions accepted for the app's images: it writes .jpg; .png is what the paper's own reader
// defaults to, so converted scans use it.
const char* const kImageExtensions[] = {".jpg", ".jpeg", ".png"};

double number(const YAML::Node& n, const std::string& path, const std::string& what) {
  double v = 0;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, v))
    throw ScanError(path, what + " is not a number");
  return v;
}

// An n x n matrix stored column-major: an array of n columns of n numbers (the app's simd
// Codable) or a flat array of n*n numbers.
Eigen::MatrixXd columnMajorMatrix(const YAML::Node& root, const char* key, int n,
                                  const std::string& path) {
  const YAML::Node node = root[key];
  const std::string k = std::string("\"") + key + "\"";
  if (!node) throw ScanError(path, "missing " + k);
  if (!node.IsSequence()) throw ScanError(path, k + " is not an array");
  Eigen::MatrixXd m(n, n);
  if (node.size() == size_t(n) * n) {
    for (int i = 0; i < n * n; ++i)
      m(i % n, i / n) = number(node[i], path, k + "[" + std::to_string(i) + "]");
    return m;
  }
  if (node.size() != size_t(n))
    throw ScanError(path, k + " must be " + std::to_string(n) + " columns of " + std::to_string(n) +
                              " numbers (has " + std::to_string(node.size()) + " elements)");
  for (int c = 0; c < n; ++c) {
    const YAML::Node col = node[c];
    if (!col.IsSequence() || col.size() != size_t(n))
      throw ScanError(path, k + "[" + std::to_string(c) + "] is not a column of " +
                                std::to_string(n) + " numbers");
    for (int r = 0; r < n; ++r)
      m(r, c) = number(col[r], path, k + "[" + std::to_string(c) + "][" + std::to_string(r) + "]");
  }
  return m;
}

int positiveInt(const YAML::Node& parent, const char* key, const std::string& path) {
  const YAML::Node n = parent[key];
  const std::string k = std::string("\"depth_map.") + key + "\"";
  if (!n) throw ScanError(path, "missing " + k);
  int v = 0;
  if (!n.IsScalar() || !YAML::convert<int>::decode(n, v) || v <= 0 || v > 65535)
    throw ScanError(path, k + " must be a positive integer");
  return v;
}

bool sameAspect(int w1, int h1, int w2, int h2) {
  // Within 2 %: the app's RGB (1920x1440) and depth (256x192) grids are both exactly 4:3.
  return std::abs(double(w1) * h2 - double(w2) * h1) <= 0.02 * double(w1) * h2;
}

// The depth array is ~50,000 numbers per frame (256x192); yaml-cpp needs ~0.1-0.2 s for that,
// too slow to replay at 30 fps. So the array is cut out of the text and parsed here with
// std::from_chars, and yaml-cpp parses the rest (the newlines of the array stay, so yaml-cpp's
// line numbers stay right). Only the plain form is taken this way: a "values" array after
// "depth_map" that holds nothing but numbers, commas and white space; anything else is left to
// yaml-cpp (which then reports what is wrong).
struct FrameJson {
  YAML::Node root;
  bool fast_values = false;
  std::vector<float> values;
};

FrameJson parseFrameJson(const std::string& path) {
  const std::vector<uint8_t> bytes = readScanFile(path);
  std::string text(bytes.begin(), bytes.end());
  FrameJson out;
  size_t open = std::string::npos, close = std::string::npos;
  const size_t dm = text.find("\"depth_map\"");
  const size_t key = dm == std::string::npos ? dm : text.find("\"values\"", dm);
  if (key != std::string::npos) {
    size_t p = text.find_first_not_of(" \t\r\n", key + 8);
    if (p != std::string::npos && text[p] == ':') p = text.find_first_not_of(" \t\r\n", p + 1);
    if (p != std::string::npos && text[p] == '[') {
      open = p;
      close = text.find(']', open);
      if (close != std::string::npos &&
          text.find_first_not_of("0123456789+-.eE, \t\r\n", open + 1) < close)
        close = std::string::npos;  // not the plain form
    }
  }
  if (open != std::string::npos && close != std::string::npos) {
    out.fast_values = true;
    const char* p = text.data() + open + 1;
    const char* end = text.data() + close;
    auto skip_space = [&] {
      while (p < end && (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n')) ++p;
    };
    skip_space();
    while (p < end) {
      float v = 0;
      if (*p == '+') ++p;  // from_chars takes no leading '+'
      const auto [next, ec] = std::from_chars(p, end, v);
      if (ec != std::errc() || !std::isfinite(v))
        throw ScanError(path, "\"depth_map.values\"[" + std::to_string(out.values.size()) +
                                  "] is not a number");
      out.values.push_back(v);
      p = next;
      skip_space();
      if (p < end) {
        if (*p != ',')
          throw ScanError(path, "\"depth_map.values\": ',' expected after value " +
                                    std::to_string(out.values.size() - 1));
        ++p;
        skip_space();
        if (p == end) throw ScanError(path, "\"depth_map.values\" ends with ','");
      }
    }
    std::string newlines(
        static_cast<size_t>(std::count(text.begin() + open, text.begin() + close, '\n')), '\n');
    text.replace(open + 1, close - open - 1, newlines);
  }
  try {
    out.root = parseJson(text);
  } catch (const std::runtime_error& e) {
    throw ScanError(path, e.what());
  }
  return out;
}

}  // namespace

ArkitScanReader::ArkitScanReader(const std::string& dir, const ScanOptions& options)
    : dir_(dir), options_(options), session_id_(scanSessionId(dir, options)) {
  if (!isDirectory(dir)) throw ScanError(dir, "not a folder");
  if (!isDirectory(dir + "/RGB") && !isDirectory(dir + "/Frame") &&
      !isDirectory(dir + "/Confidence"))
    throw ScanError(dir, "not an ARKit scan: it has none of RGB/, Frame/, Confidence/");
  std::map<int64_t, FrameFiles> by_k;
  auto add = [&](const std::string& folder, const std::string& prefix, const std::string& ext,
                 std::string FrameFiles::*field) {
    for (const auto& [k, name] : listNumberedFiles(dir + "/" + folder, prefix, ext)) {
      FrameFiles& f = by_k[k];
      f.k = k;
      if ((f.*field).empty()) f.*field = dir + "/" + folder + "/" + name;
    }
  };
  for (const char* ext : kImageExtensions) {
    add("RGB", "rgb_", ext, &FrameFiles::rgb);
    add("Confidence", "confidence_", ext, &FrameFiles::confidence);
  }
  add("Frame", "frame_", ".json", &FrameFiles::json);
  // Labels alone do not make a frame, they only complete one.
  std::set<int64_t> frame_ks;
  for (const auto& [k, f] : by_k) frame_ks.insert(k);
  for (const auto& [k, name] : listNumberedFiles(dir + "/Panoptic", "panoptic_", ".png"))
    if (frame_ks.count(k)) by_k[k].panoptic_png = dir + "/Panoptic/" + name;
  for (const auto& [k, name] : listNumberedFiles(dir + "/Panoptic", "panoptic_", ".json"))
    if (frame_ks.count(k)) by_k[k].panoptic_json = dir + "/Panoptic/" + name;
  for (auto& [k, f] : by_k) frames_.push_back(std::move(f));
}

std::string ArkitScanReader::pathOf(const std::string& folder, const std::string& stem, int64_t k,
                                    const std::string& ext) const {
  return dir_ + "/" + folder + "/" + stem + "_" + std::to_string(k) + ext;
}

std::string ArkitScanReader::frameSource(size_t index) const {
  const FrameFiles& f = frames_.at(index);
  return f.json.empty() ? pathOf("Frame", "frame", f.k, ".json") : f.json;
}

RawFrame ArkitScanReader::read(size_t index) const {
  const FrameFiles& files = frames_.at(index);
  const std::string json_path = frameSource(index);
  if (files.json.empty()) throw ScanError(json_path, "missing (the frame has no depth and pose)");
  if (files.rgb.empty())
    throw ScanError(pathOf("RGB", "rgb", files.k, ".jpg"),
                    "missing (its size is needed to scale the intrinsics to the depth map)");

  FrameJson parsed = parseFrameJson(json_path);
  const YAML::Node& root = parsed.root;
  if (!root.IsMap()) throw ScanError(json_path, "not a JSON object");
  const Eigen::Matrix3d K_rgb = columnMajorMatrix(root, "intrinsic", 3, json_path);
  const Eigen::Matrix4d view = columnMajorMatrix(root, "view_matrix", 4, json_path);

  const YAML::Node dm = root["depth_map"];
  if (!dm) throw ScanError(json_path, "missing \"depth_map\"");
  if (!dm.IsMap()) throw ScanError(json_path, "\"depth_map\" is not an object");
  const int dw = positiveInt(dm, "width", json_path);
  const int dh = positiveInt(dm, "height", json_path);
  const YAML::Node values = dm["values"];
  if (!values) throw ScanError(json_path, "missing \"depth_map.values\"");
  if (!values.IsSequence()) throw ScanError(json_path, "\"depth_map.values\" is not an array");
  if (!parsed.fast_values) {
    // The general form, through yaml-cpp. JSON has no NaN; the app writes finite floats.
    size_t i = 0;
    for (const auto& v : values) {
      float d = 0;
      if (!v.IsScalar() || !YAML::convert<float>::decode(v, d) || !std::isfinite(d))
        throw ScanError(json_path,
                        "\"depth_map.values\"[" + std::to_string(i) + "] is not a number");
      parsed.values.push_back(d);
      ++i;
    }
  }
  const size_t n = size_t(dw) * size_t(dh);
  if (parsed.values.size() != n)
    throw ScanError(json_path, "\"depth_map.values\" has " + std::to_string(parsed.values.size()) +
                                   " values, expected width x height = " + std::to_string(dw) +
                                   " x " + std::to_string(dh) + " = " + std::to_string(n));

  RawFrame frame;
  frame.utime = frameUtime(options_, files.k);
  frame.seq = files.k;
  frame.rig_id = options_.rig_id;
  frame.session_id = session_id_;
  frame.depth_format = static_cast<int8_t>(DepthFormat::kF32Meters);
  frame.depth.resize(n * 4);
  std::memcpy(frame.depth.data(), parsed.values.data(), n * 4);

  // The intrinsics are for the landscape RGB image; the JPEG is its portrait rotation, so the
  // landscape width is the JPEG's height.
  frame.color = readScanFile(files.rgb);
  const bool rgb_png =
      files.rgb.size() >= 4 && files.rgb.compare(files.rgb.size() - 4, 4, ".png") == 0;
  frame.color_format = rgb_png ? "png" : "jpeg";
  int pw = 0, ph = 0;
  if (!imageSizeFromHeader(frame.color, &pw, &ph)) {
    cv::Mat rgb =
        decodeImage(frame.color, cv::IMREAD_COLOR | cv::IMREAD_IGNORE_ORIENTATION, files.rgb);
    pw = rgb.cols;
    ph = rgb.rows;
  }
  const int rgb_w = ph, rgb_h = pw;
  if (!sameAspect(rgb_w, rgb_h, dw, dh))
    throw ScanError(files.rgb, "portrait image " + std::to_string(pw) + "x" + std::to_string(ph) +
                                   " is not the rotation of an image with the aspect ratio of "
                                   "the landscape depth map " +
                                   std::to_string(dw) + "x" + std::to_string(dh) + " (" +
                                   json_path + ")");
  if (K_rgb(0, 1) != 0 || K_rgb(1, 0) != 0 || K_rgb(2, 0) != 0 || K_rgb(2, 1) != 0 ||
      K_rgb(2, 2) != 1)
    throw ScanError(json_path,
                    "\"intrinsic\" is not a pinhole matrix [[fx,0,0],[0,fy,0],[cx,cy,1]]");
  const double sx = double(dw) / rgb_w, sy = double(dh) / rgb_h;
  frame.depth_camera = {
      dw, dh, K_rgb(0, 0) * sx, K_rgb(1, 1) * sy, K_rgb(0, 2) * sx, K_rgb(1, 2) * sy};

  if (!std::isfinite(view.determinant()) || std::abs(view.determinant()) < 1e-9)
    throw ScanError(json_path, "\"view_matrix\" is not invertible");
  setWorldTCamera(arkitWorldTCameraFromViewMatrix(view), CameraAxes::kArkit, &frame);

  readConfidence(files, &frame);

  if (!files.panoptic_png.empty() || !files.panoptic_json.empty()) {
    const std::string png = files.panoptic_png.empty()
                                ? pathOf("Panoptic", "panoptic", files.k, ".png")
                                : files.panoptic_png;
    const std::string json = files.panoptic_json.empty()
                                 ? pathOf("Panoptic", "panoptic", files.k, ".json")
                                 : files.panoptic_json;
    if (files.panoptic_png.empty()) throw ScanError(png, "missing (its JSON exists: " + json + ")");
    if (files.panoptic_json.empty()) throw ScanError(json, "missing (its PNG exists: " + png + ")");
    setLabelImage(portraitToLandscape(readPanopticPng(png)), &frame);
    frame.segments = readPanopticSegments(json);
  }
  return frame;
}

void ArkitScanReader::readConfidence(const FrameFiles& files, RawFrame* frame) const {
  if (files.confidence.empty()) return;  // no map: every pixel counts as high
  const int dw = frame->depth_camera.width, dh = frame->depth_camera.height;
  cv::Mat portrait =
      decodeImage(readScanFile(files.confidence),
                  cv::IMREAD_GRAYSCALE | cv::IMREAD_IGNORE_ORIENTATION, files.confidence);
  cv::Mat landscape = portraitToLandscape(portrait);
  if (!sameAspect(landscape.cols, landscape.rows, dw, dh))
    throw ScanError(files.confidence, "portrait image " + std::to_string(portrait.cols) + "x" +
                                          std::to_string(portrait.rows) +
                                          " is not the rotation of the landscape depth map " +
                                          std::to_string(dw) + "x" + std::to_string(dh));
  if (landscape.cols != dw || landscape.rows != dh) {
    cv::Mat resized;
    cv::resize(landscape, resized, cv::Size(dw, dh), 0, 0, cv::INTER_NEAREST_EXACT);
    landscape = resized;
  }
  // The app stores the raw levels 0/1/2 in a quality-0 JPEG: decoded values are the levels plus
  // compression noise, so they are rounded (decoding gives integers) and clamped to 0..2.
  frame->confidence.resize(size_t(dw) * size_t(dh));
  bool any_high = false;
  for (int y = 0; y < dh; ++y) {
    const uint8_t* row = landscape.ptr<uint8_t>(y);
    for (int x = 0; x < dw; ++x) {
      const uint8_t c = row[x] > kConfidenceHigh ? uint8_t{kConfidenceHigh} : row[x];
      any_high |= c == kConfidenceHigh;
      frame->confidence[size_t(y) * dw + x] = c;
    }
  }
  // Quality-0 JPEG can flatten the whole map to 0 or 1. Keeping it would discard every pixel of
  // the frame (only high confidence is mapped), so the map is treated as absent instead.
  if (!any_high) {
    frame->confidence.clear();
    std::call_once(warned_flat_confidence_, [&] {
      scanWarning(options_, files.confidence +
                                ": no pixel has confidence 2 (high); JPEG compression probably "
                                "flattened the map, so frames with such maps are treated as "
                                "having no confidence map (all high). Said once per scan.");
    });
  }
}

}  // namespace changemon
