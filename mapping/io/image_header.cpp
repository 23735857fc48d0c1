#include "mapping/io/image_header.h"

#include <algorithm>

namespace changemon {

namespace {
uint32_t be16(const uint8_t* p) { return (uint32_t{p[0]} << 8) | p[1]; }
uint32_t be32(const uint8_t* p) { return (be16(p) << 16) | be16(p + 2); }
}  // namespace

bool imageSizeFromHeader(const std::vector<uint8_t>& b, int* width, int* height) {
  static const uint8_t kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (b.size() >= 24 && std::equal(kPng, kPng + 8, b.begin())) {
    const uint32_t w = be32(&b[16]), h = be32(&b[20]);  // IHDR is always the first chunk
    if (w == 0 || h == 0 || w > 1u << 30 || h > 1u << 30) return false;
    *width = static_cast<int>(w);
    *height = static_cast<int>(h);
    return true;
  }
  if (b.size() < 4 || b[0] != 0xff || b[1] != 0xd8) return false;
  size_t p = 2;
  while (p + 4 <= b.size()) {
    if (b[p] != 0xff) return false;
    const uint8_t marker = b[p + 1];
    if (marker == 0xff) {  // fill byte
      ++p;
      continue;
    }
    p += 2;
    if (marker == 0x01 || (marker >= 0xd0 && marker <= 0xd9)) continue;  // no length field
    if (p + 2 > b.size()) return false;
    const uint32_t len = be16(&b[p]);
    const bool sof =
        marker >= 0xc0 && marker <= 0xcf && marker != 0xc4 && marker != 0xc8 && marker != 0xcc;
    if (sof) {
      if (p + 7 > b.size()) return false;
      const uint32_t h = be16(&b[p + 3]), w = be16(&b[p + 5]);
      if (w == 0 || h == 0) return false;
      *width = static_cast<int>(w);
      *height = static_cast<int>(h);
      return true;
    }
    if (len < 2) return false;
    p += len;
  }
  return false;
}

}  // namespace changemon
