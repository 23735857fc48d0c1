#include "detection/decision/ray_change_memory.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

#include "detection/core/linked_components.h"
#include "mapping/io/binary_stream.h"

namespace changemon {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr int kCellsPerSide = 4;
constexpr char kTag[4] = {'C', 'M', 'R', 'C'};
constexpr uint32_t kVersion = 3;  // 2: the frame counts; 3: the coarse presents

bool intersects(const DirectionSet& a, const DirectionSet& b) {
  return (a[0] & b[0]) != 0 || (a[1] & b[1]) != 0;
}
void insert(DirectionSet& set, int cell) { set[size_t(cell / 64)] |= uint64_t{1} << (cell % 64); }
DirectionSet single(int cell) {
  DirectionSet set{};
  insert(set, cell);
  return set;
}
bool empty(const DirectionSet& set) { return set[0] == 0 && set[1] == 0; }
// A direction set as writeTo puts it, with no bit beyond the cells.
DirectionSet readDirections(std::istream& is) {
  DirectionSet set{};
  for (uint64_t& w : set) w = binio::get<uint64_t>(is, "ray directions");
  if (set[1] >> (kDirectionCells - 64))
    throw std::runtime_error("ray change memory: a direction cell beyond the " +
                             std::to_string(kDirectionCells));
  return set;
}
constexpr uint16_t kMaxFrames = 0xffff;
uint16_t saturatedSum(uint16_t a, uint16_t b) {
  return uint16_t(std::min<uint32_t>(kMaxFrames, uint32_t(a) + b));
}
}  // namespace

int directionCell(const Eigen::Vector3f& d) {
  // The face of the largest component, then the two others over it, spaced evenly in angle.
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if (std::abs(d[a]) > std::abs(d[axis])) axis = a;
  const float major = std::abs(d[axis]);
  if (!(major > 0)) return 0;
  const int face = 2 * axis + (d[axis] < 0 ? 1 : 0);
  int uv[2];
  for (int k = 0; k < 2; ++k) {
    const float minor = d[(axis + 1 + k) % 3] / major;        // in [-1, 1]
    const double t = (std::atan(minor) / (kPi / 4) + 1) / 2;  // in [0, 1]
    uv[k] = std::clamp(int(t * kCellsPerSide), 0, kCellsPerSide - 1);
  }
  return (face * kCellsPerSide + uv[0]) * kCellsPerSide + uv[1];
}

Eigen::Vector3f directionCellCentre(int cell) {
  const int face = cell / (kCellsPerSide * kCellsPerSide);
  const int u = (cell / kCellsPerSide) % kCellsPerSide, v = cell % kCellsPerSide;
  const int axis = face / 2;
  Eigen::Vector3f d;
  d[axis] = face % 2 ? -1.0f : 1.0f;
  const int uv[2] = {u, v};
  for (int k = 0; k < 2; ++k)
    d[(axis + 1 + k) % 3] = float(std::tan(((uv[k] + 0.5) / kCellsPerSide * 2 - 1) * (kPi / 4)));
  return d.normalized();
}

std::array<DirectionSet, kDirectionCells> RayChangeParams::nearTable(double max_angle_deg) {
  std::array<DirectionSet, kDirectionCells> table{};
  const double cos_max = std::cos(max_angle_deg * kPi / 180.0);
  for (int a = 0; a < kDirectionCells; ++a)
    for (int b = 0; b < kDirectionCells; ++b)
      if (directionCellCentre(a).dot(directionCellCentre(b)) >= cos_max - 1e-6)
        insert(table[size_t(a)], b);
  return table;
}

void RayChangeParams::setMaxAngle(double max_angle_deg) { near_ = nearTable(max_angle_deg); }

RayChangeMemory::Key RayChangeMemory::keyOf(const Eigen::Vector3f& p) {
  return {int32_t(std::lround(p.x() * 1000.0)), int32_t(std::lround(p.y() * 1000.0)),
          int32_t(std::lround(p.z() * 1000.0))};
}

Eigen::Vector3f RayChangeMemory::positionOf(const Key& k) {
  return Eigen::Vector3f(float(k[0] * 0.001), float(k[1] * 0.001), float(k[2] * 0.001));
}

RayChangeMemory::PositionRays* RayChangeMemory::find(const Key& key) {
  auto it = std::lower_bound(positions_.begin(), positions_.end(), key,
                             [](const PositionRays& v, const Key& k) { return v.key < k; });
  return it != positions_.end() && it->key == key ? &*it : nullptr;
}

const RayChangeMemory::PositionRays* RayChangeMemory::find(const Key& key) const {
  return const_cast<RayChangeMemory*>(this)->find(key);
}

void RayChangeMemory::record(const Key& key, const Eigen::Vector3f& dir, bool present,
                             int64_t utime, const RayChangeParams& params, bool coarse) {
  auto it = std::lower_bound(positions_.begin(), positions_.end(), key,
                             [](const PositionRays& v, const Key& k) { return v.key < k; });
  if (it == positions_.end() || it->key != key) {
    PositionRays fresh;
    fresh.key = key;
    it = positions_.insert(it, fresh);
  }
  PositionRays& v = *it;
  uint16_t& frames = present ? v.now_present_frames : v.now_gone_frames;
  if (frames < kMaxFrames) ++frames;
  const int cell = directionCell(dir);
  const DirectionSet& near = params.near(cell);
  if (present && coarse) {
    if (v.now_coarse_frames < kMaxFrames) ++v.now_coarse_frames;
    insert(v.now_present_coarse, cell);
    v.now_present_utime = utime;
    return;
  }
  if (present) {
    if (intersects(v.gone_counted, near) && v.back_frames < 255) ++v.back_frames;
    // Seen present along these rays after all: the gone counts near them do not hold.
    for (size_t i = 0; i < v.gone_cell.size(); ++i)
      if (v.gone_count[i] > 0 && intersects(near, single(v.gone_cell[i]))) v.gone_count[i] = 0;
    insert(v.now_present, cell);
    v.now_present_utime = utime;
    return;
  }
  insert(v.now_gone, cell);
  if (intersects(v.now_present, near) || !intersects(v.earlier_present, near) ||
      intersects(v.earlier_gone, near))
    return;
  if (v.first_gone_utime == 0) v.first_gone_utime = utime;
  // Count it in its cell's slot; with all four slots taken, in the slot of fewest.
  size_t slot = v.gone_cell.size();
  for (size_t i = 0; i < v.gone_cell.size(); ++i)
    if (v.gone_count[i] > 0 && v.gone_cell[i] == cell) slot = i;
  if (slot == v.gone_cell.size()) {
    slot = 0;
    for (size_t i = 1; i < v.gone_cell.size(); ++i)
      if (v.gone_count[i] < v.gone_count[slot]) slot = i;
    v.gone_cell[slot] = uint8_t(cell);
    v.gone_count[slot] = 0;
  }
  if (v.gone_count[slot] < 255) ++v.gone_count[slot];
}

bool RayChangeMemory::goneEnough(const PositionRays& v, const RayChangeParams& params) {
  const int32_t per_coarse = std::max(0, params.gone_per_coarse_present);
  return goneFrames(v) >= std::max(params.min_gone_frames, per_coarse * v.now_coarse_frames);
}

bool RayChangeMemory::seenPresentNow(const PositionRays& v) {
  return !empty(v.now_present) || !empty(v.now_present_coarse);
}

int32_t RayChangeMemory::goneFrames(const PositionRays& v) {
  int32_t n = 0;
  for (uint8_t c : v.gone_count) n += c;
  return n;
}

void RayChangeMemory::startPass() {
  for (PositionRays& v : positions_) {
    for (int w = 0; w < 2; ++w) {
      v.earlier_present[size_t(w)] |= v.now_present[size_t(w)] | v.now_present_coarse[size_t(w)];
      v.earlier_gone[size_t(w)] |= v.now_gone[size_t(w)];
    }
    if (seenPresentNow(v)) v.last_present_utime = v.now_present_utime;
    v.earlier_present_frames = saturatedSum(v.earlier_present_frames, v.now_present_frames);
    v.earlier_gone_frames = saturatedSum(v.earlier_gone_frames, v.now_gone_frames);
    v.now_present_frames = 0;
    v.now_gone_frames = 0;
    v.now_present = DirectionSet{};
    v.now_present_coarse = DirectionSet{};
    v.now_coarse_frames = 0;
    v.now_gone = DirectionSet{};
    v.gone_cell = {};
    v.gone_count = {};
    v.first_gone_utime = 0;
    v.now_present_utime = 0;
  }
}

bool RayChangeMemory::mostlyGoneBefore(const Key& key, int min_frames, double share) const {
  const PositionRays* v = find(key);
  if (!v) return false;
  const int gone = v->earlier_gone_frames, seen = gone + v->earlier_present_frames;
  return gone >= min_frames && gone >= share * seen;
}

void RayChangeMemory::forgetEarlierFrames() {
  for (PositionRays& v : positions_) {
    v.earlier_present_frames = 0;
    v.earlier_gone_frames = 0;
  }
}

bool RayChangeMemory::gone(const Key& key, const RayChangeParams& params) const {
  const PositionRays* v = find(key);
  return v && goneEnough(*v, params);
}

std::vector<RayChangeMemory::Key> RayChangeMemory::gonePart(const RayChangeParams& params) const {
  std::vector<Key> gone_keys;
  for (const PositionRays& v : positions_)
    if (goneEnough(v, params)) gone_keys.push_back(v.key);
  if (int(gone_keys.size()) < params.min_part_positions) return {};
  std::vector<Eigen::Vector3f> at;
  for (const Key& k : gone_keys) at.push_back(positionOf(k));
  // The largest component; of equal ones the first in key order (deterministic).
  std::vector<Key> best;
  for (const std::vector<size_t>& component : linkedComponents(at, params.link_distance)) {
    if (component.size() <= best.size()) continue;
    best.clear();
    for (size_t i : component) best.push_back(gone_keys[i]);
  }
  if (int(best.size()) < params.min_part_positions) return {};
  // The map's voxel grid: floor(position / size), of the position as the part reports it
  // (positionOf), as the map's keys are taken when the part is split off.
  const auto voxelOf = [&](const Key& k) {
    const Eigen::Vector3f p = positionOf(k);
    std::array<int64_t, 3> v;
    for (int a = 0; a < 3; ++a)
      v[size_t(a)] = int64_t(std::floor(double(p[a]) / params.voxel_size));
    return v;
  };
  // A voxel that also holds a position this pass saw present is the seam with the rest, which
  // keeps it when the part is split off: it does not count.
  std::set<std::array<int64_t, 3>> kept;
  for (const PositionRays& v : positions_)
    if (seenPresentNow(v) && !std::binary_search(best.begin(), best.end(), v.key))
      kept.insert(voxelOf(v.key));
  std::set<std::array<int64_t, 3>> voxels;
  for (const Key& k : best) {
    const std::array<int64_t, 3> v = voxelOf(k);
    if (!kept.count(v)) voxels.insert(v);
  }
  if (int(voxels.size()) < params.min_part_voxels) return {};
  return best;
}

std::vector<RayChangeMemory::Key> RayChangeMemory::presentNowKeys() const {
  std::vector<Key> keys;
  for (const PositionRays& v : positions_)
    if (seenPresentNow(v)) keys.push_back(v.key);
  return keys;
}

int32_t RayChangeMemory::backAlongGoneRays(int32_t frames) const {
  int32_t n = 0;
  for (const PositionRays& v : positions_) n += v.back_frames >= frames ? 1 : 0;
  return n;
}

RayChangeMemory RayChangeMemory::extract(const std::vector<Key>& keys) {
  RayChangeMemory part;
  for (const PositionRays& v : positions_) {
    if (!std::binary_search(keys.begin(), keys.end(), v.key)) continue;
    part.positions_.push_back(v);
    // The rays that count as having seen it gone, for its return (backAlongGoneRays).
    for (size_t i = 0; i < v.gone_cell.size(); ++i)
      if (v.gone_count[i] > 0) insert(part.positions_.back().gone_counted, v.gone_cell[i]);
  }
  erase(keys);
  return part;
}

void RayChangeMemory::erase(const std::vector<Key>& keys) {
  positions_.erase(std::remove_if(positions_.begin(), positions_.end(),
                                  [&](const PositionRays& v) {
                                    return std::binary_search(keys.begin(), keys.end(), v.key);
                                  }),
                   positions_.end());
}

int64_t RayChangeMemory::firstGoneUtime(const std::vector<Key>& keys) const {
  int64_t first = 0;
  for (const Key& k : keys)
    if (const PositionRays* v = find(k); v && v->first_gone_utime != 0)
      first = first == 0 ? v->first_gone_utime : std::min(first, v->first_gone_utime);
  return first;
}

int32_t RayChangeMemory::minGoneFrames(const std::vector<Key>& keys) const {
  int32_t fewest = 0;
  bool any = false;
  for (const Key& k : keys) {
    const PositionRays* v = find(k);
    const int32_t n = v ? goneFrames(*v) : 0;
    fewest = any ? std::min(fewest, n) : n;
    any = true;
  }
  return fewest;
}

int64_t RayChangeMemory::lastPresentUtime(const std::vector<Key>& keys) const {
  int64_t last = 0;
  for (const Key& k : keys)
    if (const PositionRays* v = find(k)) last = std::max(last, v->last_present_utime);
  return last;
}

void RayChangeMemory::writeTo(std::ostream& os) const {
  binio::putHeader(os, kTag, kVersion);
  binio::put<uint64_t>(os, positions_.size());
  for (const PositionRays& v : positions_) {
    for (int32_t c : v.key) binio::put(os, c);
    for (const DirectionSet* d :
         {&v.earlier_present, &v.earlier_gone, &v.now_present, &v.now_gone, &v.gone_counted})
      for (uint64_t w : *d) binio::put(os, w);
    for (size_t i = 0; i < v.gone_cell.size(); ++i) {
      binio::put(os, v.gone_cell[i]);
      binio::put(os, v.gone_count[i]);
    }
    binio::put(os, v.back_frames);
    binio::put(os, v.first_gone_utime);
    binio::put(os, v.last_present_utime);
    binio::put(os, v.now_present_utime);
    for (uint16_t c :
         {v.earlier_present_frames, v.earlier_gone_frames, v.now_present_frames, v.now_gone_frames})
      binio::put(os, c);
    for (uint64_t w : v.now_present_coarse) binio::put(os, w);
    binio::put(os, v.now_coarse_frames);
  }
}

RayChangeMemory RayChangeMemory::readFrom(std::istream& is) {
  const uint32_t version = binio::getHeader(is, kTag, kVersion, "ray change memory");
  const uint64_t n = binio::get<uint64_t>(is, "ray change position count");
  if (n > (1u << 24)) throw std::runtime_error("ray change memory: implausible position count");
  RayChangeMemory m;
  m.positions_.resize(n);
  for (PositionRays& v : m.positions_) {
    for (int32_t& c : v.key) c = binio::get<int32_t>(is, "ray change position key");
    for (DirectionSet* d :
         {&v.earlier_present, &v.earlier_gone, &v.now_present, &v.now_gone, &v.gone_counted})
      *d = readDirections(is);
    for (size_t i = 0; i < v.gone_cell.size(); ++i) {
      v.gone_cell[i] = binio::get<uint8_t>(is, "ray change gone cell");
      v.gone_count[i] = binio::get<uint8_t>(is, "ray change gone count");
      if (v.gone_cell[i] >= kDirectionCells)
        throw std::runtime_error("ray change memory: direction cell " +
                                 std::to_string(v.gone_cell[i]) + " of " +
                                 std::to_string(kDirectionCells));
    }
    v.back_frames = binio::get<uint8_t>(is, "ray change back frames");
    v.first_gone_utime = binio::get<int64_t>(is, "ray change utime");
    v.last_present_utime = binio::get<int64_t>(is, "ray change utime");
    v.now_present_utime = binio::get<int64_t>(is, "ray change utime");
    if (version < 2) continue;  // version 1 kept no frame counts: none before
    for (uint16_t* c : {&v.earlier_present_frames, &v.earlier_gone_frames, &v.now_present_frames,
                        &v.now_gone_frames})
      *c = binio::get<uint16_t>(is, "ray change frame count");
    if (version < 3) continue;  // version 2 told no coarse presents apart
    v.now_present_coarse = readDirections(is);
    v.now_coarse_frames = binio::get<uint16_t>(is, "ray change frame count");
    if (v.now_coarse_frames > v.now_present_frames)
      throw std::runtime_error("ray change memory: more coarse presents than presents");
  }
  for (size_t i = 1; i < m.positions_.size(); ++i)
    if (!(m.positions_[i - 1].key < m.positions_[i].key))
      throw std::runtime_error("ray change memory: positions out of order");
  return m;
}

}  // namespace changemon
