#include "daemon/lcm/frame_message.h"

#include <algorithm>

namespace changemon {

RawFrame toRawFrame(const rgbd_frame_t& msg) {
  RawFrame f;
  f.utime = msg.utime;
  f.rig_id = msg.rig_id;
  f.session_id = msg.session_id;
  f.seq = msg.seq;
  f.depth_camera = {msg.depth_camera.width, msg.depth_camera.height, msg.depth_camera.fx,
                    msg.depth_camera.fy,    msg.depth_camera.cx,     msg.depth_camera.cy};
  std::copy(std::begin(msg.world_T_camera), std::end(msg.world_T_camera), f.world_T_camera.begin());
  f.camera_axes = msg.camera_axes;
  f.depth_format = msg.depth_format;
  f.depth.assign(msg.depth.begin(), msg.depth.end());
  f.confidence.assign(msg.confidence.begin(), msg.confidence.end());
  f.label_width = msg.label_width;
  f.label_height = msg.label_height;
  f.labels.assign(msg.labels.begin(), msg.labels.end());
  f.segments.reserve(msg.segments.size());
  for (const auto& s : msg.segments)
    f.segments.push_back({s.id, s.category_id, s.category, s.is_thing != 0, s.score});
  f.color_format = msg.color_format;
  f.color.assign(msg.color.begin(), msg.color.end());
  return f;
}

rgbd_frame_t toFrameMessage(const RawFrame& f) {
  rgbd_frame_t msg;
  msg.utime = f.utime;
  msg.rig_id = f.rig_id;
  msg.session_id = f.session_id;
  msg.seq = f.seq;
  msg.depth_camera.width = f.depth_camera.width;
  msg.depth_camera.height = f.depth_camera.height;
  msg.depth_camera.fx = f.depth_camera.fx;
  msg.depth_camera.fy = f.depth_camera.fy;
  msg.depth_camera.cx = f.depth_camera.cx;
  msg.depth_camera.cy = f.depth_camera.cy;
  std::copy(f.world_T_camera.begin(), f.world_T_camera.end(), std::begin(msg.world_T_camera));
  msg.camera_axes = f.camera_axes;
  msg.depth_format = f.depth_format;
  msg.depth.assign(f.depth.begin(), f.depth.end());
  msg.depth_nbytes = static_cast<int32_t>(msg.depth.size());
  msg.confidence.assign(f.confidence.begin(), f.confidence.end());
  msg.confidence_nbytes = static_cast<int32_t>(msg.confidence.size());
  msg.label_width = f.label_width;
  msg.label_height = f.label_height;
  msg.labels.assign(f.labels.begin(), f.labels.end());
  msg.labels_nbytes = static_cast<int32_t>(msg.labels.size());
  for (const auto& s : f.segments) {
    segment_t seg;
    seg.id = s.id;
    seg.category_id = s.category_id;
    seg.category = s.category;
    seg.is_thing = s.is_thing;
    seg.score = s.score;
    msg.segments.push_back(seg);
  }
  msg.num_segments = static_cast<int32_t>(msg.segments.size());
  msg.color_format = f.color_format;
  msg.color.assign(f.color.begin(), f.color.end());
  msg.color_nbytes = static_cast<int32_t>(msg.color.size());
  return msg;
}

}  // namespace changemon
