// Writes a seed corpus for frame_decoder_fuzz: a few small valid frames in both depth formats and
// axis conventions, with and without labels and confidence, encoded without their fingerprint
// (the fuzz target puts it in front). Usage: frame_decoder_fuzz_seeds DIR
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "daemon/lcm/frame_message.h"

namespace {

changemon::RawFrame seedFrame(int variant) {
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

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s DIR\n", argv[0]);
    return 2;
  }
  std::filesystem::create_directories(argv[1]);
  for (int variant = 0; variant < 8; ++variant) {
    changemon::rgbd_frame_t msg = changemon::toFrameMessage(seedFrame(variant));
    std::vector<uint8_t> buf(msg.getEncodedSize());
    msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
    const std::string path = std::string(argv[1]) + "/seed-" + std::to_string(variant);
    FILE* out = std::fopen(path.c_str(), "wb");
    if (!out || std::fwrite(buf.data() + 8, 1, buf.size() - 8, out) != buf.size() - 8) {
      std::fprintf(stderr, "cannot write %s\n", path.c_str());
      return 1;
    }
    std::fclose(out);
  }
  return 0;
}
