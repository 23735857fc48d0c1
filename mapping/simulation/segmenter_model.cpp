#include "mapping/simulation/segmenter_model.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "mapping/simulation/sim_categories.h"
#include "mapping/simulation/sim_random.h"

namespace changemon::sim {

SegmenterNoise SegmenterNoise::clean() {
  SegmenterNoise n;
  n.miss_rate = 0;
  n.tiny_miss_rate = 0;
  n.wrong_class_rate = 0;
  n.split_rate = 0;
  n.boundary_rate = 0;
  n.spurious_per_frame = 0;
  n.stuff_miss_rate = 0;
  return n;
}

namespace {
struct Region {  // pixels of one true object in the frame
  int count = 0;
  int u0 = 1 << 30, v0 = 1 << 30, u1 = -1, v1 = -1;
  double su = 0, sv = 0;
};
}  // namespace

void segmentFrame(const Scene& scene, const std::vector<int32_t>& hit, int w, int h,
                  const SegmenterNoise& noise, std::mt19937_64& rng, std::vector<int32_t>* labels,
                  std::vector<Segment>* segments, SegmentationStats* stats) {
  SegmentationStats st;
  const int n = w * h;
  std::map<int, Region> regions;  // ordered: decisions are drawn in a fixed order
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const int o = hit[v * w + u];
      if (o < 0) continue;
      Region& r = regions[o];
      ++r.count;
      r.u0 = std::min(r.u0, u);
      r.v0 = std::min(r.v0, v);
      r.u1 = std::max(r.u1, u);
      r.v1 = std::max(r.v1, v);
      r.su += u;
      r.sv += v;
    }

  // Segment table under construction: index into `segs`; label image holds index + 1.
  std::vector<Segment> segs;
  std::vector<int> seg_of_object(scene.objects.size(), -1);
  std::vector<int> split_seg(scene.objects.size(), -1);
  std::vector<int> boundary(scene.objects.size(), 0);
  std::map<std::string, int> stuff_seg;
  std::map<std::string, bool> stuff_missed;
  for (const auto& [o, r] : regions) {
    const SimObject& obj = scene.objects[o];
    if (!obj.is_thing) {
      auto it = stuff_seg.find(obj.category);
      if (it == stuff_seg.end()) {
        stuff_missed[obj.category] =
            noise.stuff_miss_rate > 0 && bernoulli(rng, noise.stuff_miss_rate);
        Segment s;
        s.category = obj.category;
        s.category_id = obj.category_id;
        s.is_thing = false;
        s.score = 1.0f;
        segs.push_back(s);
        it = stuff_seg.emplace(obj.category, static_cast<int>(segs.size()) - 1).first;
      }
      if (!stuff_missed[obj.category]) seg_of_object[o] = it->second;
      continue;
    }
    ++st.things_visible;
    const double miss = r.count < noise.tiny_object_pixels
                            ? std::max(noise.miss_rate, noise.tiny_miss_rate)
                            : noise.miss_rate;
    if (miss > 0 && bernoulli(rng, miss)) {
      ++st.things_missed;
      continue;
    }
    Segment s;
    s.category = obj.category;
    s.category_id = obj.category_id;
    s.is_thing = true;
    s.score = noise.boundary_rate > 0 ? static_cast<float>(uniform(rng, 0.6, 0.99)) : 1.0f;
    const auto& confusions = confusionsOf(obj.category);
    if (!confusions.empty() && noise.wrong_class_rate > 0 &&
        bernoulli(rng, noise.wrong_class_rate)) {
      const CategoryInfo& wrong =
          categoryInfo(confusions[uniformInt(rng, 0, static_cast<int>(confusions.size()) - 1)]);
      s.category = wrong.name;
      s.category_id = wrong.category_id;
      ++st.things_wrong_class;
    }
    segs.push_back(s);
    seg_of_object[o] = static_cast<int>(segs.size()) - 1;
    if (r.count >= 40 && noise.split_rate > 0 && bernoulli(rng, noise.split_rate)) {
      segs.push_back(s);
      split_seg[o] = static_cast<int>(segs.size()) - 1;
      ++st.things_split;
    }
    if (noise.boundary_rate > 0 && noise.boundary_max_px > 0 &&
        bernoulli(rng, noise.boundary_rate)) {
      const int px = uniformInt(rng, 1, noise.boundary_max_px);
      boundary[o] = bernoulli(rng, 0.5) ? px : -px;
    }
  }

  // Exact masks, then splits along a random line through the centroid.
  std::vector<int32_t> lab(n, 0);
  for (int i = 0; i < n; ++i)
    if (hit[i] >= 0 && seg_of_object[hit[i]] >= 0) lab[i] = seg_of_object[hit[i]] + 1;
  for (const auto& [o, r] : regions) {
    if (split_seg[o] < 0) continue;
    const double a = uniform(rng, 0, 3.14159265358979), cu = r.su / r.count, cv = r.sv / r.count;
    for (int v = r.v0; v <= r.v1; ++v)
      for (int u = r.u0; u <= r.u1; ++u) {
        const int i = v * w + u;
        if (hit[i] == o && (u - cu) * std::cos(a) + (v - cv) * std::sin(a) > 0)
          lab[i] = split_seg[o] + 1;
      }
  }
  // Boundary errors of things: erosion leaves the rim unlabelled, dilation bleeds over the
  // neighbours. Tested against the exact masks (hit), so object order matters only for overlaps.
  for (const auto& [o, r] : regions) {
    const int b = boundary[o];
    if (b == 0 || seg_of_object[o] < 0) continue;
    const int rad = std::abs(b);
    for (int v = std::max(0, r.v0 - rad); v <= std::min(h - 1, r.v1 + rad); ++v)
      for (int u = std::max(0, r.u0 - rad); u <= std::min(w - 1, r.u1 + rad); ++u) {
        const int i = v * w + u;
        const bool inside = hit[i] == o;
        if (inside == (b > 0)) continue;  // dilation changes outside pixels, erosion inside ones
        bool near = false;
        for (int dv = -rad; dv <= rad && !near; ++dv)
          for (int du = -rad; du <= rad && !near; ++du) {
            const int uu = u + du, vv = v + dv;
            if (uu < 0 || vv < 0 || uu >= w || vv >= h) continue;
            near = (hit[vv * w + uu] == o) != inside;
          }
        if (!near) continue;
        lab[i] = b > 0 ? seg_of_object[o] + 1 : 0;
      }
  }
  // Small spurious detections: a blob of a random thing class.
  if (noise.spurious_per_frame > 0) {
    // Poisson count by inversion.
    const double limit = std::exp(-noise.spurious_per_frame);
    double p = uniform01(rng);
    int count = 0;
    while (p > limit && count < 20) {
      ++count;
      p *= uniform01(rng);
    }
    static const char* kSpuriousClasses[] = {"book",   "bottle",   "cup",   "cell phone",
                                             "remote", "keyboard", "mouse", "laptop"};
    for (int s = 0; s < count; ++s) {
      const CategoryInfo& c = categoryInfo(kSpuriousClasses[uniformInt(rng, 0, 7)]);
      Segment seg;
      seg.category = c.name;
      seg.category_id = c.category_id;
      seg.is_thing = true;
      seg.score = static_cast<float>(uniform(rng, 0.5, 0.7));
      segs.push_back(seg);
      const int id = static_cast<int>(segs.size());
      const int rad = uniformInt(rng, 1, std::max(1, noise.spurious_max_radius_px));
      const int cu = uniformInt(rng, 0, w - 1), cv = uniformInt(rng, 0, h - 1);
      for (int v = std::max(0, cv - rad); v <= std::min(h - 1, cv + rad); ++v)
        for (int u = std::max(0, cu - rad); u <= std::min(w - 1, cu + rad); ++u)
          if ((u - cu) * (u - cu) + (v - cv) * (v - cv) <= rad * rad) lab[v * w + u] = id;
      ++st.spurious;
    }
  }

  // Drop segments no pixel kept (eroded away or overwritten), then give the rest fresh ids:
  // a random base and a random order in every frame, like a per-frame detector.
  std::vector<int> used(segs.size() + 1, 0);
  for (int i = 0; i < n; ++i) used[lab[i]]++;
  std::vector<int> keep;
  for (size_t s = 0; s < segs.size(); ++s)
    if (used[s + 1] > 0) keep.push_back(static_cast<int>(s));
  for (int i = static_cast<int>(keep.size()) - 1; i > 0; --i)
    std::swap(keep[i], keep[uniformInt(rng, 0, i)]);
  const int32_t base = uniformInt(rng, 1, 50000);
  std::vector<int32_t> new_id(segs.size() + 1, 0);
  segments->clear();
  for (size_t k = 0; k < keep.size(); ++k) {
    Segment s = segs[keep[k]];
    s.id = base + static_cast<int32_t>(k);
    new_id[keep[k] + 1] = s.id;
    segments->push_back(s);
  }
  labels->resize(n);
  for (int i = 0; i < n; ++i) (*labels)[i] = new_id[lab[i]];
  if (stats) *stats = st;
}

}  // namespace changemon::sim
