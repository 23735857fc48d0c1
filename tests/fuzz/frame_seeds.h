#pragma once
// Small valid frames for the frame decoder fuzz target (and its smoke driver): both depth formats
// and axis conventions, with and without labels and confidence, encoded without their
// fingerprint (the fuzz target puts it in front).
#include <cstdint>
#include <cstring>
#include <vector>

#include "daemon/lcm/frame_message.h"

namespace changemon::fuzz {

inline changemon::RawFrame seedFrame(int variant) {
  using namespace changemon;
  RawFrame f;
  f.utime = 1000 + variant;
  f.rig_id = "rig";
  f.session_id = "s";
  f.seq = variant;
  const int w = 4, h = 3;
  f.depth_camera = {w, h, 5.0, 5.0, 1.5, 1.0};
  for (int i = 0; i < 4; ++i) f.world_T_camera[5 * i] = 1;
  f.camera_axes = static_cast<int8_t>(variant % 2);
  f.depth_format = static_cast<int8_t>((variant / 2) % 2);
  const int bpp = f.depth_format == 0 ? 4 : 2;
  f.depth.assign(size_t(w) * h * bpp, 0);
  for (int i = 0; i < w * h; ++i) {
    if (bpp == 4) {
      const float d = 0.5f + 0.25f * i;
      std::memcpy(&f.depth[4 * i], &d, 4);
    } else {
      f.depth[2 * i] = static_cast<uint8_t>(200 + i);
      f.depth[2 * i + 1] = 3;
    }
  }
  if (variant % 3 != 0) f.confidence.assign(size_t(w) * h, static_cast<uint8_t>(variant % 3));
  if (variant < 4) {
    const int scale = variant + 1;  // label images from 4x3 up to 16x12
    f.label_width = w * scale;
    f.label_height = h * scale;
    f.labels.assign(size_t(f.label_width) * f.label_height * 4, 0);
    for (size_t i = 0; i < f.labels.size() / 4; ++i) f.labels[4 * i] = static_cast<uint8_t>(i % 3);
    f.segments = {{1, 62, "chair", true, 0.9f}, {2, 120, "wall", false, 1.0f}};
  }
  return f;
}

constexpr int kFrameSeedCount = 8;

// Seed `variant` (0 .. kFrameSeedCount-1) as encoded bytes, fingerprint stripped.
inline std::vector<uint8_t> frameSeedBytes(int variant) {
  rgbd_frame_t msg = toFrameMessage(seedFrame(variant));
  std::vector<uint8_t> buf(msg.getEncodedSize());
  msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return std::vector<uint8_t>(buf.begin() + 8, buf.end());
}

}  // namespace changemon::fuzz
