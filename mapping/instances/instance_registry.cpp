#include "mapping/instances/instance_registry.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "mapping/io/binary_stream.h"

namespace changemon {

InstanceRegistry::InstanceRegistry(double resolution, RegistryParams params)
    : resolution_(resolution), params_(params) {
  categories_.push_back({"", false});
  voxel_owner_.reserve(1 << 16);
}

uint16_t InstanceRegistry::categoryId(const std::string& name, bool is_thing) {
  const int found = findCategory(name);
  if (found > 0) {
    categories_[found].is_thing = categories_[found].is_thing || is_thing;
    return static_cast<uint16_t>(found);
  }
  if (categories_.size() >= 0xFFFF)
    throw std::runtime_error("category table full (65535 categories), cannot add '" + name + "'");
  categories_.push_back({name, is_thing});
  return static_cast<uint16_t>(categories_.size() - 1);
}

int InstanceRegistry::findCategory(const std::string& name) const {
  if (name.empty()) return 0;
  for (size_t i = 1; i < categories_.size(); ++i)
    if (categories_[i].name == name) return static_cast<int>(i);
  return -1;
}

namespace {
// An instance's sample is seeded by its id: the same stream of frames gives the same samples.
uint64_t sampleSeed(uint32_t id) { return 0x5EEDull * 1000003ull + id; }
}  // namespace

uint32_t InstanceRegistry::createInstance(uint16_t class_id, int64_t utime,
                                          const std::string& session) {
  const uint32_t id = uf_.makeSet();
  InstanceRecord& r = records_[id];
  r.id = id;
  r.class_id = class_id;
  r.first_seen_utime = r.last_seen_utime = utime;
  r.first_session = r.last_session = session;
  r.sample = PointReservoir(params_.sample_size, sampleSeed(id));
  return id;
}

InstanceRecord* InstanceRegistry::mutableRecord(uint32_t id) {
  auto it = records_.find(uf_.find(id));
  return it == records_.end() ? nullptr : &it->second;
}

const InstanceRecord* InstanceRegistry::instance(uint32_t id) const {
  auto it = records_.find(uf_.root(id));
  return it == records_.end() ? nullptr : &it->second;
}

uint32_t InstanceRegistry::merge(uint32_t a, uint32_t b, int64_t utime) {
  const uint32_t ra = uf_.find(a), rb = uf_.find(b);
  if (ra == 0 || rb == 0) return 0;
  if (ra == rb) return ra;
  const uint32_t root = uf_.unite(ra, rb, utime);
  if (root == 0) return 0;
  const uint32_t absorbed = root == ra ? rb : ra;
  auto it = records_.find(absorbed);
  InstanceRecord& dst = records_.at(root);
  if (it != records_.end()) {
    InstanceRecord& src = it->second;
    bool grew = false;
    for (const auto& key : src.footprint) {
      Slot& slot = voxel_owner_.at(packKey(key));
      slot.root = root;
      slot.pos = static_cast<uint32_t>(dst.footprint.size());
      dst.footprint.push_back(key);
      grew |= dst.extendBounds(key);
    }
    if (grew) index_stale_.push_back(root);
    index_stale_.push_back(absorbed);
    dst.points_seen += src.points_seen;
    dst.equivalent_points += src.equivalent_points;
    dst.frames_seen += src.frames_seen;
    dst.last_frame_index = std::max(dst.last_frame_index, src.last_frame_index);
    // Saturates at "unknown": a record restored from a version-1 file keeps the rule off.
    dst.frames_in_view = int32_t(std::min<int64_t>(
        kUnknownFramesInView, int64_t(dst.frames_in_view) + int64_t(src.frames_in_view)));
    dst.last_view_frame_index = std::max(dst.last_view_frame_index, src.last_view_frame_index);
    if (src.first_seen_utime < dst.first_seen_utime) {
      dst.first_seen_utime = src.first_seen_utime;
      dst.first_session = src.first_session;
    }
    if (src.last_seen_utime > dst.last_seen_utime) {
      dst.last_seen_utime = src.last_seen_utime;
      dst.last_session = src.last_session;
    }
    dst.sample.merge(src.sample);
    if (dst.state == InstanceState::kTentative) dst.state = src.state;
    records_.erase(it);
    ++records_erased_;
  }
  maybeConfirm(dst);
  return root;
}

uint32_t InstanceRegistry::splitOff(uint32_t id, const std::vector<octomap::OcTreeKey>& keys) {
  const uint32_t root = uf_.find(id);
  auto src_it = records_.find(root);
  if (root == 0 || src_it == records_.end()) return 0;
  std::vector<octomap::OcTreeKey> moved;
  for (const auto& key : keys)
    if (instanceAt(key) == root && std::find(moved.begin(), moved.end(), key) == moved.end())
      moved.push_back(key);
  const size_t total = src_it->second.footprint.size();
  if (moved.empty() || moved.size() >= total) return 0;
  InstanceRecord& from = src_it->second;  // std::map: stays valid as records are added
  const uint32_t part = createInstance(from.class_id, from.first_seen_utime, from.first_session);
  InstanceRecord& dst = records_.at(part);
  dst.state = from.state;
  dst.last_seen_utime = from.last_seen_utime;
  dst.last_session = from.last_session;
  dst.frames_seen = from.frames_seen;
  dst.last_frame_index = from.last_frame_index;
  dst.frames_in_view = from.frames_in_view;
  dst.last_view_frame_index = from.last_view_frame_index;
  const double share = double(moved.size()) / double(total);
  const auto moved_points = int64_t(std::llround(share * double(from.points_seen)));
  dst.points_seen = moved_points;
  from.points_seen -= moved_points;
  dst.equivalent_points = share * from.equivalent_points;
  from.equivalent_points -= dst.equivalent_points;
  for (const auto& key : moved) assignVoxel(key, part);
  dst.sample = from.sample.splitOff(
      [&](const Eigen::Vector3f& p) {
        octomap::OcTreeKey key;
        return keyOf(p.cast<double>(), &key) && instanceAt(key) == part;
      },
      sampleSeed(part));
  // The old record's key box stays (a superset: it never shrinks); the index learns the new one.
  index_stale_.push_back(part);
  // The part is a distinct object from the rest and from everything the rest was distinct from.
  const std::vector<uint32_t> distinct = uf_.cannotSet(root);
  for (uint32_t other : distinct) uf_.addCannotLink(part, other);
  uf_.addCannotLink(root, part);
  return part;
}

uint32_t InstanceRegistry::instanceAt(const octomap::OcTreeKey& key) const {
  auto it = voxel_owner_.find(packKey(key));
  return it == voxel_owner_.end() ? 0 : it->second.root;
}

void InstanceRegistry::removeFromFootprint(uint64_t packed, const Slot& slot) {
  auto rec = records_.find(slot.root);
  if (rec != records_.end()) {
    auto& fp = rec->second.footprint;
    if (slot.pos + 1 != fp.size()) {
      fp[slot.pos] = fp.back();
      voxel_owner_.at(packKey(fp[slot.pos])).pos = slot.pos;
    }
    fp.pop_back();
  }
  voxel_owner_.erase(packed);
}

void InstanceRegistry::assignVoxel(const octomap::OcTreeKey& key, uint32_t id) {
  const uint64_t packed = packKey(key);
  const uint32_t root = id == 0 ? 0 : uf_.find(id);
  auto it = voxel_owner_.find(packed);
  if (it != voxel_owner_.end()) {
    if (it->second.root == root) return;
    const Slot old = it->second;
    removeFromFootprint(packed, old);
  }
  if (root == 0) return;
  auto rec = records_.find(root);
  if (rec == records_.end()) return;
  voxel_owner_[packed] = Slot{root, static_cast<uint32_t>(rec->second.footprint.size())};
  rec->second.footprint.push_back(key);
  if (rec->second.extendBounds(key)) index_stale_.push_back(root);
}

size_t InstanceRegistry::discardStaleTentative(int64_t frame_index, int64_t max_idle_frames) {
  size_t discarded = 0;
  for (auto it = records_.begin(); it != records_.end();) {
    const InstanceRecord& r = it->second;
    if (r.state != InstanceState::kTentative ||
        frame_index - r.last_frame_index <= max_idle_frames) {
      ++it;
      continue;
    }
    for (const auto& key : r.footprint) voxel_owner_.erase(packKey(key));
    uf_.dropCannotLinks(it->first);
    index_stale_.push_back(it->first);
    it = records_.erase(it);
    ++discarded;
    ++records_erased_;
  }
  return discarded;
}

Eigen::AlignedBox3d InstanceRegistry::keyBoundsBox(const InstanceRecord& r) const {
  Eigen::AlignedBox3d box;
  for (int a = 0; a < 3; ++a)
    if (r.bounds_lo[a] > r.bounds_hi[a]) return box;
  for (int a = 0; a < 3; ++a) {
    box.min()[a] = (double(r.bounds_lo[a]) - 32768.0) * resolution_;
    box.max()[a] = (double(r.bounds_hi[a]) + 1.0 - 32768.0) * resolution_;
  }
  return box;
}

void InstanceRegistry::syncIndex() {
  if (index_stale_.empty()) return;
  std::sort(index_stale_.begin(), index_stale_.end());
  index_stale_.erase(std::unique(index_stale_.begin(), index_stale_.end()), index_stale_.end());
  for (uint32_t id : index_stale_) {
    auto it = records_.find(id);
    if (it == records_.end())
      index_.erase(id);
    else
      index_.set(id, keyBoundsBox(it->second));
  }
  index_stale_.clear();
}

void InstanceRegistry::rootsNear(const Eigen::AlignedBox3d& region, std::vector<uint32_t>* roots) {
  syncIndex();
  index_.query(region, &index_ids_);
  roots->assign(index_ids_.begin(), index_ids_.end());
}

void InstanceRegistry::maybeConfirm(InstanceRecord& r) const {
  if (r.state != InstanceState::kTentative || r.frames_seen < params_.min_frames) return;
  const bool enough_points = r.equivalent_points >= params_.n_discard;
  if (enough_points || consistentWith(r, params_.min_frames, params_.consistent_points_share))
    r.state = InstanceState::kPresent;
}

bool InstanceRegistry::foundConsistently(const InstanceRecord& r) const {
  return params_.consistent_frames_share > 0 && r.frames_in_view != kUnknownFramesInView &&
         double(r.frames_seen) >= params_.consistent_frames_share * double(r.frames_in_view);
}

bool InstanceRegistry::consistentWith(const InstanceRecord& r, int min_frames,
                                      double points_share) const {
  return r.state == InstanceState::kTentative && r.frames_seen >= min_frames &&
         r.equivalent_points >= points_share * params_.n_discard && foundConsistently(r);
}

bool InstanceRegistry::awaitsFreshSpace(uint32_t id) const {
  const InstanceRecord* r = instance(id);
  return r && params_.fresh_points_share > 0 &&
         consistentWith(*r, params_.min_frames, params_.fresh_points_share);
}

std::vector<uint32_t> InstanceRegistry::confirmApartAtPassEnd(const std::string& session) {
  std::vector<uint32_t> apart;
  if (params_.apart_points_share <= 0) return apart;
  for (const auto& [id, r] : records_)
    if (r.last_session == session && !r.footprint.empty() &&
        (consistentWith(r, params_.apart_frames, params_.apart_points_share) ||
         (params_.apart_large_points_share > 0 &&
          consistentWith(r, params_.apart_large_frames, params_.apart_large_points_share))))
      apart.push_back(id);
  apart.erase(std::remove_if(apart.begin(), apart.end(),
                             [&](uint32_t id) {
                               return largestShareInConfirmedBox(id) > params_.apart_max_inside;
                             }),
              apart.end());
  for (uint32_t id : apart) records_.at(id).state = InstanceState::kPresent;
  return apart;
}

double InstanceRegistry::largestShareInConfirmedBox(uint32_t id) {
  const InstanceRecord* r = instance(id);
  Eigen::Vector3d lo, hi;
  if (!r || !bbox(r->id, &lo, &hi)) return 0;
  const uint32_t root = r->id;
  std::vector<uint32_t> near;
  rootsNear(Eigen::AlignedBox3d(lo, hi), &near);
  size_t most = 0;
  for (uint32_t other : near) {
    const InstanceRecord* o = instance(other);
    octomap::OcTreeKey a, b;  // its box without its stray voxels, in keys
    if (!o || o->id == root || !o->confirmed() || o->class_id != r->class_id ||
        !coreKeyBox(*o, params_.apart_stray_voxels, &a, &b))
      continue;
    size_t inside = 0;
    for (const auto& k : r->footprint)
      if (k[0] >= a[0] && k[0] <= b[0] && k[1] >= a[1] && k[1] <= b[1] && k[2] >= a[2] &&
          k[2] <= b[2])
        ++inside;
    most = std::max(most, inside);
  }
  return double(most) / double(r->footprint.size());
}

void InstanceRegistry::recordInView(uint32_t id, int64_t frame_index) {
  InstanceRecord* r = mutableRecord(id);
  if (!r || frame_index == r->last_view_frame_index) return;
  r->last_view_frame_index = frame_index;
  if (r->frames_in_view < kUnknownFramesInView) ++r->frames_in_view;
}

void InstanceRegistry::recordObservation(uint32_t id, int64_t frame_index, int64_t points,
                                         double equivalent_points, int64_t utime,
                                         const std::string& session) {
  InstanceRecord* r = mutableRecord(id);
  if (!r) return;
  r->points_seen += points;
  r->equivalent_points += equivalent_points;
  if (frame_index != r->last_frame_index) {
    ++r->frames_seen;
    r->last_frame_index = frame_index;
  }
  if (utime >= r->last_seen_utime) {
    r->last_seen_utime = utime;
    r->last_session = session;
  }
  maybeConfirm(*r);
}

PointReservoir* InstanceRegistry::sampleOf(uint32_t id) {
  InstanceRecord* r = mutableRecord(id);
  return r ? &r->sample : nullptr;
}

void InstanceRegistry::setState(uint32_t id, InstanceState state) {
  if (InstanceRecord* r = mutableRecord(id)) r->state = state;
}

bool InstanceRegistry::keyOf(const Eigen::Vector3d& p, octomap::OcTreeKey* key) const {
  // OctoMap's coordToKey: floor(x / resolution) + 32768, within the 16-bit key range.
  const double kx = std::floor(p.x() / resolution_) + 32768.0,
               ky = std::floor(p.y() / resolution_) + 32768.0,
               kz = std::floor(p.z() / resolution_) + 32768.0;
  if (!(kx >= 0 && kx < 65536 && ky >= 0 && ky < 65536 && kz >= 0 && kz < 65536)) return false;
  *key = octomap::OcTreeKey(uint16_t(kx), uint16_t(ky), uint16_t(kz));
  return true;
}

Eigen::Vector3d InstanceRegistry::voxelCenter(const octomap::OcTreeKey& key) const {
  // OctoMap's keyToCoord at full depth: (key - 32768 + 0.5) * resolution.
  return Eigen::Vector3d((int(key[0]) - 32768 + 0.5) * resolution_,
                         (int(key[1]) - 32768 + 0.5) * resolution_,
                         (int(key[2]) - 32768 + 0.5) * resolution_);
}

bool InstanceRegistry::footprintKeyBox(const InstanceRecord& r, octomap::OcTreeKey* lo,
                                       octomap::OcTreeKey* hi) {
  if (r.footprint.empty()) return false;
  *lo = octomap::OcTreeKey(65535, 65535, 65535);
  *hi = octomap::OcTreeKey(0, 0, 0);
  for (const auto& k : r.footprint)
    for (int a = 0; a < 3; ++a) {
      (*lo)[a] = std::min((*lo)[a], k[a]);
      (*hi)[a] = std::max((*hi)[a], k[a]);
    }
  return true;
}

bool InstanceRegistry::ownsVoxelNear(const octomap::OcTreeKey& key, uint32_t root,
                                     int radius) const {
  const auto ownsWithin = [&](int r) {
    for (int dx = -r; dx <= r; ++dx)
      for (int dy = -r; dy <= r; ++dy)
        for (int dz = -r; dz <= r; ++dz) {
          const int x = key[0] + dx, y = key[1] + dy, z = key[2] + dz;
          if ((dx == 0 && dy == 0 && dz == 0) || x < 0 || y < 0 || z < 0 || x > 65535 ||
              y > 65535 || z > 65535)
            continue;
          const auto it =
              voxel_owner_.find(packKey(octomap::OcTreeKey(uint16_t(x), uint16_t(y), uint16_t(z))));
          if (it != voxel_owner_.end() && it->second.root == root) return true;
        }
    return false;
  };
  // The 26 neighbours first: nearly every voxel of an object has one, so the wider search runs
  // for the few that do not.
  return radius >= 1 && (ownsWithin(1) || (radius > 1 && ownsWithin(radius)));
}

bool InstanceRegistry::coreKeyBox(const InstanceRecord& r, int radius, octomap::OcTreeKey* lo,
                                  octomap::OcTreeKey* hi) const {
  if (radius <= 0) return footprintKeyBox(r, lo, hi);
  *lo = octomap::OcTreeKey(65535, 65535, 65535);
  *hi = octomap::OcTreeKey(0, 0, 0);
  bool any = false;
  for (const auto& k : r.footprint) {
    if (!ownsVoxelNear(k, r.id, radius)) continue;
    any = true;
    for (int a = 0; a < 3; ++a) {
      (*lo)[a] = std::min((*lo)[a], k[a]);
      (*hi)[a] = std::max((*hi)[a], k[a]);
    }
  }
  return any;
}

bool InstanceRegistry::bbox(uint32_t id, Eigen::Vector3d* min, Eigen::Vector3d* max) const {
  const InstanceRecord* r = instance(id);
  octomap::OcTreeKey lo, hi;
  if (!r || !footprintKeyBox(*r, &lo, &hi)) return false;
  for (int a = 0; a < 3; ++a) {
    (*min)[a] = (lo[a] - 32768) * resolution_;
    (*max)[a] = (hi[a] - 32768 + 1) * resolution_;
  }
  return true;
}

InstanceInfo InstanceRegistry::info(uint32_t id) const {
  InstanceInfo info;
  const InstanceRecord* r = instance(id);
  if (!r) return info;
  info.id = r->id;
  info.category = categories_.at(r->class_id).name;
  info.state = r->state;
  Eigen::Vector3d lo, hi;
  if (bbox(r->id, &lo, &hi))
    for (int a = 0; a < 3; ++a) {
      info.bbox_min[a] = lo[a];
      info.bbox_max[a] = hi[a];
    }
  info.voxel_count = static_cast<int32_t>(r->footprint.size());
  info.points_seen = r->points_seen;
  info.frames_seen = r->frames_seen;
  info.first_seen_utime = r->first_seen_utime;
  info.last_seen_utime = r->last_seen_utime;
  info.first_session = r->first_session;
  info.last_session = r->last_session;
  return info;
}

std::vector<InstanceInfo> InstanceRegistry::infos(bool confirmed_only) const {
  std::vector<InstanceInfo> out;
  for (const auto& [id, r] : records_)
    if (!confirmed_only || r.confirmed()) out.push_back(info(id));
  return out;
}

size_t InstanceRegistry::confirmedCount() const {
  size_t n = 0;
  for (const auto& [id, r] : records_) n += r.confirmed() ? 1 : 0;
  return n;
}

namespace {
constexpr char kTag[4] = {'C', 'M', 'I', 'R'};
// 2: frames_in_view and last_view_frame_index after last_frame_index.
constexpr uint32_t kVersion = 2;
}  // namespace

void InstanceRegistry::writeTo(std::ostream& os) const {
  binio::putHeader(os, kTag, kVersion);
  binio::put(os, resolution_);
  binio::put<uint32_t>(os, static_cast<uint32_t>(categories_.size()));
  for (const auto& c : categories_) {
    binio::putString(os, c.name);
    binio::put<uint8_t>(os, c.is_thing ? 1 : 0);
  }
  uf_.writeTo(os);
  binio::put<uint64_t>(os, records_.size());
  for (const auto& [id, r] : records_) {
    binio::put(os, r.id);
    binio::put(os, r.class_id);
    binio::put(os, static_cast<int8_t>(r.state));
    binio::put(os, r.points_seen);
    binio::put(os, r.equivalent_points);
    binio::put(os, r.frames_seen);
    binio::put(os, r.last_frame_index);
    binio::put(os, r.frames_in_view);
    binio::put(os, r.last_view_frame_index);
    binio::put(os, r.first_seen_utime);
    binio::put(os, r.last_seen_utime);
    binio::putString(os, r.first_session);
    binio::putString(os, r.last_session);
    std::vector<uint64_t> keys;
    keys.reserve(r.footprint.size());
    for (const auto& k : r.footprint) keys.push_back(packKey(k));
    binio::putVector(os, keys);
    r.sample.writeTo(os);
  }
}

InstanceRegistry InstanceRegistry::readFrom(std::istream& is) {
  const uint32_t version = binio::getHeader(is, kTag, kVersion, "instance registry");
  const double resolution = binio::get<double>(is, "registry resolution");
  if (!(resolution > 0 && resolution < 100))
    throw std::runtime_error("instance registry: implausible resolution");
  InstanceRegistry reg(resolution);
  const uint32_t n_cat = binio::get<uint32_t>(is, "category count");
  if (n_cat == 0 || n_cat > 0xFFFF)
    throw std::runtime_error("instance registry: bad category count");
  reg.categories_.clear();
  for (uint32_t i = 0; i < n_cat; ++i) {
    CategoryInfo c;
    c.name = binio::getString(is, "category name", 4096);
    c.is_thing = binio::get<uint8_t>(is, "category is_thing") != 0;
    reg.categories_.push_back(std::move(c));
  }
  reg.uf_ = InstanceUnionFind::readFrom(is);
  const uint64_t n = binio::get<uint64_t>(is, "instance count");
  if (n > reg.uf_.size()) throw std::runtime_error("instance registry: more records than ids");
  for (uint64_t i = 0; i < n; ++i) {
    InstanceRecord r;
    r.id = binio::get<uint32_t>(is, "instance id");
    if (!reg.uf_.isRoot(r.id))
      throw std::runtime_error("instance registry: record " + std::to_string(r.id) +
                               " is not a union-find root");
    r.class_id = binio::get<uint16_t>(is, "instance class");
    if (r.class_id >= reg.categories_.size())
      throw std::runtime_error("instance registry: record " + std::to_string(r.id) +
                               " has an unknown class id");
    const int8_t state = binio::get<int8_t>(is, "instance state");
    if (state < 0 || state > 3)
      throw std::runtime_error("instance registry: record " + std::to_string(r.id) +
                               " has an unknown state");
    r.state = static_cast<InstanceState>(state);
    r.points_seen = binio::get<int64_t>(is, "points_seen");
    r.equivalent_points = binio::get<double>(is, "equivalent points");
    r.frames_seen = binio::get<int32_t>(is, "frames_seen");
    r.last_frame_index = binio::get<int64_t>(is, "last frame index");
    if (version >= 2) {
      r.frames_in_view = binio::get<int32_t>(is, "frames_in_view");
      if (r.frames_in_view < 0 || r.frames_in_view > kUnknownFramesInView)
        throw std::runtime_error("instance registry: record " + std::to_string(r.id) +
                                 " has a bad frames_in_view");
      r.last_view_frame_index = binio::get<int64_t>(is, "last view frame index");
    } else {
      r.frames_in_view = kUnknownFramesInView;
    }
    r.first_seen_utime = binio::get<int64_t>(is, "first_seen_utime");
    r.last_seen_utime = binio::get<int64_t>(is, "last_seen_utime");
    r.first_session = binio::getString(is, "first_session", 4096);
    r.last_session = binio::getString(is, "last_session", 4096);
    const auto keys = binio::getVector<uint64_t>(is, "footprint", 1ull << 28);
    r.sample = PointReservoir::readFrom(is);
    for (uint64_t packed : keys) {
      if (reg.voxel_owner_.count(packed))
        throw std::runtime_error("instance registry: a voxel belongs to two instances");
      reg.voxel_owner_[packed] = Slot{r.id, static_cast<uint32_t>(r.footprint.size())};
      r.footprint.push_back(unpackKey(packed));
      r.extendBounds(r.footprint.back());
    }
    reg.index_stale_.push_back(r.id);
    reg.records_[r.id] = std::move(r);
  }
  // A state saved before discards dropped their cannot-links still holds links to discarded
  // instances (roots without a record): they name nothing that can be met again.
  for (uint32_t id = 1; id < reg.uf_.nextId(); ++id)
    if (reg.uf_.isRoot(id) && !reg.records_.count(id)) reg.uf_.dropCannotLinks(id);
  return reg;
}

}  // namespace changemon
