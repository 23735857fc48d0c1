#include "daemon/lcm/frame_wire_check.h"

#include <cinttypes>
#include <cstdio>
#include <exception>

#include "daemon/lcm/lcm_log.h"

namespace changemon {
namespace {

// Walks LCM's big-endian wire format, remembering the first problem.
class WireCursor {
 public:
  WireCursor(const uint8_t* data, size_t size) : p_(data), left_(size) {}

  bool skip(size_t n, const std::string& field) {
    if (n > left_)
      return fail(field + " needs " + std::to_string(n) + " bytes, " + std::to_string(left_) +
                  " left (truncated)");
    p_ += n;
    left_ -= n;
    return true;
  }
  bool readI32(const std::string& field, int32_t* v) {
    if (left_ < 4) return skip(4, field);
    const uint32_t u = (uint32_t{p_[0]} << 24) | (uint32_t{p_[1]} << 16) | (uint32_t{p_[2]} << 8) |
                       uint32_t{p_[3]};
    *v = static_cast<int32_t>(u);
    return skip(4, field);
  }
  bool readU64(const std::string& field, uint64_t* v) {
    if (left_ < 8) return skip(8, field);
    *v = 0;
    for (int i = 0; i < 8; ++i) *v = (*v << 8) | p_[i];
    return skip(8, field);
  }
  // A string: int32 length counting the terminating NUL, then the bytes.
  bool string(const std::string& field) {
    int32_t len = 0;
    if (!readI32(field + " length", &len)) return false;
    if (len < 1) return fail(field + " length " + std::to_string(len) + " < 1");
    return within(len, field, 1) && skip(static_cast<size_t>(len), field);
  }
  // An int32 count field followed by count bytes.
  bool byteArray(const std::string& count_field, const std::string& field) {
    int32_t n = 0;
    if (!readI32(count_field, &n)) return false;
    if (n < 0) return fail(count_field + " " + std::to_string(n) + " < 0");
    return within(n, count_field, 1) && skip(static_cast<size_t>(n), field);
  }
  // Whether count elements of at least min_size bytes each can fit in what is left.
  bool within(int64_t count, const std::string& field, int64_t min_size) {
    if (count * min_size <= static_cast<int64_t>(left_)) return true;
    const std::string need =
        min_size > 1 ? " (at least " + std::to_string(count * min_size) + " bytes)" : "";
    return fail(field + " " + std::to_string(count) + need + " > " + std::to_string(left_) +
                " bytes left");
  }
  bool fail(std::string problem) {
    if (problem_.empty()) problem_ = std::move(problem);
    return false;
  }
  size_t left() const { return left_; }
  const std::string& problem() const { return problem_; }

 private:
  const uint8_t* p_;
  size_t left_;
  std::string problem_;
};

bool walkSegment(WireCursor* c, int32_t i) {
  const std::string name = "segments[" + std::to_string(i) + "]";
  int32_t ignored = 0;
  return c->readI32(name + ".id", &ignored) && c->readI32(name + ".category_id", &ignored) &&
         c->string(name + ".category") && c->skip(1, name + ".is_thing") &&
         c->skip(4, name + ".score");
}

bool walkFrame(WireCursor* c) {
  uint64_t hash = 0;
  if (!c->readU64("fingerprint", &hash)) return false;
  if (hash != static_cast<uint64_t>(rgbd_frame_t::getHash())) {
    char buf[128];
    std::snprintf(buf, sizeof buf,
                  "fingerprint %016" PRIx64 " is not rgbd_frame_t's %016" PRIx64 " (another type)",
                  hash, static_cast<uint64_t>(rgbd_frame_t::getHash()));
    return c->fail(buf);
  }
  int32_t num_segments = 0;
  // The smallest encoded segment: id, category_id, category length, its NUL, is_thing, score.
  constexpr int64_t kMinSegmentBytes = 4 + 4 + 4 + 1 + 1 + 4;
  if (!(c->skip(8, "utime") && c->string("rig_id") && c->string("session_id") &&
        c->skip(8, "seq") && c->skip(4 + 4 + 4 * 8, "depth_camera") &&
        c->skip(16 * 8, "world_T_camera") && c->skip(1, "camera_axes") &&
        c->skip(1, "depth_format") && c->byteArray("depth_nbytes", "depth") &&
        c->byteArray("confidence_nbytes", "confidence") && c->skip(4, "label_width") &&
        c->skip(4, "label_height") && c->byteArray("labels_nbytes", "labels") &&
        c->readI32("num_segments", &num_segments)))
    return false;
  if (num_segments < 0) return c->fail("num_segments " + std::to_string(num_segments) + " < 0");
  if (!c->within(num_segments, "num_segments", kMinSegmentBytes)) return false;
  for (int32_t i = 0; i < num_segments; ++i)
    if (!walkSegment(c, i)) return false;
  if (!(c->string("color_format") && c->byteArray("color_nbytes", "color"))) return false;
  if (c->left() != 0) return c->fail(std::to_string(c->left()) + " bytes after the message");
  return true;
}

}  // namespace

std::string frameWireProblem(const uint8_t* data, size_t size) {
  WireCursor cursor(data, size);
  walkFrame(&cursor);
  return cursor.problem();
}

bool decodeFrameMessage(const std::vector<uint8_t>& data, rgbd_frame_t* msg, std::string* problem) {
  *problem = frameWireProblem(data.data(), data.size());
  if (!problem->empty()) return false;
  try {
    if (decodeMessage(data, msg)) return true;
    *problem = "LCM could not decode the message";
  } catch (const std::exception& e) {
    *problem = std::string("LCM decoding failed: ") + e.what();
  }
  return false;
}

}  // namespace changemon
