#pragma once
// Image dimensions from a PNG or JPEG header, without decoding the pixels (a 1920x1440 JPEG
// decode costs tens of milliseconds; the ARKit reader needs only the RGB size for every frame).

#include <cstdint>
#include <vector>

namespace changemon {

// Stored (not EXIF-rotated) width and height; false when the bytes are neither PNG nor a JPEG
// with a frame header.
bool imageSizeFromHeader(const std::vector<uint8_t>& bytes, int* width, int* height);

}  // namespace changemon
