#include "mapping/integration/rendered_overlap.h"

#include <algorithm>
#include <cmath>

#include "mapping/core/view_frustum.h"

namespace changemon {

Eigen::AlignedBox3d renderedOverlapRegion(const DecodedFrame& frame,
                                          const RenderedOverlapParams& params) {
  // A voxel counts as visible up to the depth max_range plus the tolerance there.
  const double far_z =
      params.max_range + params.depth_tolerance + params.depth_tolerance_rel * params.max_range;
  // A centimetre of slack for the voxel centres' float arithmetic.
  return frustumBounds(frame.camera, frame.world_T_camera, far_z, 0.01);
}

void renderedOverlaps(const DecodedFrame& frame, const InstanceRegistry& registry,
                      const std::vector<uint8_t>& wanted_class, const RenderedOverlapParams& params,
                      std::vector<RenderedOverlap>* out, const std::vector<uint32_t>* candidates) {
  out->clear();
  const int w = frame.width(), h = frame.height();
  const size_t n = size_t(w) * size_t(h);
  if (w <= 0 || h <= 0 || frame.depth_m.size() != n) return;
  const bool has_labels = frame.segment_index.size() == n;
  const CameraIntrinsics& k = frame.camera;
  // camera_T_world, in float: the footprint voxels are centimetres apart.
  const Eigen::Matrix3f rt = frame.world_T_camera.linear().transpose().cast<float>();
  const Eigen::Vector3f tt = -(rt * frame.world_T_camera.translation().cast<float>());
  const float fx = float(k.fx), fy = float(k.fy), cx = float(k.cx), cy = float(k.cy);
  const float rmin = float(params.min_range), rmax = float(params.max_range);
  const float tol0 = float(params.depth_tolerance), tol_rel = float(params.depth_tolerance_rel);
  const double res = registry.resolution();
  std::vector<std::pair<int16_t, int>> hits;  // (segment, hits) of one instance, few entries

  const auto visit = [&](uint32_t root, const InstanceRecord& rec) {
    if (rec.class_id >= wanted_class.size() || !wanted_class[rec.class_id] || rec.footprint.empty())
      return;
    // Cull by the key box: every corner behind the near plane or beyond the far one, or all
    // (in front of the camera) off one side of the image.
    {
      const Eigen::AlignedBox3d key_box = registry.keyBoundsBox(rec);
      bool all_near = true, all_far = true, all_in_front = true;
      bool left = true, right = true, top = true, bottom = true;
      for (int c = 0; c < 8; ++c) {
        const Eigen::Vector3f p =
            rt * key_box.corner(Eigen::AlignedBox3d::CornerType(c)).cast<float>() + tt;
        all_near = all_near && p.z() < rmin;
        all_far = all_far && p.z() > rmax + tol0 + tol_rel * rmax;
        if (p.z() <= 1e-3f) {
          all_in_front = false;
          continue;
        }
        const float u = fx * p.x() / p.z() + cx, v = fy * p.y() / p.z() + cy;
        left = left && u < 0;
        right = right && u > float(w);
        top = top && v < 0;
        bottom = bottom && v > float(h);
      }
      if (all_near || all_far || (all_in_front && (left || right || top || bottom))) return;
    }
    hits.clear();
    int visible = 0;
    for (const auto& key : rec.footprint) {
      const Eigen::Vector3f c((float(key[0]) - 32768.0f + 0.5f) * float(res),
                              (float(key[1]) - 32768.0f + 0.5f) * float(res),
                              (float(key[2]) - 32768.0f + 0.5f) * float(res));
      const Eigen::Vector3f p = rt * c + tt;
      if (p.z() < rmin) continue;
      // Pixel u holds the ray (u - cx) / fx (as the back-projection uses it): nearest pixel.
      const float uf = fx * p.x() / p.z() + cx, vf = fy * p.y() / p.z() + cy;
      if (!(uf > -0.5f && vf > -0.5f && uf < float(w) - 0.5f && vf < float(h) - 0.5f)) continue;
      const size_t i = size_t(std::lround(vf)) * size_t(w) + size_t(std::lround(uf));
      const float d = frame.depth_m[i];
      if (!(d >= rmin && d <= rmax)) continue;
      if (std::fabs(p.z() - d) > tol0 + tol_rel * d) continue;  // occluded, or not there
      ++visible;
      const int16_t s = has_labels ? frame.segment_index[i] : int16_t(-1);
      if (s < 0) continue;
      auto it = std::find_if(hits.begin(), hits.end(),
                             [&](const std::pair<int16_t, int>& e) { return e.first == s; });
      if (it == hits.end())
        hits.emplace_back(s, 1);
      else
        ++it->second;
    }
    if (visible == 0) return;
    std::sort(hits.begin(), hits.end());
    for (const auto& [s, count] : hits) out->push_back({root, s, count, visible});
  };
  if (!candidates) {
    for (const auto& [root, rec] : registry.records()) visit(root, rec);
    return;
  }
  for (uint32_t root : *candidates) {
    auto it = registry.records().find(root);
    if (it != registry.records().end()) visit(root, it->second);
  }
}

}  // namespace changemon
