// KnnChangeClassifier::writeStateTo / readStateFrom: the classifier's per-session state in the
// daemon's snapshots (section "knn" of ChangePipeline).

#include <algorithm>
#include <sstream>
#include <stdexcept>

#include "detection/core/monitored_instance_io.h"
#include "detection/knn/knn_change_classifier.h"
#include "mapping/io/binary_stream.h"

namespace changemon {
namespace {

constexpr char kKnnTag[4] = {'C', 'M', 'K', 'N'};
constexpr uint32_t kKnnVersion = 1;
// Bounds on what a sane state holds, so a corrupt count is an error and not an allocation.
constexpr uint64_t kMaxInstances = 1u << 24;
constexpr uint64_t kMaxClasses = 1u << 16;
constexpr uint64_t kMaxPoints = 1ull << 28;  // per point list / cell map

void putPoints(std::ostream& os, const std::vector<Eigen::Vector3f>& points) {
  std::vector<float> flat;
  flat.reserve(points.size() * 3);
  for (const auto& p : points) flat.insert(flat.end(), {p.x(), p.y(), p.z()});
  binio::putVector(os, flat);
}

std::vector<Eigen::Vector3f> getPoints(std::istream& is, const std::string& what) {
  const std::vector<float> flat = binio::getVector<float>(is, what.c_str(), kMaxPoints * 3);
  if (flat.size() % 3 != 0)
    throw std::runtime_error(what + ": " + std::to_string(flat.size()) +
                             " coordinates, not a multiple of 3");
  std::vector<Eigen::Vector3f> points(flat.size() / 3);
  for (size_t i = 0; i < points.size(); ++i)
    points[i] = Eigen::Vector3f(flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]);
  return points;
}

void putBox(std::ostream& os, const Eigen::AlignedBox3d& box) {
  for (int a = 0; a < 3; ++a) binio::put(os, box.min()[a]);
  for (int a = 0; a < 3; ++a) binio::put(os, box.max()[a]);
}

Eigen::AlignedBox3d getBox(std::istream& is, const char* what) {
  Eigen::AlignedBox3d box;
  for (int a = 0; a < 3; ++a) box.min()[a] = binio::get<double>(is, what);
  for (int a = 0; a < 3; ++a) box.max()[a] = binio::get<double>(is, what);
  return box;
}

bool getFlag(std::istream& is, const char* what) {
  const auto v = binio::get<uint8_t>(is, what);
  if (v > 1)
    throw std::runtime_error(std::string(what) + ": not a flag (" + std::to_string(v) + ")");
  return v != 0;
}

void checkClass(int32_t c, size_t classes, const std::string& what) {
  if (c < -1 || c >= static_cast<int32_t>(classes))
    throw std::runtime_error(what + ": unknown class id " + std::to_string(c));
}

}  // namespace

// The cell maps in key order (their iteration order depends on the insertion history), the
// points only: each key is the cell of its point.
void KnnChangeClassifier::putCells(std::ostream& os, const CellMap& cells) {
  std::vector<uint64_t> keys;
  keys.reserve(cells.size());
  for (const auto& [key, value] : cells) keys.push_back(key);
  std::sort(keys.begin(), keys.end());
  binio::put<uint64_t>(os, keys.size());
  for (uint64_t key : keys) {
    const auto& [p, c] = cells.at(key);
    for (int a = 0; a < 3; ++a) binio::put(os, p[a]);
    binio::put(os, c);
  }
}

KnnChangeClassifier::CellMap KnnChangeClassifier::getCells(std::istream& is,
                                                           const std::string& what,
                                                           size_t classes) {
  const uint64_t n = binio::get<uint64_t>(is, (what + " count").c_str());
  if (n > kMaxPoints) throw std::runtime_error(what + ": implausible count " + std::to_string(n));
  const std::string cell = what + " cell";
  CellMap cells;
  cells.reserve(static_cast<size_t>(n));
  for (uint64_t i = 0; i < n; ++i) {
    Eigen::Vector3f p;
    for (int a = 0; a < 3; ++a) p[a] = binio::get<float>(is, cell.c_str());
    const auto c = binio::get<int32_t>(is, cell.c_str());
    checkClass(c, classes, cell);
    if (!cells.emplace(cellKey(p), std::make_pair(p, c)).second)
      throw std::runtime_error(what + ": two points in one cell");
  }
  return cells;
}

void KnnChangeClassifier::writeStateTo(std::ostream& os) const {
  binio::putHeader(os, kKnnTag, kKnnVersion);
  binio::putString(os, session_);
  binio::put(os, session_start_utime_);
  binio::put(os, frames_in_session_);
  binio::put<uint8_t>(os, evaluated_since_frame_);
  binio::put(os, last_frame_.utime);
  binio::putString(os, last_frame_.rig_id);
  binio::putString(os, last_frame_.session_id);
  binio::put(os, last_frame_.seq);

  std::vector<std::pair<int32_t, std::string>> classes;  // by id
  for (const auto& [name, id] : class_ids_) classes.emplace_back(id, name);
  std::sort(classes.begin(), classes.end());
  binio::put<uint64_t>(os, classes.size());
  for (const auto& [id, name] : classes) binio::putString(os, name);  // ids are 0..n-1

  binio::put<uint64_t>(os, instances_.size());
  for (const auto& [id, inst] : instances_) {
    writeMonitoredInstance(os, inst.info);
    putPoints(os, inst.sample);
    putPoints(os, inst.reference);
    putBox(os, inst.reference_box);
    binio::put<uint8_t>(os, inst.has_reference);
    putPoints(os, inst.fresh);
    binio::putVector(os, inst.fresh_class);
    binio::put(os, inst.fresh_seen);
    std::ostringstream rng;
    rng << inst.rng;
    binio::putString(os, rng.str());
    binio::put<uint8_t>(os, inst.removed);
    binio::put<uint8_t>(os, inst.added_decided);
    binio::put<uint8_t>(os, inst.added);
    binio::put<uint8_t>(os, inst.evaluated);
    binio::put(os, inst.last_fresh_utime);
    binio::put<uint8_t>(os, inst.last.removed);
    binio::put(os, inst.last.fresh_points);
    binio::put<uint8_t>(os, inst.last.too_few_points);
    binio::put(os, inst.last.matches);
    binio::put(os, inst.last.ratio);
  }
  putCells(os, earlier_points_);
  putCells(os, session_points_);
}

void KnnChangeClassifier::readStateFrom(std::istream& is) {
  KnnChangeClassifier r(config_);
  binio::getHeader(is, kKnnTag, kKnnVersion, "knn classifier state");
  r.session_ = binio::getString(is, "knn session", 4096);
  r.session_start_utime_ = binio::get<int64_t>(is, "knn session start");
  r.frames_in_session_ = binio::get<int64_t>(is, "knn frames in session");
  if (r.frames_in_session_ < 0) throw std::runtime_error("knn frames in session: negative");
  r.evaluated_since_frame_ = getFlag(is, "knn evaluated flag");
  r.last_frame_.utime = binio::get<int64_t>(is, "knn last frame utime");
  r.last_frame_.rig_id = binio::getString(is, "knn last frame rig", 4096);
  r.last_frame_.session_id = binio::getString(is, "knn last frame session", 4096);
  r.last_frame_.seq = binio::get<int64_t>(is, "knn last frame seq");

  const uint64_t classes = binio::get<uint64_t>(is, "knn class count");
  if (classes > kMaxClasses)
    throw std::runtime_error("knn class count: implausible " + std::to_string(classes));
  for (uint64_t i = 0; i < classes; ++i) {
    std::string name = binio::getString(is, "knn class name", 4096);
    if (name.empty() || !r.class_ids_.emplace(name, static_cast<int32_t>(i)).second)
      throw std::runtime_error("knn class name: empty or listed twice ('" + name + "')");
  }

  const uint64_t n = binio::get<uint64_t>(is, "knn instance count");
  if (n > kMaxInstances)
    throw std::runtime_error("knn instance count: implausible " + std::to_string(n));
  for (uint64_t i = 0; i < n; ++i) {
    Instance inst;
    inst.info = readMonitoredInstance(is, "knn instance");
    const std::string what = "knn instance " + std::to_string(inst.info.id);
    inst.sample = getPoints(is, what + " sample");
    inst.reference = getPoints(is, what + " reference");
    inst.reference_box = getBox(is, (what + " reference box").c_str());
    inst.has_reference = getFlag(is, (what + " reference flag").c_str());
    inst.fresh = getPoints(is, what + " fresh points");
    inst.fresh_class = binio::getVector<int32_t>(is, (what + " fresh classes").c_str(), kMaxPoints);
    if (inst.fresh_class.size() != inst.fresh.size())
      throw std::runtime_error(what + " fresh classes: " + std::to_string(inst.fresh_class.size()) +
                               " for " + std::to_string(inst.fresh.size()) + " points");
    for (int32_t c : inst.fresh_class) checkClass(c, classes, what + " fresh classes");
    inst.fresh_seen = binio::get<int64_t>(is, (what + " fresh seen").c_str());
    if (inst.fresh_seen < static_cast<int64_t>(inst.fresh.size()))
      throw std::runtime_error(what + " fresh seen: " + std::to_string(inst.fresh_seen) +
                               " < kept points " + std::to_string(inst.fresh.size()));
    {
      std::istringstream rng(binio::getString(is, (what + " rng").c_str(), 1u << 16));
      rng >> inst.rng;
      if (rng.fail()) throw std::runtime_error(what + " rng: unreadable generator state");
    }
    inst.removed = getFlag(is, (what + " removed flag").c_str());
    inst.added_decided = getFlag(is, (what + " added flags").c_str());
    inst.added = getFlag(is, (what + " added flags").c_str());
    inst.evaluated = getFlag(is, (what + " evaluated flag").c_str());
    inst.last_fresh_utime = binio::get<int64_t>(is, (what + " last fresh utime").c_str());
    const std::string last = what + " last classification";
    inst.last.removed = getFlag(is, last.c_str());
    inst.last.fresh_points = binio::get<int64_t>(is, last.c_str());
    inst.last.too_few_points = getFlag(is, last.c_str());
    inst.last.matches = binio::get<int64_t>(is, last.c_str());
    inst.last.ratio = binio::get<double>(is, last.c_str());
    const int64_t id = inst.info.id;
    if (!r.instances_.emplace(id, std::move(inst)).second)
      throw std::runtime_error(what + ": listed twice");
  }
  r.earlier_points_ = getCells(is, "knn earlier session points", classes);
  r.session_points_ = getCells(is, "knn session points", classes);
  *this = std::move(r);
}

}  // namespace changemon
