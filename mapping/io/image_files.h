#pragma once
// Small file and image helpers shared by the scan readers and writers: whole-file byte I/O and
// image decoding with errors that name the file (ScanError), and the portrait/landscape
// rotations of ARKit scans.

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace changemon {

// Throws ScanError(path, ...) when the file is missing or unreadable.
std::vector<uint8_t> readScanFile(const std::string& path);
// Throws ScanError(path, ...) when the file cannot be written. Plain writes, not the durable
// atomic_file.h ones: scans are bulk data, rewritten whole when a write fails.
void writeScanFile(const std::string& path, const std::vector<uint8_t>& bytes);
void writeScanTextFile(const std::string& path, const std::string& text);

// Decodes an image file's bytes with cv::imdecode `flags`; throws ScanError(path, ...) when the
// bytes are not an image.
cv::Mat decodeImage(const std::vector<uint8_t>& bytes, int flags, const std::string& path);
// Encodes with cv::imencode (ext ".png" / ".jpg"); throws ScanError(path, ...) on failure.
std::vector<uint8_t> encodeImage(const cv::Mat& image, const std::string& ext,
                                 const std::string& path, const std::vector<int>& params = {});

// ARKit scans store images in portrait: the landscape sensor image rotated 90 degrees clockwise.
// Landscape pixel (x, y) of a W x H image is portrait pixel (H - 1 - y, x).
cv::Mat landscapeToPortrait(const cv::Mat& landscape);
cv::Mat portraitToLandscape(const cv::Mat& portrait);

bool fileExists(const std::string& path);

}  // namespace changemon
