#include "mapping/integration/labelled_map.h"

#include "mapping/core/fresh_space.h"
#include "mapping/core/label_seam.h"
#include "mapping/core/occlusion_edge.h"
#include "mapping/integration/rendered_overlap.h"

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <numeric>
#include <random>

namespace changemon {

namespace {

using Clock = std::chrono::steady_clock;  // stage timing only, never in decisions
int64_t micros(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration_cast<std::chrono::microseconds>(b - a).count();
}

uint64_t fnv1a(const std::string& s) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}
uint64_t mix(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Top bit of a point's 16-bit segment tag in codes_: the point lies on a same-class seam
// (label_seam.h) and casts no vote on its voxel's label.
constexpr uint16_t kNoLabelVote = 0x8000;

// Inverse of the bit spreading in mortonCode().
inline uint16_t compact3(uint64_t v) {
  v &= 0x9249249249249249ull;
  v = (v | (v >> 2)) & 0x30C30C30C30C30C3ull;
  v = (v | (v >> 4)) & 0xF00F00F00F00F00Full;
  v = (v | (v >> 8)) & 0x00FF0000FF0000FFull;
  v = (v | (v >> 16)) & 0x00FF00000000FFFFull;
  v = (v | (v >> 32)) & 0xFFFFull;
  return static_cast<uint16_t>(v);
}
inline octomap::OcTreeKey keyFromMorton(uint64_t m) {
  return octomap::OcTreeKey(compact3(m), compact3(m >> 1), compact3(m >> 2));
}

// LSD radix sort of 64-bit codes with 11-bit digits; digits that are the same in every code
// (the high bits of nearby keys) are skipped.
void radixSort(std::vector<uint64_t>& a, std::vector<uint64_t>& tmp) {
  constexpr int kBits = 11, kPasses = 6, kBuckets = 1 << kBits;
  const size_t n = a.size();
  if (n < 2) return;
  static thread_local std::vector<uint32_t> hist;
  hist.assign(size_t(kPasses) * kBuckets, 0);
  for (uint64_t x : a)
    for (int p = 0; p < kPasses; ++p)
      ++hist[size_t(p) * kBuckets + ((x >> (p * kBits)) & (kBuckets - 1))];
  tmp.resize(n);
  for (int p = 0; p < kPasses; ++p) {
    uint32_t* h = &hist[size_t(p) * kBuckets];
    const uint64_t digit0 = (a[0] >> (p * kBits)) & (kBuckets - 1);
    if (h[digit0] == n) continue;  // all codes share this digit
    uint32_t sum = 0;
    for (int b = 0; b < kBuckets; ++b) {
      const uint32_t c = h[b];
      h[b] = sum;
      sum += c;
    }
    for (uint64_t x : a) tmp[h[(x >> (p * kBits)) & (kBuckets - 1)]++] = x;
    a.swap(tmp);
  }
}

}  // namespace

ViewHistoryParams LabelledMap::viewHistoryParams(const MappingConfig& c) {
  ViewHistoryParams p;
  p.capacity = size_t(std::max(1, c.keyframe_capacity));
  p.min_translation = c.keyframe_min_translation;
  p.min_rotation_deg = c.keyframe_min_rotation_deg;
  p.max_interval_frames = c.keyframe_max_interval_frames;
  p.min_confidence = c.min_confidence;
  p.min_range = c.min_range;
  p.max_range = c.max_range;
  return p;
}

RegistryParams LabelledMap::registryParams(const MappingConfig& c) {
  RegistryParams p;
  p.n_discard = c.n_discard;
  p.min_frames = c.min_frames;
  p.sample_size = uint32_t(std::max(1, c.instance_sample_size));
  p.consistent_points_share = c.confirm_consistent_points_share;
  p.consistent_frames_share = c.confirm_consistent_frames_share;
  p.fresh_points_share = c.confirm_fresh_points_share;
  p.apart_frames = c.confirm_apart_frames;
  p.apart_points_share = c.confirm_apart_points_share;
  p.apart_max_inside = c.confirm_apart_max_inside;
  p.apart_stray_voxels = c.confirm_apart_stray_voxels;
  p.apart_large_frames = c.confirm_apart_large_frames;
  p.apart_large_points_share = c.confirm_apart_large_points_share;
  return p;
}

SessionAlignerParams LabelledMap::alignerParams(const MappingConfig& c) {
  SessionAlignerParams p;
  p.enabled = c.registration_points > 0;
  p.max_points = std::max(1, c.registration_points);
  p.full_frames = c.registration_full_frames;
  p.every_frames = c.registration_every_frames;
  p.max_distance = c.registration_max_distance;
  p.settle_step = c.registration_settle_step;
  p.settle_frames = c.registration_settle_frames;
  p.min_range = c.min_range;
  p.max_range = c.max_range;
  p.min_confidence = c.min_confidence;
  return p;
}

RenderedOverlapParams LabelledMap::renderedOverlapParams(const MappingConfig& c) {
  RenderedOverlapParams p;
  p.min_range = c.min_range;
  p.max_range = c.max_range;
  p.min_share = c.association_rendered_share;
  return p;
}

SegmentOwnerParams LabelledMap::segmentOwnerParams(const MappingConfig& c) {
  SegmentOwnerParams p;
  p.min_range = c.min_range;
  p.max_range = c.max_range;
  return p;
}

LabelledMap::LabelledMap(const MappingConfig& config)
    : config_(config),
      tree_(std::make_unique<LabelledOcTree>(config.resolution)),
      registry_(config.resolution, registryParams(config)),
      views_(viewHistoryParams(config)),
      aligner_(alignerParams(config)),
      owner_params_(segmentOwnerParams(config)),
      render_params_(renderedOverlapParams(config)) {
  tree_->setLabelWeightCap(uint16_t(std::clamp(config.label_weight_cap, 1, 65535)));
}

LabelledMap::LabelledMap(const MappingConfig& config, std::unique_ptr<LabelledOcTree> tree,
                         InstanceRegistry registry, ViewHistory views)
    : config_(config),
      tree_(std::move(tree)),
      registry_(std::move(registry)),
      views_(std::move(views)),
      aligner_(alignerParams(config)),
      owner_params_(segmentOwnerParams(config)),
      render_params_(renderedOverlapParams(config)) {
  registry_.setParams(registryParams(config));
  tree_->setLabelWeightCap(uint16_t(std::clamp(config.label_weight_cap, 1, 65535)));
}

void LabelledMap::selectPixels(const DecodedFrame& frame) {
  const size_t n = size_t(frame.width()) * size_t(frame.height());
  const float rmin = float(config_.min_range), rmax = float(config_.max_range);
  const bool has_conf = frame.confidence.size() == n;
  const uint8_t min_conf = uint8_t(std::clamp(config_.min_confidence, 0, 255));
  auto& out = config_.n_sample > 0 ? valid_ : pixels_;
  out.clear();
  for (size_t i = 0; i < n; ++i) {
    const float d = frame.depth_m[i];
    if (d >= rmin && d <= rmax && (!has_conf || frame.confidence[i] >= min_conf))
      out.push_back(uint32_t(i));
  }
  if (config_.n_sample <= 0) return;
  // With replacement, as the paper draws; seeded by the frame so replays repeat.
  pixels_.clear();
  if (valid_.empty()) return;
  std::mt19937_64 rng(mix(fnv1a(frame.rig_id) ^ mix(uint64_t(frame.seq) * 0x9E3779B97F4A7C15ull) ^
                          mix(uint64_t(frame.utime))));
  const unsigned __int128 m = valid_.size();
  for (int k = 0; k < config_.n_sample; ++k)
    pixels_.push_back(valid_[size_t((static_cast<unsigned __int128>(rng()) * m) >> 64)]);
}

void LabelledMap::backProject(const DecodedFrame& frame) {
  const int w = frame.width(), h = frame.height();
  const CameraIntrinsics& k = frame.camera;
  if (ray_camera_.width != k.width || ray_camera_.height != k.height || ray_camera_.fx != k.fx ||
      ray_camera_.fy != k.fy || ray_camera_.cx != k.cx || ray_camera_.cy != k.cy) {
    ray_x_.resize(size_t(w));
    ray_y_.resize(size_t(h));
    for (int u = 0; u < w; ++u) ray_x_[size_t(u)] = float((u - k.cx) / k.fx);
    for (int v = 0; v < h; ++v) ray_y_[size_t(v)] = float((v - k.cy) / k.fy);
    ray_camera_ = k;
  }
  const Eigen::Matrix3f r = frame.world_T_camera.linear().cast<float>();
  const Eigen::Vector3f t = frame.world_T_camera.translation().cast<float>();
  const double inv_res = 1.0 / config_.resolution;
  const bool has_labels = frame.segment_index.size() == size_t(w) * size_t(h);
  OcclusionEdgeParams guard;
  guard.radius_px = config_.label_edge_guard_px;
  const int seam_px = config_.label_seam_guard_px;
  points_.clear();
  codes_.clear();
  points_.reserve(pixels_.size());
  codes_.reserve(pixels_.size());
  for (uint32_t i : pixels_) {
    const int u = int(i % uint32_t(w)), v = int(i / uint32_t(w));
    const float d = frame.depth_m[i];
    const Eigen::Vector3f p =
        r * Eigen::Vector3f(ray_x_[size_t(u)] * d, ray_y_[size_t(v)] * d, d) + t;
    // OctoMap's coordToKey: floor(x / resolution) + 32768, within the 16-bit key range.
    const double kx = std::floor(p.x() * inv_res) + 32768.0,
                 ky = std::floor(p.y() * inv_res) + 32768.0,
                 kz = std::floor(p.z() * inv_res) + 32768.0;
    if (!(kx >= 0 && kx < 65536 && ky >= 0 && ky < 65536 && kz >= 0 && kz < 65536)) continue;
    int16_t s = has_labels ? frame.segment_index[i] : int16_t(-1);
    if (s >= kNoLabelVote - 1) s = -1;  // the tag's top bit is the no-vote flag
    if (s >= 0 && guard.radius_px > 0 && frame.segments[size_t(s)].is_thing &&
        bleedsOverOcclusionEdge(frame.depth_m, frame.segment_index, w, h, u, v, guard))
      s = -1;
    uint64_t tag = uint64_t(uint16_t(s + 1));
    if (s >= 0 && seam_px > 0 && frame.segments[size_t(s)].is_thing &&
        onSameClassSeam(frame.segment_index, frame.segments, w, h, u, v, seam_px))
      tag |= kNoLabelVote;
    const octomap::OcTreeKey key(static_cast<uint16_t>(kx), static_cast<uint16_t>(ky),
                                 static_cast<uint16_t>(kz));
    codes_.push_back((mortonCode(key) << 16) | tag);
    points_.push_back({p, s});
  }
}

void LabelledMap::sortAndGroup(const DecodedFrame& frame) {
  radixSort(codes_, codes_tmp_);
  const size_t n_seg = frame.segments.size();
  segment_voxels_.resize(n_seg);
  for (auto& v : segment_voxels_) v.clear();
  segment_points_.assign(n_seg, 0);
  voxels_.clear();
  voxel_segment_.clear();
  size_t i = 0;
  const size_t n = codes_.size();
  while (i < n) {
    const uint64_t morton = codes_[i] >> 16;
    const uint32_t voxel = uint32_t(voxels_.size());
    int16_t best = -1;
    size_t best_count = 0;
    while (i < n && (codes_[i] >> 16) == morton) {
      const uint16_t code_tag = uint16_t(codes_[i] & 0xFFFF);
      const bool votes = (code_tag & kNoLabelVote) == 0;
      const uint16_t tag = code_tag & uint16_t(kNoLabelVote - 1);
      size_t j = i;
      while (j < n && codes_[j] == codes_[i]) ++j;
      if (tag > 0 && size_t(tag - 1) < n_seg) {
        const int16_t s = int16_t(tag - 1);
        // A segment's seam points of this voxel sort after its other points: list it once.
        auto& seg_vox = segment_voxels_[size_t(s)];
        if (seg_vox.empty() || seg_vox.back() != voxel) seg_vox.push_back(voxel);
        segment_points_[size_t(s)] += int64_t(j - i);
        if (votes && j - i > best_count) {
          best = s;
          best_count = j - i;
        }
      }
      i = j;
    }
    VoxelObservation obs;
    obs.morton = morton;
    obs.key = keyFromMorton(morton);
    voxels_.push_back(obs);
    voxel_segment_.push_back(best);
  }
}

uint32_t LabelledMap::splitInstance(uint32_t id, const std::vector<octomap::OcTreeKey>& keys) {
  const uint32_t part = registry_.splitOff(id, keys);
  if (part == 0) return 0;
  // The voxels the registry moved are the new record's footprint; the tree's nodes keep their
  // class and label weight and take the new id.
  for (const octomap::OcTreeKey& key : registry_.instance(part)->footprint)
    if (LabelledOcTreeNode* node = tree_->search(key))
      node->setLabel(node->classId(), part, node->labelWeight());
  return part;
}

void LabelledMap::confirmOnFreshSpace(const DecodedFrame& frame) {
  std::vector<uint32_t> asked;
  std::vector<octomap::OcTreeKey> keys;
  std::vector<Eigen::Vector3d> centres;
  for (uint32_t seen : segment_instance_) {
    if (seen == 0 || !registry_.awaitsFreshSpace(seen)) continue;
    const uint32_t id = registry_.find(seen);
    if (std::find(asked.begin(), asked.end(), id) != asked.end()) continue;
    asked.push_back(id);
    const InstanceRecord& r = *registry_.instance(id);
    // In key order: the voxels asked about (a stride beyond 64) then depend on where the
    // footprint is, not on the order its voxels were relabelled in.
    keys.assign(r.footprint.begin(), r.footprint.end());
    std::sort(keys.begin(), keys.end(),
              [](const octomap::OcTreeKey& a, const octomap::OcTreeKey& b) {
                return packKey(a) < packKey(b);
              });
    centres.clear();
    for (const octomap::OcTreeKey& k : keys) centres.push_back(registry_.voxelCenter(k));
    if (earlierSessionsSawEmpty(views_, centres, registry_.category(r.class_id).name, frame.utime,
                                r.first_session)
            .fresh)
      registry_.setState(id, InstanceState::kPresent);
  }
}

std::vector<uint32_t> LabelledMap::finishPass() {
  std::vector<uint32_t> confirmed;
  for (const auto& [rig, session] : pass_of_rig_) {
    const std::vector<uint32_t> ids = registry_.confirmApartAtPassEnd(session);
    confirmed.insert(confirmed.end(), ids.begin(), ids.end());
  }
  // Restored and given no frame yet: the pass it was saved in.
  if (pass_of_rig_.empty()) {
    const std::string session = restoredPass();
    if (!session.empty()) confirmed = registry_.confirmApartAtPassEnd(session);
  }
  std::sort(confirmed.begin(), confirmed.end());
  confirmed_at_pass_end_.insert(confirmed_at_pass_end_.end(), confirmed.begin(), confirmed.end());
  return confirmed;
}

std::vector<uint32_t> LabelledMap::takeConfirmedAtPassEnd() {
  std::vector<uint32_t> ids;
  ids.swap(confirmed_at_pass_end_);
  std::sort(ids.begin(), ids.end());
  return ids;
}

std::string LabelledMap::restoredPass() const {
  std::string session;
  int64_t newest = INT64_MIN;
  for (const auto& [id, r] : registry_.records())
    if (r.last_seen_utime > newest && !r.last_session.empty()) {
      newest = r.last_seen_utime;
      session = r.last_session;
    }
  return session;
}

std::string& LabelledMap::passOf(const std::string& rig) {
  auto it = pass_of_rig_.find(rig);
  if (it != pass_of_rig_.end()) return it->second;
  // The first rig of a restored map continues the pass it was saved in.
  const std::string session = pass_of_rig_.empty() ? restoredPass() : std::string();
  return pass_of_rig_.emplace(rig, session).first->second;
}

IntegrationResult LabelledMap::integrate(const DecodedFrame& frame) {
  IntegrationResult result;
  const auto t0 = Clock::now();
  const size_t n = size_t(frame.width()) * size_t(frame.height());
  if (frame.width() <= 0 || frame.height() <= 0 || frame.depth_m.size() != n) return result;
  std::string& pass = passOf(frame.rig_id);
  if (frame.session_id != pass) {
    if (!pass.empty()) {
      const std::vector<uint32_t> ids = registry_.confirmApartAtPassEnd(pass);
      confirmed_at_pass_end_.insert(confirmed_at_pass_end_.end(), ids.begin(), ids.end());
      result.confirmed_at_pass_end = ids.size();
    }
    pass = frame.session_id;
  }
  const auto t_pass = Clock::now();  // the pass end, once a pass, counts as registry work
  ++frames_;
  selectPixels(frame);
  backProject(frame);
  const auto t1 = Clock::now();
  sortAndGroup(frame);
  const auto t2 = Clock::now();
  associate(frame, &result);
  // Owners of the segments too small to associate, looked up in the map before this frame
  // relabels anything (their voxels are this frame's unlabelled ones).
  segment_owner_ = segment_instance_;
  assignSegmentOwners(frame, registry_, segment_monitored_, owner_params_, &segment_owner_);
  const auto t3 = Clock::now();

  for (size_t v = 0; v < voxels_.size(); ++v) {
    const int16_t s = voxel_segment_[v];
    voxels_[v].class_id = s >= 0 ? segment_class_[size_t(s)] : 0;
    voxels_[v].instance = s >= 0 ? segment_instance_[size_t(s)] : 0;
  }
  changes_.clear();
  InstanceRegistry* reg = &registry_;
  tree_->integrateBatch(
      voxels_, [reg](uint32_t id) { return reg->find(id); }, &changes_);
  const auto t4 = Clock::now();

  for (const LabelChange& c : changes_) registry_.assignVoxel(c.key, c.new_instance);
  uniteTouchingFragments(frame, &result);
  // Counts and point samples of the instances seen in this frame.
  const double used = double(std::max<size_t>(1, points_.size()));
  const size_t n_seg = frame.segments.size();
  std::vector<uint32_t> offsets(n_seg + 1, 0);
  for (const FramePoint& p : points_)
    if (p.segment >= 0 && size_t(p.segment) < n_seg && segment_instance_[size_t(p.segment)] != 0)
      ++offsets[size_t(p.segment) + 1];
  std::partial_sum(offsets.begin(), offsets.end(), offsets.begin());
  std::vector<uint32_t> by_segment(offsets.back());
  {
    std::vector<uint32_t> fill(offsets.begin(), offsets.end() - 1);
    for (uint32_t i = 0; i < points_.size(); ++i) {
      const int16_t s = points_[i].segment;
      if (s >= 0 && size_t(s) < n_seg && segment_instance_[size_t(s)] != 0)
        by_segment[fill[size_t(s)]++] = i;
    }
  }
  for (size_t s = 0; s < n_seg; ++s) {
    const uint32_t id = segment_instance_[s];
    if (id == 0) continue;
    const int64_t pts = segment_points_[s];
    registry_.recordObservation(id, frames_, pts, double(pts) * 5000.0 / used, frame.utime,
                                frame.session_id);
    if (PointReservoir* sample = registry_.sampleOf(id)) {
      const uint32_t* idx = by_segment.data() + offsets[s];
      sample->offerBatch(offsets[s + 1] - offsets[s],
                         [&](size_t k) { return points_[idx[k]].position; });
    }
  }
  confirmOnFreshSpace(frame);
  // Every 64 frames: the cost of the scan is spread thin.
  if (frames_ % 64 == 0)
    result.tentative_discarded =
        registry_.discardStaleTentative(frames_, config_.tentative_max_idle_frames);
  const auto t5 = Clock::now();
  result.keyframe = views_.observe(frame);
  const auto t6 = Clock::now();

  result.points = int64_t(points_.size());
  result.unique_voxels = voxels_.size();
  result.label_changes = changes_.size();
  result.timing.backproject_us = micros(t_pass, t1);
  result.timing.dedup_us = micros(t1, t2);
  result.timing.associate_us = micros(t2, t3);
  result.timing.tree_us = micros(t3, t4);
  result.timing.registry_us = micros(t0, t_pass) + micros(t4, t5);
  result.timing.views_us = micros(t5, t6);
  result.timing.total_us = micros(t0, t6);
  return result;
}

}  // namespace changemon
