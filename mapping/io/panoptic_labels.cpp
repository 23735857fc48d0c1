#include "mapping/io/panoptic_labels.h"

#include <opencv2/imgcodecs.hpp>

#include <cstring>
#include <stdexcept>

#include "mapping/io/image_files.h"
#include "mapping/io/json_reader.h"
#include "mapping/io/json_writer.h"
#include "mapping/io/scan_reader.h"

namespace changemon {

cv::Mat readPanopticPng(const std::string& path) {
  // IMREAD_UNCHANGED keeps 8 bits per channel exact; OpenCV returns channels as BGR.
  cv::Mat image = decodeImage(readScanFile(path), cv::IMREAD_UNCHANGED, path);
  if (image.depth() != CV_8U)
    throw ScanError(path, "panoptic PNG must have 8 bits per channel (got depth " +
                              std::to_string(image.depth()) + ")");
  if (image.channels() != 3 && image.channels() != 4)
    throw ScanError(
        path, "panoptic PNG must be RGB (got " + std::to_string(image.channels()) + " channel(s))");
  cv::Mat ids(image.rows, image.cols, CV_32SC1);
  const int step = image.channels();
  for (int y = 0; y < image.rows; ++y) {
    const uint8_t* src = image.ptr<uint8_t>(y);
    int32_t* dst = ids.ptr<int32_t>(y);
    for (int x = 0; x < image.cols; ++x, src += step)
      dst[x] = int32_t{src[2]} + 256 * int32_t{src[1]} + 65536 * int32_t{src[0]};
  }
  return ids;
}

namespace {

template <class T>
T required(const YAML::Node& node, const char* key, const std::string& path,
           const std::string& where) {
  const YAML::Node v = node[key];
  if (!v) throw ScanError(path, where + ": missing \"" + key + "\"");
  try {
    return v.as<T>();
  } catch (const YAML::Exception&) {
    throw ScanError(path, where + ": \"" + key + "\" has the wrong type");
  }
}

// COCO writes isthing as 0/1, other tools as true/false.
bool readIsThing(const YAML::Node& node, const std::string& path, const std::string& where) {
  const YAML::Node v = node["isthing"];
  if (!v) throw ScanError(path, where + ": missing \"isthing\"");
  bool b = false;
  if (YAML::convert<bool>::decode(v, b)) return b;
  int i = 0;
  if (YAML::convert<int>::decode(v, i)) return i != 0;
  throw ScanError(path, where + ": \"isthing\" is neither a boolean nor 0/1");
}

}  // namespace

std::vector<Segment> readPanopticSegments(const std::string& json_path) {
  YAML::Node root;
  try {
    root = loadJsonFile(json_path);
  } catch (const std::runtime_error& e) {
    if (!fileExists(json_path)) throw ScanError(json_path, "missing");
    throw ScanError(json_path, e.what());
  }
  const YAML::Node info = root["segments_info"];
  if (!root.IsMap() || !info) throw ScanError(json_path, "missing \"segments_info\"");
  if (!info.IsSequence()) throw ScanError(json_path, "\"segments_info\" is not an array");
  std::vector<Segment> segments;
  segments.reserve(info.size());
  for (size_t i = 0; i < info.size(); ++i) {
    const YAML::Node s = info[i];
    const std::string where = "segments_info[" + std::to_string(i) + "]";
    if (!s.IsMap()) throw ScanError(json_path, where + " is not an object");
    Segment seg;
    seg.id = required<int32_t>(s, "id", json_path, where);
    seg.category_id = required<int32_t>(s, "category_id", json_path, where);
    seg.is_thing = readIsThing(s, json_path, where);
    if (s["category"]) seg.category = required<std::string>(s, "category", json_path, where);
    if (s["score"]) seg.score = required<float>(s, "score", json_path, where);
    segments.push_back(seg);
  }
  return segments;
}

void writePanopticPng(const std::string& path, const cv::Mat& ids) {
  if (ids.type() != CV_32SC1) throw ScanError(path, "label image must be CV_32SC1");
  cv::Mat bgr(ids.rows, ids.cols, CV_8UC3);
  for (int y = 0; y < ids.rows; ++y) {
    const int32_t* src = ids.ptr<int32_t>(y);
    uint8_t* dst = bgr.ptr<uint8_t>(y);
    for (int x = 0; x < ids.cols; ++x, dst += 3) {
      const int32_t id = src[x];
      if (id < 0 || id > kMaxPanopticId)
        throw ScanError(path, "segment id " + std::to_string(id) + " at (" + std::to_string(x) +
                                  ", " + std::to_string(y) + ") does not fit a 24-bit RGB PNG");
      dst[2] = static_cast<uint8_t>(id & 0xff);          // R
      dst[1] = static_cast<uint8_t>((id >> 8) & 0xff);   // G
      dst[0] = static_cast<uint8_t>((id >> 16) & 0xff);  // B
    }
  }
  writeScanFile(path, encodeImage(bgr, ".png", path));
}

void writePanopticSegments(const std::string& json_path, const std::vector<Segment>& segments) {
  JsonWriter w(true);
  w.beginObject().key("segments_info").beginArray();
  for (const auto& s : segments) {
    w.beginObject()
        .field("id", s.id)
        .field("category_id", s.category_id)
        .field("category", s.category)
        .field("isthing", s.is_thing)
        .field("score", s.score)
        .endObject();
  }
  w.endArray().endObject();
  writeScanTextFile(json_path, w.str() + "\n");
}

cv::Mat labelImage(const RawFrame& frame) {
  if (frame.labels.empty() && frame.label_width == 0 && frame.label_height == 0) return cv::Mat();
  if (frame.label_width <= 0 || frame.label_height <= 0 ||
      frame.labels.size() != size_t(frame.label_width) * size_t(frame.label_height) * 4)
    throw std::invalid_argument("labels: " + std::to_string(frame.labels.size()) +
                                " bytes do not match " + std::to_string(frame.label_width) + "x" +
                                std::to_string(frame.label_height) + " int32 ids");
  cv::Mat ids(frame.label_height, frame.label_width, CV_32SC1);
  // Little-endian bytes; this project targets little-endian hosts (x86-64, arm64).
  std::memcpy(ids.data, frame.labels.data(), frame.labels.size());
  return ids;
}

void setLabelImage(const cv::Mat& ids, RawFrame* frame) {
  if (ids.type() != CV_32SC1) throw std::invalid_argument("setLabelImage: ids must be CV_32SC1");
  cv::Mat contiguous = ids.isContinuous() ? ids : ids.clone();
  frame->label_width = contiguous.cols;
  frame->label_height = contiguous.rows;
  frame->labels.resize(size_t(contiguous.rows) * size_t(contiguous.cols) * 4);
  std::memcpy(frame->labels.data(), contiguous.data, frame->labels.size());
}

}  // namespace changemon
