#include "detection/detection_loop.h"

#include <algorithm>
#include <set>
#include <sstream>
#include <stdexcept>

#include "mapping/io/binary_stream.h"

namespace changemon {
namespace {
constexpr char kLoopTag[4] = {'C', 'M', 'D', 'L'};
constexpr uint32_t kLoopVersion = 1;
}  // namespace

MonitoredInstance monitoredInstanceOf(const InstanceRegistry& registry, uint32_t id) {
  MonitoredInstance m;
  const InstanceRecord* r = registry.instance(id);
  if (!r) return m;
  m.id = r->id;
  m.category = registry.category(r->class_id).name;
  m.voxel_size = registry.resolution();
  m.voxels.reserve(r->footprint.size());
  for (const auto& key : r->footprint) m.voxels.push_back(registry.voxelCenter(key).cast<float>());
  for (const Eigen::Vector3f& q : r->sample.points()) {
    octomap::OcTreeKey key;
    if (registry.keyOf(q.cast<double>(), &key) && registry.instanceAt(key) == r->id)
      m.surface_points.push_back(q);
  }
  Eigen::Vector3d lo, hi;
  if (registry.bbox(r->id, &lo, &hi)) m.bbox = Eigen::AlignedBox3d(lo, hi);
  m.first_seen_utime = r->first_seen_utime;
  m.last_seen_utime = r->last_seen_utime;
  m.first_session = r->first_session;
  return m;
}

DetectionLoop::DetectionLoop(const DetectionConfig& config, LabelledMap* map, Detectors which)
    : config_(config), map_(map), prior_views_(map->viewHistory()) {
  if (which.visibility) visibility_ = std::make_unique<VisibilityDetector>(config_, &prior_views_);
  if (which.knn) knn_ = std::make_unique<KnnChangeClassifier>(config_);
  // A map that already has instances (restored; readStateFrom() replaces this when the loop's
  // own state was saved with it): monitor every present one from the start, with the frames the
  // map found it in as its support. Otherwise only instances a segment shows again would be
  // checked, and a removed object's instance is shown by none (a `changemon map --state` map
  // found none of 17 removals).
  for (const auto& [id, r] : map_->registry().records())
    if (r.state == InstanceState::kPresent) monitorOnTheMapsWord(id);
}

void DetectionLoop::monitorOnTheMapsWord(uint32_t id) {
  sync(id);
  if (visibility_) visibility_->creditMapSupport(id);
}

void DetectionLoop::watchTentativeOf(const std::string& ended, int64_t now) {
  if (config_.watch_tentative_min_frames <= 0 || ended.empty()) return;
  const InstanceRegistry& reg = map_->registry();
  for (const auto& [id, r] : reg.records())
    if (!r.confirmed() && !r.footprint.empty() &&
        // Last seen in that pass, or in this frame (just integrated) after an earlier one.
        (r.last_session == ended || (r.last_seen_utime == now && r.first_seen_utime < now)) &&
        r.frames_seen >= config_.watch_tentative_min_frames &&
        r.equivalent_points >= config_.watch_tentative_min_points && !synced_voxels_.count(id)) {
      visibility_->watchTentative(monitoredInstanceOf(reg, id));
      synced_voxels_[id] = r.footprint.size();
    }
}

void DetectionLoop::sync(uint32_t id) {
  const InstanceRegistry& reg = map_->registry();
  const InstanceRecord* r = reg.instance(id);
  if (!r || !r->confirmed() || r->footprint.empty()) return;
  // A watched tentative instance the map has now confirmed is decided as any other.
  if (visibility_) visibility_->confirmWatched(r->id);
  auto it = synced_voxels_.find(r->id);
  const size_t n = r->footprint.size();
  if (it != synced_voxels_.end() && n * 10 < it->second * 11) return;  // grown < 10 %
  synced_voxels_[r->id] = n;
  MonitoredInstance m = monitoredInstanceOf(reg, r->id);
  if (visibility_) visibility_->upsertInstance(m);
  if (knn_) knn_->upsertInstance(m, r->sample.points());
}

void DetectionLoop::dropMerged() {
  // Records only go by a merge or a discard, which the registry counts: most frames have none.
  const uint64_t erased = map_->registry().recordsErased();
  if (erased == records_erased_seen_) return;
  records_erased_seen_ = erased;
  const auto& records = map_->registry().records();
  for (auto it = synced_voxels_.begin(); it != synced_voxels_.end();) {
    if (records.count(it->first)) {
      ++it;
      continue;
    }
    if (visibility_) visibility_->eraseInstance(it->first);
    if (knn_) knn_->eraseInstance(it->first);
    it = synced_voxels_.erase(it);
  }
}

void DetectionLoop::applyStates(const std::vector<ChangeEvent>& events) {
  InstanceRegistry& reg = map_->registry();
  for (const ChangeEvent& e : events) {
    if (e.kind == ChangeKind::kRemoved)
      reg.setState(static_cast<uint32_t>(e.instance_id), InstanceState::kRemoved);
    else if (e.kind == ChangeKind::kReturned)
      reg.setState(static_cast<uint32_t>(e.instance_id), InstanceState::kPresent);
  }
}

void DetectionLoop::splitGoneParts(const std::vector<GonePart>& parts, const DecodedFrame& frame,
                                   Events* out) {
  InstanceRegistry& reg = map_->registry();
  for (const GonePart& part : parts) {
    const auto id = static_cast<uint32_t>(part.instance_id);
    const InstanceRecord* r = reg.instance(id);
    if (!r || r->id != id) continue;
    // The voxels of the part's positions, and the instance's other voxels next to them but not
    // to a voxel seen present (the detector checks a subsample: a large instance has voxels it
    // never looked at).
    std::set<uint64_t> gone, kept;
    std::vector<octomap::OcTreeKey> keys;
    octomap::OcTreeKey key;
    // A voxel holding positions of both (the seam between two books) stays.
    for (const Eigen::Vector3f& c : part.kept)
      if (reg.keyOf(c.cast<double>(), &key)) kept.insert(packKey(key));
    for (const Eigen::Vector3f& c : part.gone)
      if (reg.keyOf(c.cast<double>(), &key) && !kept.count(packKey(key)) &&
          gone.insert(packKey(key)).second)
        keys.push_back(key);
    const auto touches = [](const std::set<uint64_t>& set, const octomap::OcTreeKey& k) {
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            const int x = k[0] + dx, y = k[1] + dy, z = k[2] + dz;
            if (x < 0 || y < 0 || z < 0 || x > 65535 || y > 65535 || z > 65535) continue;
            if (set.count(packKey(octomap::OcTreeKey(uint16_t(x), uint16_t(y), uint16_t(z)))))
              return true;
          }
      return false;
    };
    for (const octomap::OcTreeKey& k : r->footprint)
      if (!gone.count(packKey(k)) && !kept.count(packKey(k)) && touches(gone, k) &&
          !touches(kept, k))
        keys.push_back(k);
    const uint32_t split = map_->splitInstance(id, keys);
    if (split == 0) continue;
    const MonitoredInstance part_instance = monitoredInstanceOf(reg, split);
    const MonitoredInstance rest = monitoredInstanceOf(reg, id);
    out->visibility.push_back(visibility_->splitOff(part, part_instance, rest, frame));
    synced_voxels_[split] = part_instance.voxels.size();
    synced_voxels_[id] = rest.voxels.size();
    out->splits.push_back({id, split, frame.utime});
  }
}

DetectionLoop::Events DetectionLoop::afterIntegrate(const DecodedFrame& frame) {
  Events out;
  const InstanceRegistry& reg = map_->registry();
  dropMerged();
  std::vector<uint32_t> seen = map_->lastSegmentInstances();
  std::sort(seen.begin(), seen.end());
  seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
  for (uint32_t raw : seen)
    if (raw != 0) sync(reg.root(raw));
  // A new pass: what the pass before left tentative but nearly confirmed is watched for REMOVED
  // (the map confirmed what it could as it integrated this frame).
  if (visibility_) watchTentativeOf(visibility_->passEndedBy(frame), frame.utime);
  // Confirmed at a pass end, without a segment of this frame on them.
  for (uint32_t id : map_->takeConfirmedAtPassEnd()) monitorOnTheMapsWord(reg.root(id));
  // While a later pass's correction still moves, its pose can be centimetres off: a present
  // object seen through there would read as gone. Such frames give no evidence (the map still
  // integrates them, and the k-NN baseline, the paper's method, still gathers their points).
  out.unsettled = !map_->aligner().settled(frame);
  if (out.unsettled) ++unsettled_frames_;
  if (visibility_) {
    // A new pass: what the one before left to its end is that pass's news, stamped with its
    // last frame, also when this pass's first frames give no evidence.
    out.visibility = visibility_->endPassOf(frame);
    splitGoneParts(visibility_->goneParts(), visibility_->passEndFrame(), &out);
    visibility_->startPass();
  }
  // A frame from nearly the same view as the rig's last one with evidence counts its rays again;
  // asked after endPassOf above, so a new pass's first frame always gives evidence.
  out.repeated_view = visibility_ && !out.unsettled && visibility_->repeatsView(frame);
  if (out.repeated_view) ++repeated_view_frames_;
  if (visibility_ && !out.unsettled && !out.repeated_view) {
    const InstanceRegistry* registry = &map_->registry();
    for (ChangeEvent& e : visibility_->processFrame(
             frame, &map_->lastSegmentOwners(),
             [registry](uint32_t a, uint32_t b) { return registry->cannotLink(a, b); }))
      out.visibility.push_back(std::move(e));
    splitGoneParts(visibility_->goneParts(), frame, &out);
  }
  if (knn_) {
    // P_t(i) is the instance as it stands when its rig's pass starts: refresh every sample
    // first.
    if (knn_->startsPass(frame)) {
      for (const auto& [id, record] : reg.records())
        if (record.confirmed() && !record.footprint.empty())
          knn_->upsertInstance(monitoredInstanceOf(reg, id), record.sample.points());
    }
    out.knn = knn_->processFrame(frame, map_->lastPoints());
  }
  applyStates(config_.detector == "knn" ? out.knn : out.visibility);
  return out;
}

DetectionLoop::Events DetectionLoop::finish() {
  Events out;
  // The visits still going on end with the input: their parts are decided on what they saw,
  // stamped with the last frame.
  if (visibility_) splitGoneParts(visibility_->finishParts(), visibility_->lastFrame(), &out);
  if (knn_) out.knn = knn_->endSession();
  applyStates(config_.detector == "knn" ? out.knn : out.visibility);
  return out;
}

void DetectionLoop::writeStateTo(std::ostream& os) const {
  binio::putHeader(os, kLoopTag, kLoopVersion);
  std::vector<std::pair<uint32_t, uint64_t>> synced(synced_voxels_.begin(), synced_voxels_.end());
  std::sort(synced.begin(), synced.end());  // the same state gives the same bytes
  binio::put<uint64_t>(os, synced.size());
  for (const auto& [id, n] : synced) {
    binio::put(os, id);
    binio::put(os, n);
  }
  // Length-prefixed, so a loop without that detector can skip it.
  std::ostringstream visibility;
  if (visibility_) visibility_->writeStateTo(visibility);
  binio::putString(os, visibility.str());
}

void DetectionLoop::readStateFrom(std::istream& is) {
  binio::getHeader(is, kLoopTag, kLoopVersion, "detection loop state");
  const uint64_t n = binio::get<uint64_t>(is, "synced instance count");
  if (n > (1u << 24)) throw std::runtime_error("detection loop: implausible instance count");
  std::unordered_map<uint32_t, size_t> synced;
  for (uint64_t i = 0; i < n; ++i) {
    const auto id = binio::get<uint32_t>(is, "synced instance id");
    synced[id] = static_cast<size_t>(binio::get<uint64_t>(is, "synced instance size"));
  }
  std::string visibility = binio::getString(is, "visibility detector state", 1u << 31);
  if (visibility_ && visibility.empty()) return;  // saved without it: sync everything afresh
  if (visibility_) {
    std::istringstream vis(visibility);
    visibility_->readStateFrom(vis);
  }
  // The k-NN classifier starts empty: the next frame starts a pass and refreshes its samples of
  // every instance.
  synced_voxels_ = std::move(synced);
  records_erased_seen_ = kNeverChecked;  // the next frame checks the restored ids
}

void DetectionLoop::writeKnnStateTo(std::ostream& os) const {
  if (!knn_) throw std::logic_error("DetectionLoop::writeKnnStateTo: the k-NN classifier is off");
  knn_->writeStateTo(os);
}

void DetectionLoop::readKnnStateFrom(std::istream& is) {
  if (!knn_) throw std::logic_error("DetectionLoop::readKnnStateFrom: the k-NN classifier is off");
  knn_->readStateFrom(is);  // its passes had their samples refreshed when they started
}

}  // namespace changemon
