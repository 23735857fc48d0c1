#include "mapping/integration/segment_owners.h"

#include <algorithm>
#include <cmath>

#include "mapping/core/frame_decoder.h"

namespace changemon {

void assignSegmentOwners(const DecodedFrame& frame, const InstanceRegistry& registry,
                         const std::vector<uint8_t>& wanted, const SegmentOwnerParams& params,
                         std::vector<uint32_t>* owners) {
  const size_t n_seg = frame.segments.size();
  const int w = frame.width(), h = frame.height();
  const size_t n = size_t(w) * size_t(h);
  if (owners->size() != n_seg || wanted.size() != n_seg || frame.segment_index.size() != n ||
      frame.depth_m.size() != n)
    return;
  // Pixels of each segment that needs an owner, in image order.
  std::vector<std::vector<uint32_t>> pixels(n_seg);
  bool any = false;
  for (size_t s = 0; s < n_seg; ++s) any |= wanted[s] && (*owners)[s] == 0;
  if (!any) return;
  for (size_t i = 0; i < n; ++i) {
    const int s = frame.segment_index[i];
    if (s >= 0 && size_t(s) < n_seg && wanted[size_t(s)] && (*owners)[size_t(s)] == 0)
      pixels[size_t(s)].push_back(uint32_t(i));
  }
  std::vector<std::pair<uint32_t, int>> hits;  // (root, pixels), few entries
  for (size_t s = 0; s < n_seg; ++s) {
    const auto& px = pixels[s];
    if (px.empty()) continue;
    const int cls = registry.findCategory(frame.segments[s].category);
    if (cls < 0) continue;
    hits.clear();
    int total = 0;
    const size_t take = std::min(px.size(), size_t(std::max(1, params.max_pixels)));
    for (size_t k = 0; k < take; ++k) {
      const uint32_t i = px[k * px.size() / take];
      const float d = frame.depth_m[i];
      if (!(d >= params.min_range && d <= params.max_range)) continue;
      const Eigen::Vector3d p =
          frame.world_T_camera *
          pixelToCamera(frame.camera, double(i % uint32_t(w)), double(i / uint32_t(w)), double(d));
      octomap::OcTreeKey key;
      if (!registry.keyOf(p, &key)) continue;
      const uint32_t owner = registry.instanceAt(key);
      if (owner == 0) continue;
      const InstanceRecord* rec = registry.instance(owner);
      if (!rec || rec->class_id != cls) continue;
      ++total;
      auto it = std::find_if(hits.begin(), hits.end(),
                             [&](const std::pair<uint32_t, int>& e) { return e.first == owner; });
      if (it == hits.end())
        hits.emplace_back(owner, 1);
      else
        ++it->second;
    }
    if (hits.empty()) continue;
    // Most pixels, then the older id: deterministic.
    const auto best =
        std::max_element(hits.begin(), hits.end(),
                         [](const std::pair<uint32_t, int>& a, const std::pair<uint32_t, int>& b) {
                           return a.second != b.second ? a.second < b.second : a.first > b.first;
                         });
    if (best->second >= params.min_hits && best->second >= params.min_share * total)
      (*owners)[s] = best->first;
  }
}

}  // namespace changemon
