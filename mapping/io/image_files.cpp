#include "mapping/io/image_files.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <sys/stat.h>
#include <fstream>
#include <iterator>

#include "mapping/io/scan_reader.h"

namespace changemon {

bool fileExists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

std::vector<uint8_t> readFileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScanError(path, fileExists(path) ? "cannot open" : "missing");
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                             std::istreambuf_iterator<char>());
  if (in.bad()) throw ScanError(path, "read error");
  return bytes;
}

void writeFileBytes(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw ScanError(path, "cannot open for writing");
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  if (!out.flush()) throw ScanError(path, "write error");
}

void writeTextFile(const std::string& path, const std::string& text) {
  writeFileBytes(path, std::vector<uint8_t>(text.begin(), text.end()));
}

cv::Mat decodeImage(const std::vector<uint8_t>& bytes, int flags, const std::string& path) {
  if (bytes.empty()) throw ScanError(path, "empty file, not an image");
  cv::Mat image;
  try {
    image = cv::imdecode(bytes, flags);
  } catch (const cv::Exception& e) {
    throw ScanError(path, std::string("not a readable image (") + e.what() + ")");
  }
  if (image.empty()) throw ScanError(path, "not a readable image");
  return image;
}

std::vector<uint8_t> encodeImage(const cv::Mat& image, const std::string& ext,
                                 const std::string& path, const std::vector<int>& params) {
  std::vector<uint8_t> bytes;
  bool ok = false;
  try {
    ok = cv::imencode(ext, image, bytes, params);
  } catch (const cv::Exception& e) {
    throw ScanError(path, std::string("cannot encode image (") + e.what() + ")");
  }
  if (!ok) throw ScanError(path, "cannot encode image as " + ext);
  return bytes;
}

cv::Mat landscapeToPortrait(const cv::Mat& landscape) {
  cv::Mat out;
  cv::rotate(landscape, out, cv::ROTATE_90_CLOCKWISE);
  return out;
}

cv::Mat portraitToLandscape(const cv::Mat& portrait) {
  cv::Mat out;
  cv::rotate(portrait, out, cv::ROTATE_90_COUNTERCLOCKWISE);
  return out;
}

}  // namespace changemon
