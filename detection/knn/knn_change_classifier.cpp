#include "detection/knn/knn_change_classifier.h"

#include <algorithm>
#include <cmath>

#include "mapping/core/point_kdtree.h"

namespace changemon {

namespace {

constexpr double kEarlierCell = 0.01;  // m: one stored point per cell of earlier sessions

Eigen::AlignedBox3d boxOf(const MonitoredInstance& m) { return m.bbox; }

bool inside(const Eigen::AlignedBox3d& box, const Eigen::Vector3f& p) {
  return box.contains(p.cast<double>());
}

}  // namespace

KnnClassification classifyKnnChange(const std::vector<Eigen::Vector3f>& reference,
                                    const std::vector<int32_t>& reference_class,
                                    const std::vector<Eigen::Vector3f>& fresh,
                                    const std::vector<int32_t>& fresh_class, int n_change,
                                    int k_change, double r_change) {
  KnnClassification c;
  c.fresh_points = static_cast<int64_t>(fresh.size());
  if (c.fresh_points < n_change || reference.empty() || fresh.empty()) {
    // The n_change rule (an empty reference cannot be compared either: removed, as nothing of
    // it can be found).
    c.too_few_points = true;
    c.removed = true;
    return c;
  }
  PointCloudAdaptor adaptor{&fresh};
  PointKdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  tree.buildIndex();
  const size_t k = static_cast<size_t>(std::max(1, k_change));
  std::vector<uint32_t> idx(k);
  std::vector<float> dist(k);
  for (size_t i = 0; i < reference.size(); ++i) {
    size_t found = tree.knnSearch(reference[i].data(), k, idx.data(), dist.data());
    for (size_t j = 0; j < found; ++j)
      if (reference_class[i] >= 0 && fresh_class[idx[j]] == reference_class[i]) ++c.matches;
  }
  c.ratio = static_cast<double>(c.matches) / (static_cast<double>(k) * reference.size());
  c.removed = c.ratio < r_change;
  return c;
}

KnnChangeClassifier::KnnChangeClassifier(const DetectionConfig& config) : config_(config) {}

uint64_t KnnChangeClassifier::cellKey(const Eigen::Vector3f& p) {
  auto q = [](float v) {
    return static_cast<uint64_t>(static_cast<int64_t>(std::floor(v / kEarlierCell)) + (1 << 20)) &
           0x1FFFFF;
  };
  return q(p.x()) | (q(p.y()) << 21) | (q(p.z()) << 42);
}

int32_t KnnChangeClassifier::classId(const std::string& category) {
  if (category.empty()) return -1;
  auto it = class_ids_.find(category);
  if (it != class_ids_.end()) return it->second;
  int32_t id = static_cast<int32_t>(class_ids_.size());
  class_ids_.emplace(category, id);
  return id;
}

void KnnChangeClassifier::upsertInstance(const MonitoredInstance& instance,
                                         const std::vector<Eigen::Vector3f>& sample_points) {
  auto [it, inserted] = instances_.try_emplace(instance.id);
  Instance& inst = it->second;
  if (inserted) inst.rng.seed(0x6b6e6e00ull + static_cast<uint64_t>(instance.id));
  inst.info = instance;
  inst.sample = sample_points;
}

void KnnChangeClassifier::eraseInstance(int64_t id) { instances_.erase(id); }

void KnnChangeClassifier::startSession(const DecodedFrame& frame) {
  for (auto& [key, value] : session_points_) earlier_points_[key] = value;
  session_points_.clear();
  session_ = frame.session_id;
  session_start_utime_ = frame.utime;
  frames_in_session_ = 0;
  for (auto& [id, inst] : instances_) {
    // P_t(i): the instance as the earlier sessions left it. An instance is only compared
    // against sessions after the one it was first seen in.
    inst.has_reference = !inst.sample.empty() && inst.info.first_session != session_;
    inst.reference = inst.has_reference ? inst.sample : std::vector<Eigen::Vector3f>();
    inst.reference_box = boxOf(inst.info);
    inst.fresh.clear();
    inst.fresh_class.clear();
    inst.fresh_seen = 0;
    inst.evaluated = false;
  }
}

std::vector<ChangeEvent> KnnChangeClassifier::processFrame(const DecodedFrame& frame,
                                                           const std::vector<FramePoint>& points) {
  std::vector<ChangeEvent> events;
  if (frame.session_id != session_ || frames_in_session_ == 0) {
    if (frames_in_session_ > 0 && !evaluated_since_frame_) events = evaluate(true);
    if (frame.session_id != session_ || session_.empty()) startSession(frame);
  }
  ++frames_in_session_;
  evaluated_since_frame_ = false;
  last_frame_.utime = frame.utime;
  last_frame_.rig_id = frame.rig_id;
  last_frame_.session_id = frame.session_id;
  last_frame_.seq = frame.seq;

  std::vector<int32_t> segment_class(frame.segments.size());
  for (size_t s = 0; s < frame.segments.size(); ++s)
    segment_class[s] = classId(frame.segments[s].category);
  auto classOf = [&](int16_t seg) {
    return seg >= 0 && static_cast<size_t>(seg) < segment_class.size() ? segment_class[seg] : -1;
  };
  for (const FramePoint& p : points)
    session_points_[cellKey(p.position)] = {p.position, classOf(p.segment)};

  const size_t cap = static_cast<size_t>(std::max(1, config_.knn_max_fresh_points));
  for (auto& [id, inst] : instances_) {
    if (!inst.has_reference) continue;
    for (const FramePoint& p : points) {
      if (!inside(inst.reference_box, p.position)) continue;
      inst.last_fresh_utime = frame.utime;
      ++inst.fresh_seen;
      if (inst.fresh.size() < cap) {
        inst.fresh.push_back(p.position);
        inst.fresh_class.push_back(classOf(p.segment));
      } else {
        std::uniform_int_distribution<int64_t> pick(0, inst.fresh_seen - 1);
        int64_t j = pick(inst.rng);
        if (j < static_cast<int64_t>(cap)) {
          inst.fresh[j] = p.position;
          inst.fresh_class[j] = classOf(p.segment);
        }
      }
    }
  }
  if (config_.knn_every_frames > 0 && frames_in_session_ % config_.knn_every_frames == 0) {
    auto more = evaluate(false);
    events.insert(events.end(), more.begin(), more.end());
  }
  return events;
}

std::vector<ChangeEvent> KnnChangeClassifier::endSession() {
  if (frames_in_session_ == 0 || evaluated_since_frame_) return {};
  return evaluate(true);
}

ChangeEvent KnnChangeClassifier::makeEvent(const Instance& inst, ChangeKind kind,
                                           const KnnClassification& c) const {
  ChangeEvent ev;
  ev.utime = last_frame_.utime;
  ev.rig_id = last_frame_.rig_id;
  ev.session_id = last_frame_.session_id;
  ev.instance_id = inst.info.id;
  ev.category = inst.info.category;
  ev.kind = kind;
  // The classifier has no probability: report how far the ratio is from the threshold side it
  // fell on (1 for the n_change rule).
  ev.confidence = static_cast<float>(
      c.too_few_points ? 1.0 : (c.removed ? 1.0 - c.ratio / config_.r_change : c.ratio));
  ev.observed_fraction = static_cast<float>(std::min<double>(
      1.0, static_cast<double>(c.fresh_points) / std::max<size_t>(1, inst.reference.size())));
  ev.contradicted_fraction = static_cast<float>(c.too_few_points ? 1.0 : 1.0 - c.ratio);
  ev.evidence_frames = static_cast<int32_t>(frames_in_session_);
  ev.voxel_count = static_cast<int32_t>(inst.info.voxels.size());
  for (int a = 0; a < 3; ++a) {
    ev.bbox_min[a] = inst.info.bbox.min()[a];
    ev.bbox_max[a] = inst.info.bbox.max()[a];
  }
  ev.last_seen_utime = inst.info.last_seen_utime;
  ev.first_evidence_utime = session_start_utime_;
  return ev;
}

std::vector<ChangeEvent> KnnChangeClassifier::evaluate(bool session_end) {
  // Only the session-end evaluation counts: an every-N one on the last frame decides no ADDED.
  if (session_end) evaluated_since_frame_ = true;
  std::vector<ChangeEvent> events;
  for (auto& [id, inst] : instances_) {
    const int32_t own = classId(inst.info.category);
    if (inst.has_reference) {
      KnnClassification c = classifyKnnChange(
          inst.reference, std::vector<int32_t>(inst.reference.size(), own), inst.fresh,
          inst.fresh_class, config_.n_change, config_.k_change, config_.r_change);
      inst.last = c;
      inst.evaluated = true;
      if (c.removed && !inst.removed) {
        inst.removed = true;
        events.push_back(makeEvent(inst, ChangeKind::kRemoved, c));
      } else if (!c.removed && inst.removed) {
        inst.removed = false;
        events.push_back(makeEvent(inst, ChangeKind::kReturned, c));
      }
    } else if (session_end && !inst.added_decided && !inst.sample.empty() &&
               !earlier_points_.empty()) {
      // Swapped roles: P_1 = the new instance's sample, P_2 = earlier sessions' points in its
      // box. Only once, at the end of the session it appeared in.
      std::vector<Eigen::Vector3f> earlier;
      std::vector<int32_t> earlier_class;
      for (const auto& [key, value] : earlier_points_)
        if (inside(inst.info.bbox, value.first)) {
          earlier.push_back(value.first);
          earlier_class.push_back(value.second);
        }
      KnnClassification c =
          classifyKnnChange(inst.sample, std::vector<int32_t>(inst.sample.size(), own), earlier,
                            earlier_class, config_.n_change, config_.k_change, config_.r_change);
      inst.added_decided = true;
      inst.last = c;
      inst.evaluated = true;
      if (c.removed) {
        inst.added = true;
        ChangeEvent ev = makeEvent(inst, ChangeKind::kAdded, c);
        ev.observed_fraction = static_cast<float>(std::min<double>(
            1.0, static_cast<double>(c.fresh_points) / std::max<size_t>(1, inst.sample.size())));
        events.push_back(ev);
      }
    }
  }
  // Instances that appeared in this session get their reference at the next session start;
  // ADDED is only decided once per instance, so later sessions leave them alone.
  if (session_end)
    for (auto& [id, inst] : instances_)
      if (!inst.has_reference) inst.added_decided = true;
  return events;
}

std::vector<KnnChangeClassifier::Decision> KnnChangeClassifier::decisions() const {
  std::vector<Decision> out;
  for (const auto& [id, inst] : instances_) {
    Decision d;
    d.id = id;
    d.category = inst.info.category;
    d.evaluated = inst.evaluated;
    d.removed = inst.removed;
    d.added = inst.added;
    d.last = inst.last;
    out.push_back(d);
  }
  return out;
}

}  // namespace changemon
