#include "mapping/simulation/visibility.h"

#include <algorithm>
#include <cmath>

namespace changemon::sim {

std::vector<SurfacePoint> sampleExposedSurface(const Scene& scene, int index,
                                               const VisibilityOptions& options) {
  const SimObject& o = scene.objects[index];
  double area = 0;
  for (const auto& p : o.parts) area += p.surfaceArea();
  double spacing = options.sample_spacing_m;
  if (area / (spacing * spacing) > options.max_points)
    spacing = std::sqrt(area / options.max_points);
  std::vector<SurfacePoint> all, exposed;
  for (const auto& p : o.parts) p.sampleSurface(spacing, &all);
  for (const auto& s : all) {
    const Eigen::Vector3d probe = s.position + options.contact_offset_m * s.normal;
    // Inside another part of the same object (lid on the base) or inside anything else.
    bool hidden = scene.occupied(probe, index);
    for (const auto& p : o.parts)
      if (!hidden && p.contains(probe)) hidden = true;
    if (!hidden) exposed.push_back(s);
  }
  return exposed;
}

void VisibilityAccumulator::addObject(int32_t gt_id, std::vector<SurfacePoint> points,
                                      bool present) {
  Tracked t;
  t.gt_id = gt_id;
  t.present = present;
  Eigen::AlignedBox3d box;
  for (const auto& p : points) box.extend(p.position);
  t.centre =
      points.empty() ? Eigen::Vector3d(Eigen::Vector3d::Zero()) : Eigen::Vector3d(box.center());
  t.radius = points.empty() ? 0.0 : 0.5 * box.diagonal().norm();
  t.seen.assign(points.size(), 0);
  t.points = std::move(points);
  objects_.push_back(std::move(t));
}

void VisibilityAccumulator::addFrame(int32_t frame_index, int64_t utime, const CameraIntrinsics& k,
                                     const Eigen::Isometry3d& world_T_camera,
                                     const std::vector<float>& depth,
                                     const std::vector<uint8_t>& usable) {
  const Eigen::Matrix3d Rt = world_T_camera.linear().transpose();
  const Eigen::Vector3d eye = world_T_camera.translation();
  const int w = k.width, h = k.height;
  // Frustum half-angles with a margin, for culling whole objects by their bounding sphere.
  const double tan_x = std::max(k.cx + 1, w - k.cx) / k.fx,
               tan_y = std::max(k.cy + 1, h - k.cy) / k.fy;
  for (Tracked& t : objects_) {
    if (t.points.empty()) continue;
    const Eigen::Vector3d c = Rt * (t.centre - eye);
    if (c.z() < -t.radius) continue;
    if (std::abs(c.x()) - t.radius > tan_x * std::max(0.0, c.z()) + t.radius) continue;
    if (std::abs(c.y()) - t.radius > tan_y * std::max(0.0, c.z()) + t.radius) continue;
    int frame_hits = 0;
    for (size_t i = 0; i < t.points.size(); ++i) {
      const SurfacePoint& s = t.points[i];
      if (s.normal.dot(eye - s.position) <= 0) continue;  // faces away
      const Eigen::Vector3d p = Rt * (s.position - eye);
      if (p.z() <= 1e-3) continue;
      const int u = static_cast<int>(std::lround(k.fx * p.x() / p.z() + k.cx));
      const int v = static_cast<int>(std::lround(k.fy * p.y() / p.z() + k.cy));
      if (u < 0 || v < 0 || u >= w || v >= h) continue;
      const int pix = v * w + u;
      if (!usable.empty() && !usable[pix]) continue;
      const double d = depth[pix];
      if (d <= 0) continue;
      // Neighbouring pixel rays hit the surface up to a pixel footprint away from the point.
      const double tol = options_.depth_tolerance_m + 2.0 * p.z() / k.fx;
      const bool ok = t.present ? std::abs(d - p.z()) <= tol : d >= p.z() - tol;
      if (!ok) continue;
      ++frame_hits;
      if (!t.seen[i]) {
        t.seen[i] = 1;
        ++t.seen_count;
      }
    }
    const double need = std::max<double>(options_.first_observed_min_points,
                                         options_.first_observed_min_share * t.points.size());
    if (t.vis.first_frame < 0 && frame_hits >= std::min<double>(need, t.points.size())) {
      t.vis.first_frame = frame_index;
      t.vis.first_utime = utime;
    }
    t.vis.visible_fraction = static_cast<double>(t.seen_count) / t.points.size();
  }
}

ObjectVisibility VisibilityAccumulator::result(int32_t gt_id) const {
  for (const Tracked& t : objects_)
    if (t.gt_id == gt_id) return t.vis;
  return {};
}

}  // namespace changemon::sim
