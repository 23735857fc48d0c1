#include "mapping/io/image_files.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <sys/stat.h>
#include <cstring>
#include <fstream>

#include "mapping/io/atomic_file.h"
#include "mapping/io/scan_reader.h"

namespace changemon {

bool fileExists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

std::vector<uint8_t> readScanFile(const std::string& path) {
  if (!fileExists(path)) throw ScanError(path, "missing");
  std::string bytes;
  try {
    bytes = readFileBytes(path);  // the project's one whole-file reader (atomic_file.h)
  } catch (const FileError& e) {
    throw ScanError(path, std::string("cannot read (") + std::strerror(e.errorNumber()) + ")");
  }
  return std::vector<uint8_t>(bytes.begin(), bytes.end());
}

void writeScanFile(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw ScanError(path, "cannot open for writing");
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  if (!out.flush()) throw ScanError(path, "write error");
}

void writeScanTextFile(const std::string& path, const std::string& text) {
  writeScanFile(path, std::vector<uint8_t>(text.begin(), text.end()));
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
