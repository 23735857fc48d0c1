// Round trip of the frame message through LCM encoding and the RawFrame conversion.
#include <gtest/gtest.h>

#include "daemon/lcm/frame_message.h"

namespace changemon {
namespace {

TEST(FrameMessage, RoundTripsEveryField) {
  RawFrame f;
  f.utime = 1234567;
  f.rig_id = "rig-a";
  f.session_id = "t1";
  f.seq = 42;
  f.depth_camera = {4, 3, 212.5, 212.25, 1.5, 1.25};
  for (int i = 0; i < 16; ++i) f.world_T_camera[i] = i * 0.5;
  f.camera_axes = 1;
  f.depth_format = 1;
  f.depth = std::vector<uint8_t>(24, 7);
  f.confidence = std::vector<uint8_t>(12, 2);
  f.label_width = 8;
  f.label_height = 6;
  f.labels = std::vector<uint8_t>(8 * 6 * 4, 1);
  f.segments = {{5, 73, "book", true, 0.75f}, {9, 120, "wall", false, 1.0f}};
  f.color_format = "jpeg";
  f.color = {0xff, 0xd8, 0xff};

  rgbd_frame_t msg = toFrameMessage(f);
  std::vector<uint8_t> buf(msg.getEncodedSize());
  ASSERT_EQ(msg.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  rgbd_frame_t back;
  ASSERT_EQ(back.decode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  RawFrame g = toRawFrame(back);

  EXPECT_EQ(g.utime, f.utime);
  EXPECT_EQ(g.rig_id, f.rig_id);
  EXPECT_EQ(g.session_id, f.session_id);
  EXPECT_EQ(g.seq, f.seq);
  EXPECT_EQ(g.depth_camera.width, 4);
  EXPECT_DOUBLE_EQ(g.depth_camera.fy, 212.25);
  EXPECT_EQ(g.world_T_camera, f.world_T_camera);
  EXPECT_EQ(g.camera_axes, 1);
  EXPECT_EQ(g.depth_format, 1);
  EXPECT_EQ(g.depth, f.depth);
  EXPECT_EQ(g.confidence, f.confidence);
  EXPECT_EQ(g.label_width, 8);
  EXPECT_EQ(g.labels, f.labels);
  ASSERT_EQ(g.segments.size(), 2u);
  EXPECT_EQ(g.segments[0].category, "book");
  EXPECT_TRUE(g.segments[0].is_thing);
  EXPECT_FALSE(g.segments[1].is_thing);
  EXPECT_FLOAT_EQ(g.segments[0].score, 0.75f);
  EXPECT_EQ(g.color_format, "jpeg");
  EXPECT_EQ(g.color, f.color);
}

}  // namespace
}  // namespace changemon
