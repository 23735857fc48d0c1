#include "mapping/core/view_history.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <tuple>

#include "mapping/core/pose_motion.h"
#include "mapping/io/binary_stream.h"

namespace changemon {

ViewHistory::ViewHistory(ViewHistoryParams params) : params_(params) {
  if (params_.cell_pixels < 1) params_.cell_pixels = 1;
  if (params_.capacity < 1) params_.capacity = 1;
}

uint16_t ViewHistory::sessionIndex(const std::string& name) {
  for (size_t i = 0; i < sessions_.size(); ++i)
    if (sessions_[i] == name) return static_cast<uint16_t>(i);
  if (sessions_.size() >= 0xFFFF) throw std::runtime_error("view history: too many sessions");
  sessions_.push_back(name);
  return static_cast<uint16_t>(sessions_.size() - 1);
}

namespace {
constexpr size_t kMaxClasses = 254;
const std::string kNoClass;
}  // namespace

uint8_t ViewHistory::classCode(const std::string& category, bool is_thing) {
  // A category is stuff or a thing by the segmenter's class table, so the name is the key.
  const int found = findClassCode(category);
  if (found > 0) return uint8_t(found);
  if (classes_.size() >= kMaxClasses) return 0;
  classes_.push_back(category);
  class_is_thing_.push_back(is_thing ? 1 : 0);
  return uint8_t(classes_.size());
}

int ViewHistory::findClassCode(const std::string& category) const {
  for (size_t i = 0; i < classes_.size(); ++i)
    if (classes_[i] == category) return int(i + 1);
  return -1;
}

const std::string& ViewHistory::className(uint8_t code) const {
  return code == 0 || code > classes_.size() ? kNoClass : classes_[code - 1];
}

bool ViewHistory::observe(const DecodedFrame& frame) {
  auto it = rigs_.find(frame.rig_id);
  if (it == rigs_.end() && unnamed_last_) {
    it = rigs_.emplace(frame.rig_id, *unnamed_last_).first;
    unnamed_last_.reset();
  }
  bool take = it == rigs_.end();
  if (!take) {
    RigLast& last = it->second;
    ++last.frames_since;
    take = frame.session_id != last.session || last.frames_since >= params_.max_interval_frames;
    if (!take) {
      const PoseMotion moved = motionBetween(last.pose, frame.world_T_camera);
      take =
          moved.distance >= params_.min_translation || moved.turn_deg >= params_.min_rotation_deg;
    }
  }
  if (take) addKeyframe(frame);
  return take;
}

void ViewHistory::addKeyframe(const DecodedFrame& frame) {
  const int c = params_.cell_pixels;
  const int w = frame.width(), h = frame.height();
  if (w <= 0 || h <= 0 || frame.depth_m.size() != size_t(w) * size_t(h)) return;
  Keyframe kf;
  kf.utime = frame.utime;
  kf.seq = frame.seq;
  kf.session = sessionIndex(frame.session_id);
  kf.camera_T_world = frame.world_T_camera.inverse().cast<float>();
  kf.position = frame.world_T_camera.translation().cast<float>();
  kf.forward = (frame.world_T_camera.linear() * Eigen::Vector3d::UnitZ()).cast<float>();
  kf.fx = float(frame.camera.fx);
  kf.fy = float(frame.camera.fy);
  kf.cx = float(frame.camera.cx);
  kf.cy = float(frame.camera.cy);
  kf.cell = c;
  kf.width = (w + c - 1) / c;
  kf.height = (h + c - 1) / c;
  const size_t cells = size_t(kf.width) * size_t(kf.height);
  kf.min_mm.assign(cells, 0);
  kf.max_mm.assign(cells, 0);
  std::vector<float> lo(cells, std::numeric_limits<float>::max()), hi(cells, 0.f);
  std::vector<uint16_t> valid(cells, 0), total(cells, 0);
  const bool has_conf = frame.confidence.size() == frame.depth_m.size();
  // Class codes of the frame's segments, and per cell the first labelled code with its count
  // (a cell is a few pixels: one running candidate plus the count of pixels that differ:
  // unlabelled pixels or another class).
  const bool has_labels = frame.segment_index.size() == frame.depth_m.size();
  std::vector<uint8_t> segment_code(frame.segments.size(), 0);
  if (has_labels)
    for (size_t s = 0; s < frame.segments.size(); ++s)
      if (!frame.segments[s].category.empty())
        segment_code[s] = classCode(frame.segments[s].category, frame.segments[s].is_thing);
  std::vector<uint8_t> code(cells, 0);
  std::vector<uint16_t> agree(cells, 0), differ(cells, 0);
  const float rmin = float(params_.min_range), rmax = float(std::min(params_.max_range, 65.0));
  for (int v = 0; v < h; ++v) {
    const size_t row = size_t(v / c) * size_t(kf.width);
    for (int u = 0; u < w; ++u) {
      const size_t i = size_t(v) * size_t(w) + size_t(u);
      const size_t cell = row + size_t(u / c);
      ++total[cell];
      const float d = frame.depth_m[i];
      if (!(d >= rmin && d <= rmax)) continue;
      if (has_conf && frame.confidence[i] < params_.min_confidence) continue;
      ++valid[cell];
      lo[cell] = std::min(lo[cell], d);
      hi[cell] = std::max(hi[cell], d);
      if (!has_labels) continue;
      const int16_t s = frame.segment_index[i];
      const uint8_t pc = s >= 0 && size_t(s) < segment_code.size() ? segment_code[size_t(s)] : 0;
      if (pc != 0 && code[cell] == 0 && agree[cell] == 0) code[cell] = pc;
      if (pc != 0 && pc == code[cell])
        ++agree[cell];
      else
        ++differ[cell];  // another class, or unlabelled
    }
  }
  kf.class_code.assign(cells, 0);
  for (size_t k = 0; k < cells; ++k) {
    if (valid[k] == 0 || valid[k] < params_.min_valid_share * total[k]) continue;
    kf.min_mm[k] = static_cast<uint16_t>(std::max(1.f, std::floor(lo[k] * 1000.f)));
    kf.max_mm[k] = static_cast<uint16_t>(std::min(65535.f, std::ceil(hi[k] * 1000.f)));
    if (agree[k] > 0 && agree[k] >= params_.min_class_share * (agree[k] + differ[k]))
      kf.class_code[k] = code[k];
  }
  if (keyframes_.size() >= params_.capacity) evictOne();
  keyframes_.push_back(std::move(kf));
  rigs_[frame.rig_id] = RigLast{frame.world_T_camera, frame.session_id, 0};
}

void ViewHistory::evictOne() {
  if (keyframes_.empty()) return;
  // Bucket by place and by the dominant axis of the viewing direction.
  using Bucket = std::tuple<int, int, int, int>;
  std::map<Bucket, std::vector<size_t>> buckets;
  for (size_t i = 0; i < keyframes_.size(); ++i) {
    const Keyframe& k = keyframes_[i];
    int axis = 0;
    k.forward.cwiseAbs().maxCoeff(&axis);
    const int dir = axis * 2 + (k.forward[axis] < 0 ? 1 : 0);
    const Eigen::Vector3f cell = k.position / float(params_.bucket_size);
    buckets[{int(std::floor(cell.x())), int(std::floor(cell.y())), int(std::floor(cell.z())), dir}]
        .push_back(i);
  }
  const std::vector<size_t>* crowded = nullptr;
  for (const auto& [key, members] : buckets)
    if (!crowded || members.size() > crowded->size()) crowded = &members;
  // The session with most keyframes in that bucket.
  std::map<uint16_t, std::vector<size_t>> by_session;
  for (size_t i : *crowded) by_session[keyframes_[i].session].push_back(i);
  const std::vector<size_t>* group = nullptr;
  for (const auto& [s, members] : by_session)
    if (!group || members.size() > group->size()) group = &members;
  std::vector<size_t> order = *group;
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return keyframes_[a].utime < keyframes_[b].utime; });
  size_t victim = order.back();
  if (order.size() >= 3) {
    // The one whose removal leaves the smallest gap; the first and last are kept.
    int64_t best = std::numeric_limits<int64_t>::max();
    for (size_t j = 1; j + 1 < order.size(); ++j) {
      const int64_t gap = keyframes_[order[j + 1]].utime - keyframes_[order[j - 1]].utime;
      if (gap < best) {
        best = gap;
        victim = order[j];
      }
    }
  } else if (order.size() == 2) {
    victim = order[1];
  }
  keyframes_[victim] = std::move(keyframes_.back());
  keyframes_.pop_back();
  ++evictions_;
}

ViewCounts ViewHistory::query(const Eigen::Vector3d& world_point, const ViewQuery& q) const {
  ViewCounts counts;
  const Eigen::Vector3f p = world_point.cast<float>();
  int only = -1, exclude = -1;
  for (size_t i = 0; i < sessions_.size(); ++i) {
    if (!q.only_session.empty() && sessions_[i] == q.only_session) only = int(i);
    if (!q.exclude_session.empty() && sessions_[i] == q.exclude_session) exclude = int(i);
  }
  if (!q.only_session.empty() && only < 0) return counts;
  // The category's code; a category never seen has none, so every known class is another one.
  const int own = q.category.empty() ? -1 : std::max(0, findClassCode(q.category));
  for (const Keyframe& k : keyframes_) {
    if (k.utime < q.min_utime || k.utime > q.max_utime) continue;
    if (only >= 0 && k.session != only) continue;
    if (exclude >= 0 && k.session == exclude) continue;
    const Eigen::Vector3f c = k.camera_T_world * p;
    if (c.z() <= 0.f) {
      ++counts.unobserved;
      continue;
    }
    // Same pinhole model as cameraToPixel (pixel centres at integer coordinates).
    const float u = k.fx * c.x() / c.z() + k.cx, v = k.fy * c.y() / c.z() + k.cy;
    const int cu = int(std::floor((u + 0.5f) / float(k.cell)));
    const int cv = int(std::floor((v + 0.5f) / float(k.cell)));
    if (cu < 0 || cv < 0 || cu >= k.width || cv >= k.height) {
      ++counts.unobserved;
      continue;
    }
    const size_t idx = size_t(cv) * size_t(k.width) + size_t(cu);
    if (k.min_mm[idx] == 0) {
      ++counts.unobserved;
      continue;
    }
    const float d = c.z();
    const float margin = float(q.margin + q.margin_per_m2 * double(d) * double(d));
    const float lo = k.min_mm[idx] * 0.001f, hi = k.max_mm[idx] * 0.001f;
    if (lo > d + margin)
      ++counts.empty;
    else if (hi < d - margin)
      ++counts.occluded;
    else if (lo <= d + margin && hi >= d - margin && hi - lo <= 2.f * margin) {
      ++counts.occupied;
      const uint8_t cc = idx < k.class_code.size() ? k.class_code[idx] : 0;
      if (own >= 0 && cc != 0) {
        const bool thing = class_is_thing_[cc - 1] != 0;
        if (cc == own)
          ++(thing ? counts.own_thing : counts.own_class);
        else
          ++(thing ? counts.other_thing : counts.other_class);
      }
    } else
      ++counts.unobserved;  // the cell mixes a nearer and a farther surface around the point
  }
  return counts;
}

size_t ViewHistory::bytes() const {
  size_t n = sizeof(*this) + keyframes_.capacity() * sizeof(Keyframe);
  for (const auto& k : keyframes_)
    n += (k.min_mm.capacity() + k.max_mm.capacity()) * 2 + k.class_code.capacity();
  return n;
}

namespace {
constexpr char kTag[4] = {'C', 'M', 'V', 'H'};
constexpr uint32_t kMaxRigs = 4096;
}  // namespace

// Pose, session and frames since, as every version wrote them.
void ViewHistory::putRigLast(std::ostream& os, const RigLast& last) {
  const Eigen::Matrix4d m = last.pose.matrix();
  for (int i = 0; i < 16; ++i) binio::put(os, m(i / 4, i % 4));
  binio::putString(os, last.session);
  binio::put<int32_t>(os, last.frames_since);
}

ViewHistory::RigLast ViewHistory::getRigLast(std::istream& is) {
  RigLast last;
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) m(i / 4, i % 4) = binio::get<double>(is, "last keyframe pose");
  last.pose.matrix() = m;
  last.session = binio::getString(is, "last keyframe session", 4096);
  last.frames_since = binio::get<int32_t>(is, "frames since keyframe");
  return last;
}

void ViewHistory::writeTo(std::ostream& os) const {
  // Version 2 adds the class table and each keyframe's class codes, version 3 a thing flag per
  // class (cells of version 2 name stuff classes only), version 4 the last keyframe per rig
  // (version 3 kept one for the bus).
  binio::putHeader(os, kTag, 4);
  binio::put<uint32_t>(os, static_cast<uint32_t>(sessions_.size()));
  for (const auto& s : sessions_) binio::putString(os, s);
  binio::put<uint32_t>(os, static_cast<uint32_t>(classes_.size()));
  for (size_t i = 0; i < classes_.size(); ++i) {
    binio::putString(os, classes_[i]);
    binio::put<uint8_t>(os, class_is_thing_[i]);
  }
  binio::put<uint64_t>(os, keyframes_.size());
  for (const auto& k : keyframes_) {
    binio::put(os, k.utime);
    binio::put(os, k.seq);
    binio::put(os, k.session);
    const Eigen::Matrix4f m = k.camera_T_world.matrix();
    for (int i = 0; i < 16; ++i) binio::put(os, m(i / 4, i % 4));
    for (int i = 0; i < 3; ++i) binio::put(os, k.position[i]);
    for (int i = 0; i < 3; ++i) binio::put(os, k.forward[i]);
    binio::put(os, k.fx);
    binio::put(os, k.fy);
    binio::put(os, k.cx);
    binio::put(os, k.cy);
    binio::put(os, k.width);
    binio::put(os, k.height);
    binio::put(os, k.cell);
    binio::putVector(os, k.min_mm);
    binio::putVector(os, k.max_mm);
    binio::putVector(os, k.class_code);
  }
  binio::put(os, evictions_);
  binio::put<uint32_t>(os, static_cast<uint32_t>(rigs_.size()));
  for (const auto& [rig, last] : rigs_) {
    binio::putString(os, rig);
    putRigLast(os, last);
  }
  // A version 3 history's last keyframe that no rig has taken yet.
  binio::put<uint8_t>(os, unnamed_last_ ? 1 : 0);
  if (unnamed_last_) putRigLast(os, *unnamed_last_);
}

ViewHistory ViewHistory::readFrom(std::istream& is, ViewHistoryParams params) {
  const uint32_t version = binio::getHeader(is, kTag, 4, "view history");
  ViewHistory h(params);
  const uint32_t n_sessions = binio::get<uint32_t>(is, "view history session count");
  if (n_sessions > 0xFFFF) throw std::runtime_error("view history: bad session count");
  for (uint32_t i = 0; i < n_sessions; ++i)
    h.sessions_.push_back(binio::getString(is, "view history session", 4096));
  if (version >= 2) {
    const uint32_t n_classes = binio::get<uint32_t>(is, "view history class count");
    if (n_classes > kMaxClasses) throw std::runtime_error("view history: bad class count");
    for (uint32_t i = 0; i < n_classes; ++i) {
      h.classes_.push_back(binio::getString(is, "view history class", 4096));
      const uint8_t thing = version >= 3 ? binio::get<uint8_t>(is, "view history class kind") : 0;
      if (thing > 1) throw std::runtime_error("view history: bad class kind");
      h.class_is_thing_.push_back(thing);
    }
  }
  const uint64_t n = binio::get<uint64_t>(is, "keyframe count");
  if (n > (1u << 24)) throw std::runtime_error("view history: implausible keyframe count");
  h.keyframes_.resize(n);
  for (auto& k : h.keyframes_) {
    k.utime = binio::get<int64_t>(is, "keyframe utime");
    k.seq = binio::get<int64_t>(is, "keyframe seq");
    k.session = binio::get<uint16_t>(is, "keyframe session");
    if (k.session >= h.sessions_.size())
      throw std::runtime_error("view history: keyframe names an unknown session");
    Eigen::Matrix4f m;
    for (int i = 0; i < 16; ++i) m(i / 4, i % 4) = binio::get<float>(is, "keyframe pose");
    k.camera_T_world.matrix() = m;
    for (int i = 0; i < 3; ++i) k.position[i] = binio::get<float>(is, "keyframe position");
    for (int i = 0; i < 3; ++i) k.forward[i] = binio::get<float>(is, "keyframe direction");
    k.fx = binio::get<float>(is, "keyframe fx");
    k.fy = binio::get<float>(is, "keyframe fy");
    k.cx = binio::get<float>(is, "keyframe cx");
    k.cy = binio::get<float>(is, "keyframe cy");
    k.width = binio::get<int32_t>(is, "keyframe width");
    k.height = binio::get<int32_t>(is, "keyframe height");
    k.cell = binio::get<int32_t>(is, "keyframe cell");
    if (k.width <= 0 || k.height <= 0 || k.width > 4096 || k.height > 4096 || k.cell <= 0)
      throw std::runtime_error("view history: keyframe with bad dimensions");
    k.min_mm = binio::getVector<uint16_t>(is, "keyframe depth", 1u << 24);
    k.max_mm = binio::getVector<uint16_t>(is, "keyframe depth", 1u << 24);
    const size_t cells = size_t(k.width) * size_t(k.height);
    if (k.min_mm.size() != cells || k.max_mm.size() != cells)
      throw std::runtime_error("view history: keyframe depth size mismatch");
    if (version >= 2) {
      k.class_code = binio::getVector<uint8_t>(is, "keyframe classes", 1u << 24);
      if (k.class_code.size() != cells)
        throw std::runtime_error("view history: keyframe class size mismatch");
      for (uint8_t c : k.class_code)
        if (c > h.classes_.size())
          throw std::runtime_error("view history: keyframe names an unknown class");
    } else {
      k.class_code.assign(cells, 0);  // version 1 kept depth only
    }
  }
  if (version >= 4) {
    h.evictions_ = binio::get<int64_t>(is, "evictions");
    const uint32_t n_rigs = binio::getCount(is, "view history rig count", kMaxRigs);
    for (uint32_t i = 0; i < n_rigs; ++i) {
      std::string rig = binio::getString(is, "view history rig", 4096);
      if (!h.rigs_.emplace(rig, getRigLast(is)).second)
        throw std::runtime_error("view history rig '" + rig + "': listed twice");
    }
    const uint8_t unnamed = binio::get<uint8_t>(is, "view history unnamed rig");
    if (unnamed > 1) throw std::runtime_error("view history unnamed rig: bad flag");
    if (unnamed) h.unnamed_last_ = getRigLast(is);
  } else {
    const bool have_last = binio::get<uint8_t>(is, "view history state") != 0;
    RigLast last = getRigLast(is);
    h.evictions_ = binio::get<int64_t>(is, "evictions");
    if (have_last) h.unnamed_last_ = std::move(last);
  }
  while (h.keyframes_.size() > h.params_.capacity) h.evictOne();
  return h;
}

}  // namespace changemon
