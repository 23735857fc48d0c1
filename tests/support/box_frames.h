#pragma once
// Hand-built DecodedFrames for the mapping tests: axis-aligned boxes ray-cast exactly with a
// pinhole camera (no noise), each visible box one segment with a fresh id per frame.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "mapping/core/frame.h"
#include "mapping/core/mapping_config.h"

namespace changemon::test {

struct Box {
  Eigen::Vector3d min, max;
  std::string category;
  bool is_thing = true;
  bool labelled = true;  // false: the segmenter misses it (pixels unlabelled)
};

// A map that keeps every pixel and confirms an instance at its first frame: box scenes are
// exact, so the tests see the association itself, not the confirmation thresholds.
inline MappingConfig everyPixelConfig() {
  MappingConfig c;
  c.n_sample = 0;
  c.n_discard = 0;
  c.min_frames = 1;
  c.resolution = 0.02;
  return c;
}

// A 2 m square table top at 0.7 m: the stuff surface the test objects stand on.
inline Box tableBox() {
  return {Eigen::Vector3d(-1, -1, 0), Eigen::Vector3d(1, 1, 0.7), "table", false};
}

// Camera at `eye` looking at `target`, world z up, OpenCV axes (x right, y down, z forward).
inline Eigen::Isometry3d lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  if (std::abs(z.dot(up)) > 0.99) up = Eigen::Vector3d::UnitY();
  const Eigen::Vector3d x = z.cross(up).normalized();  // right
  const Eigen::Vector3d y = z.cross(x);                // down
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear().col(0) = x;
  t.linear().col(1) = y;
  t.linear().col(2) = z;
  t.translation() = eye;
  return t;
}

// Camera 0.8 m in front of the scene (at x = -0.8), jittered a little per frame.
inline Eigen::Isometry3d frontView(int i, double target_y = 0.0) {
  const Eigen::Vector3d eye(-0.8, 0.05 * std::sin(i * 1.3), 1.0 + 0.03 * std::cos(i * 0.7));
  return lookAt(eye, Eigen::Vector3d(0, target_y, 0.8));
}

inline bool rayBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Box& b, double* t) {
  double t0 = 0, t1 = std::numeric_limits<double>::max();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (o[a] < b.min[a] || o[a] > b.max[a]) return false;
      continue;
    }
    double ta = (b.min[a] - o[a]) / d[a], tb = (b.max[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  *t = t0;
  return t0 > 0;
}

// Renders the boxes; segment ids start at first_segment_id (fresh per frame when varied), and
// the segment table lists visible labelled boxes in reverse order so indices differ too.
inline DecodedFrame renderBoxes(const std::vector<Box>& boxes, const Eigen::Isometry3d& pose,
                                int64_t seq, int64_t utime, const std::string& session = "t0",
                                int width = 64, int height = 48, double fx = 53.0,
                                int first_segment_id = 1) {
  DecodedFrame f;
  f.utime = utime;
  f.seq = seq;
  f.rig_id = "rig";
  f.session_id = session;
  f.camera.width = width;
  f.camera.height = height;
  f.camera.fx = f.camera.fy = fx;
  f.camera.cx = (width - 1) / 2.0;
  f.camera.cy = (height - 1) / 2.0;
  f.world_T_camera = pose;
  const size_t n = size_t(width) * size_t(height);
  f.depth_m.assign(n, 0.f);
  f.confidence.assign(n, kConfidenceHigh);
  f.segment_index.assign(n, -1);
  std::vector<int> hit_box(n, -1);
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      const Eigen::Vector3d dir_cam((u - f.camera.cx) / fx, (v - f.camera.cy) / fx, 1.0);
      const Eigen::Vector3d dir = pose.linear() * dir_cam;
      double best = std::numeric_limits<double>::max();
      int best_box = -1;
      for (size_t b = 0; b < boxes.size(); ++b) {
        double t;
        if (rayBox(pose.translation(), dir, boxes[b], &t) && t < best) {
          best = t;
          best_box = int(b);
        }
      }
      if (best_box < 0) continue;
      const size_t i = size_t(v) * size_t(width) + size_t(u);
      f.depth_m[i] = float(best);  // dir_cam has z = 1, so t is the z depth
      hit_box[i] = best_box;
    }
  std::vector<int> seg_of_box(boxes.size(), -1);
  std::vector<int> visible;
  for (size_t i = 0; i < n; ++i)
    if (hit_box[i] >= 0 && boxes[size_t(hit_box[i])].labelled &&
        std::find(visible.begin(), visible.end(), hit_box[i]) == visible.end())
      visible.push_back(hit_box[i]);
  std::reverse(visible.begin(), visible.end());
  for (int b : visible) {
    Segment s;
    s.id = first_segment_id + int(f.segments.size());
    s.category = boxes[size_t(b)].category;
    s.is_thing = boxes[size_t(b)].is_thing;
    seg_of_box[size_t(b)] = int(f.segments.size());
    f.segments.push_back(s);
  }
  for (size_t i = 0; i < n; ++i)
    if (hit_box[i] >= 0) f.segment_index[i] = int16_t(seg_of_box[size_t(hit_box[i])]);
  return f;
}

// The i-th frame of the front view (frontView(i)) at 128 x 96 px, fx 106: seq and utime follow
// i, and segment ids start at 100 i + 1, so no id carries over from one frame to the next.
inline DecodedFrame frontFrame(const std::vector<Box>& boxes, int i) {
  return renderBoxes(boxes, frontView(i), i, 1000 * i, "t0", 128, 96, 106.0, 100 * i + 1);
}

// The index of the frame's first segment of `category`, -1 if none.
inline int firstSegmentOf(const DecodedFrame& f, const std::string& category) {
  for (size_t s = 0; s < f.segments.size(); ++s)
    if (f.segments[s].category == category) return int(s);
  return -1;
}

// The frame with every pixel of `category` in that category's first segment (the others keep no
// pixel): one mask over objects the segmenter should have told apart.
inline DecodedFrame oneSegmentFor(DecodedFrame f, const std::string& category) {
  const int first = firstSegmentOf(f, category);
  for (int16_t& s : f.segment_index)
    if (s >= 0 && f.segments[size_t(s)].category == category) s = int16_t(first);
  return f;
}

}  // namespace changemon::test
