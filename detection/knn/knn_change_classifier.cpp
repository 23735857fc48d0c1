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

void KnnChangeClassifier::claimNewInstances(const std::string& rig) {
  for (auto& [id, inst] : instances_)
    if (inst.origin_rig.empty()) inst.origin_rig = rig;
}

bool KnnChangeClassifier::startsPass(const DecodedFrame& frame) const {
  auto it = passes_.find(frame.rig_id);
  return it == passes_.end() || it->second.session != frame.session_id;
}

void KnnChangeClassifier::startPass(const DecodedFrame& frame) {
  Pass& pass = passes_[frame.rig_id];
  for (auto& [key, value] : pass.points) earlier_points_[key] = value;
  pass = Pass();
  pass.session = frame.session_id;
  pass.start_utime = frame.utime;
  for (auto& [id, inst] : instances_) {
    // P_t(i): the instance as the earlier sessions left it. An instance is only compared
    // against sessions after the one it was first seen in.
    inst.views.erase(frame.rig_id);
    if (!inst.sample.empty() && inst.info.first_session != pass.session) {
      PassView& view = inst.views[frame.rig_id];
      view.reference = inst.sample;
      view.reference_box = boxOf(inst.info);
    }
    inst.evaluated = false;
  }
}

std::vector<ChangeEvent> KnnChangeClassifier::processFrame(const DecodedFrame& frame,
                                                           const std::vector<FramePoint>& points) {
  std::vector<ChangeEvent> events;
  claimNewInstances(frame.rig_id);
  if (startsPass(frame)) {
    auto it = passes_.find(frame.rig_id);
    if (it != passes_.end() && it->second.frames > 0 && !it->second.evaluated_since_frame)
      events = evaluate(frame.rig_id, true);
    startPass(frame);
  }
  Pass& pass = passes_.at(frame.rig_id);
  ++pass.frames;
  pass.evaluated_since_frame = false;
  pass.last_frame.utime = frame.utime;
  pass.last_frame.rig_id = frame.rig_id;
  pass.last_frame.session_id = frame.session_id;
  pass.last_frame.seq = frame.seq;

  std::vector<int32_t> segment_class(frame.segments.size());
  for (size_t s = 0; s < frame.segments.size(); ++s)
    segment_class[s] = classId(frame.segments[s].category);
  auto classOf = [&](int16_t seg) {
    return seg >= 0 && static_cast<size_t>(seg) < segment_class.size() ? segment_class[seg] : -1;
  };
  for (const FramePoint& p : points)
    pass.points[cellKey(p.position)] = {p.position, classOf(p.segment)};

  const size_t cap = static_cast<size_t>(std::max(1, config_.knn_max_fresh_points));
  for (auto& [id, inst] : instances_) {
    auto view_it = inst.views.find(frame.rig_id);
    if (view_it == inst.views.end()) continue;
    PassView& view = view_it->second;
    for (const FramePoint& p : points) {
      if (!inside(view.reference_box, p.position)) continue;
      inst.last_fresh_utime = frame.utime;
      ++view.fresh_seen;
      if (view.fresh.size() < cap) {
        view.fresh.push_back(p.position);
        view.fresh_class.push_back(classOf(p.segment));
      } else {
        std::uniform_int_distribution<int64_t> pick(0, view.fresh_seen - 1);
        int64_t j = pick(inst.rng);
        if (j < static_cast<int64_t>(cap)) {
          view.fresh[j] = p.position;
          view.fresh_class[j] = classOf(p.segment);
        }
      }
    }
  }
  if (config_.knn_every_frames > 0 && pass.frames % config_.knn_every_frames == 0) {
    auto more = evaluate(frame.rig_id, false);
    events.insert(events.end(), more.begin(), more.end());
  }
  return events;
}

std::vector<ChangeEvent> KnnChangeClassifier::endSession() {
  std::vector<ChangeEvent> events;
  // Instances upserted since the last frame appeared in the pass of the latest frame's rig.
  auto latest = passes_.end();
  for (auto it = passes_.begin(); it != passes_.end(); ++it)
    if (latest == passes_.end() || it->second.last_frame.utime > latest->second.last_frame.utime)
      latest = it;
  if (latest != passes_.end()) claimNewInstances(latest->first);
  for (const auto& [rig, pass] : passes_) {
    if (pass.frames == 0 || pass.evaluated_since_frame) continue;
    auto more = evaluate(rig, true);
    events.insert(events.end(), more.begin(), more.end());
  }
  return events;
}

ChangeEvent KnnChangeClassifier::makeEvent(const Instance& inst, ChangeKind kind,
                                           const KnnClassification& c, const Pass& pass,
                                           size_t reference_size) const {
  ChangeEvent ev;
  ev.utime = pass.last_frame.utime;
  ev.rig_id = pass.last_frame.rig_id;
  ev.session_id = pass.last_frame.session_id;
  ev.instance_id = inst.info.id;
  ev.category = inst.info.category;
  ev.kind = kind;
  // The classifier has no probability: report how far the ratio is from the threshold side it
  // fell on (1 for the n_change rule).
  ev.confidence = static_cast<float>(
      c.too_few_points ? 1.0 : (c.removed ? 1.0 - c.ratio / config_.r_change : c.ratio));
  ev.observed_fraction = static_cast<float>(std::min<double>(
      1.0, static_cast<double>(c.fresh_points) / std::max<size_t>(1, reference_size)));
  ev.contradicted_fraction = static_cast<float>(c.too_few_points ? 1.0 : 1.0 - c.ratio);
  ev.evidence_frames = static_cast<int32_t>(pass.frames);
  ev.voxel_count = static_cast<int32_t>(inst.info.voxels.size());
  for (int a = 0; a < 3; ++a) {
    ev.bbox_min[a] = inst.info.bbox.min()[a];
    ev.bbox_max[a] = inst.info.bbox.max()[a];
  }
  ev.last_seen_utime = inst.info.last_seen_utime;
  ev.first_evidence_utime = pass.start_utime;
  return ev;
}

std::vector<ChangeEvent> KnnChangeClassifier::evaluate(const std::string& rig, bool pass_end) {
  Pass& pass = passes_.at(rig);
  // Only the pass-end evaluation counts: an every-N one on the last frame decides no ADDED.
  if (pass_end) pass.evaluated_since_frame = true;
  std::vector<ChangeEvent> events;
  for (auto& [id, inst] : instances_) {
    const int32_t own = classId(inst.info.category);
    auto view_it = inst.views.find(rig);
    if (view_it != inst.views.end()) {
      const PassView& view = view_it->second;
      KnnClassification c = classifyKnnChange(
          view.reference, std::vector<int32_t>(view.reference.size(), own), view.fresh,
          view.fresh_class, config_.n_change, config_.k_change, config_.r_change);
      inst.last = c;
      inst.evaluated = true;
      if (c.removed && !inst.removed) {
        inst.removed = true;
        events.push_back(makeEvent(inst, ChangeKind::kRemoved, c, pass, view.reference.size()));
      } else if (!c.removed && inst.removed) {
        inst.removed = false;
        events.push_back(makeEvent(inst, ChangeKind::kReturned, c, pass, view.reference.size()));
      }
    } else if (pass_end && inst.origin_rig == rig && !inst.added_decided && !inst.sample.empty() &&
               !earlier_points_.empty()) {
      // Swapped roles: P_1 = the new instance's sample, P_2 = earlier passes' points in its
      // box. Only once, at the end of the pass it appeared in.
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
        // Its observed fraction is over its own sample, P_1 in this direction.
        events.push_back(makeEvent(inst, ChangeKind::kAdded, c, pass, inst.sample.size()));
      }
    }
  }
  // Instances that appeared in this pass get their reference at its rig's next pass start;
  // ADDED is only decided once per instance, so later passes leave them alone.
  if (pass_end)
    for (auto& [id, inst] : instances_)
      if (inst.origin_rig == rig && !inst.views.count(rig)) inst.added_decided = true;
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
