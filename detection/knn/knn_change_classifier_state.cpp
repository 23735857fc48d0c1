// KnnChangeClassifier::writeStateTo / readStateFrom: the classifier's per-pass state in the
// daemon's snapshots (section "knn" of ChangePipeline). Version 2 keeps a pass per rig;
// version 1 (one pass for the bus) loads as the pass of its last frame's rig.

#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "detection/core/monitored_instance_io.h"
#include "detection/knn/knn_change_classifier.h"
#include "mapping/io/binary_stream.h"

namespace changemon {
namespace {

constexpr char kKnnTag[4] = {'C', 'M', 'K', 'N'};
constexpr uint32_t kKnnVersion = 2;
// Bounds on what a sane state holds, so a corrupt count is an error and not an allocation.
constexpr uint64_t kMaxInstances = 1u << 24;
constexpr uint64_t kMaxClasses = 1u << 16;
constexpr uint64_t kMaxPoints = 1ull << 28;  // per point list / cell map
constexpr uint64_t kMaxRigs = 4096;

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

namespace {

void putFrameHeader(std::ostream& os, const DecodedFrame& f) {
  binio::put(os, f.utime);
  binio::putString(os, f.rig_id);
  binio::putString(os, f.session_id);
  binio::put(os, f.seq);
}

DecodedFrame getFrameHeader(std::istream& is, const std::string& what) {
  DecodedFrame f;
  f.utime = binio::get<int64_t>(is, (what + " utime").c_str());
  f.rig_id = binio::getString(is, (what + " rig").c_str(), 4096);
  f.session_id = binio::getString(is, (what + " session").c_str(), 4096);
  f.seq = binio::get<int64_t>(is, (what + " seq").c_str());
  return f;
}

std::vector<int32_t> getClasses(std::istream& is, const std::string& what, size_t points,
                                size_t classes) {
  std::vector<int32_t> c = binio::getVector<int32_t>(is, what.c_str(), kMaxPoints);
  if (c.size() != points)
    throw std::runtime_error(what + ": " + std::to_string(c.size()) + " for " +
                             std::to_string(points) + " points");
  for (int32_t v : c) checkClass(v, classes, what);
  return c;
}

// The class names, ids 0..n-1 in order; returns n.
uint64_t getClassTable(std::istream& is, std::unordered_map<std::string, int32_t>* ids) {
  const uint64_t classes = binio::getCount(is, "knn class count", kMaxClasses);
  for (uint64_t i = 0; i < classes; ++i) {
    std::string name = binio::getString(is, "knn class name", 4096);
    if (name.empty() || !ids->emplace(name, static_cast<int32_t>(i)).second)
      throw std::runtime_error("knn class name: empty or listed twice ('" + name + "')");
  }
  return classes;
}

int64_t getSeen(std::istream& is, const std::string& what, size_t kept) {
  const auto seen = binio::get<int64_t>(is, what.c_str());
  if (seen < static_cast<int64_t>(kept))
    throw std::runtime_error(what + ": " + std::to_string(seen) + " < kept points " +
                             std::to_string(kept));
  return seen;
}

}  // namespace

void KnnChangeClassifier::writeStateTo(std::ostream& os) const {
  binio::putHeader(os, kKnnTag, kKnnVersion);
  std::vector<std::pair<int32_t, std::string>> classes;  // by id
  for (const auto& [name, id] : class_ids_) classes.emplace_back(id, name);
  std::sort(classes.begin(), classes.end());
  binio::put<uint64_t>(os, classes.size());
  for (const auto& [id, name] : classes) binio::putString(os, name);  // ids are 0..n-1

  binio::put<uint64_t>(os, passes_.size());
  for (const auto& [rig, pass] : passes_) {
    binio::putString(os, rig);
    binio::putString(os, pass.session);
    binio::put(os, pass.start_utime);
    binio::put(os, pass.frames);
    binio::put<uint8_t>(os, pass.evaluated_since_frame);
    putFrameHeader(os, pass.last_frame);
    putCells(os, pass.points);
  }

  binio::put<uint64_t>(os, instances_.size());
  for (const auto& [id, inst] : instances_) {
    writeMonitoredInstance(os, inst.info);
    putPoints(os, inst.sample);
    binio::putString(os, inst.origin_rig);
    binio::put<uint64_t>(os, inst.views.size());
    for (const auto& [rig, view] : inst.views) {
      binio::putString(os, rig);
      putPoints(os, view.reference);
      putBox(os, view.reference_box);
      putPoints(os, view.fresh);
      binio::putVector(os, view.fresh_class);
      binio::put(os, view.fresh_seen);
    }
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
}

namespace {

// The fields after an instance's views, the same in both versions.
template <typename Instance>
void getDecision(std::istream& is, const std::string& what, Instance* inst) {
  {
    std::istringstream rng(binio::getString(is, (what + " rng").c_str(), 1u << 16));
    rng >> inst->rng;
    if (rng.fail()) throw std::runtime_error(what + " rng: unreadable generator state");
  }
  inst->removed = getFlag(is, (what + " removed flag").c_str());
  inst->added_decided = getFlag(is, (what + " added flags").c_str());
  inst->added = getFlag(is, (what + " added flags").c_str());
  inst->evaluated = getFlag(is, (what + " evaluated flag").c_str());
  inst->last_fresh_utime = binio::get<int64_t>(is, (what + " last fresh utime").c_str());
  const std::string last = what + " last classification";
  inst->last.removed = getFlag(is, last.c_str());
  inst->last.fresh_points = binio::get<int64_t>(is, last.c_str());
  inst->last.too_few_points = getFlag(is, last.c_str());
  inst->last.matches = binio::get<int64_t>(is, last.c_str());
  inst->last.ratio = binio::get<double>(is, last.c_str());
}

}  // namespace

KnnChangeClassifier::Instance KnnChangeClassifier::readInstanceHead(std::istream& is,
                                                                    std::string* what) {
  Instance inst;
  inst.info = readMonitoredInstance(is, "knn instance");
  *what = "knn instance " + std::to_string(inst.info.id);
  inst.sample = getPoints(is, *what + " sample");
  return inst;
}

void KnnChangeClassifier::addInstance(Instance inst, const std::string& what) {
  const int64_t id = inst.info.id;
  if (!instances_.emplace(id, std::move(inst)).second)
    throw std::runtime_error(what + ": listed twice");
}

void KnnChangeClassifier::readStateFrom(std::istream& is) {
  KnnChangeClassifier r(config_);
  const uint32_t version = binio::getHeader(is, kKnnTag, kKnnVersion, "knn classifier state");
  if (version == 1) {
    r.readVersion1(is);
    *this = std::move(r);
    return;
  }
  const uint64_t classes = getClassTable(is, &r.class_ids_);

  const uint64_t rigs = binio::getCount(is, "knn pass count", kMaxRigs);
  for (uint64_t i = 0; i < rigs; ++i) {
    std::string rig = binio::getString(is, "knn pass rig", 4096);
    const std::string what = "knn pass of rig '" + rig + "'";
    Pass pass;
    pass.session = binio::getString(is, (what + " session").c_str(), 4096);
    pass.start_utime = binio::get<int64_t>(is, (what + " start").c_str());
    pass.frames = binio::get<int64_t>(is, (what + " frames").c_str());
    if (pass.frames < 0) throw std::runtime_error(what + " frames: negative");
    pass.evaluated_since_frame = getFlag(is, (what + " evaluated flag").c_str());
    pass.last_frame = getFrameHeader(is, what + " last frame");
    pass.points = getCells(is, what + " points", classes);
    if (!r.passes_.emplace(rig, std::move(pass)).second)
      throw std::runtime_error(what + ": listed twice");
  }

  const uint64_t n = binio::getCount(is, "knn instance count", kMaxInstances);
  for (uint64_t i = 0; i < n; ++i) {
    std::string what;
    Instance inst = readInstanceHead(is, &what);
    inst.origin_rig = binio::getString(is, (what + " origin rig").c_str(), 4096);
    const uint64_t views = binio::get<uint64_t>(is, (what + " pass count").c_str());
    if (views > rigs)
      throw std::runtime_error(what + " pass count: " + std::to_string(views) + " for " +
                               std::to_string(rigs) + " passes");
    for (uint64_t v = 0; v < views; ++v) {
      std::string rig = binio::getString(is, (what + " pass rig").c_str(), 4096);
      const std::string in = what + " in the pass of rig '" + rig + "'";
      if (!r.passes_.count(rig)) throw std::runtime_error(in + ": no such pass");
      PassView view;
      view.reference = getPoints(is, in + " reference");
      view.reference_box = getBox(is, (in + " reference box").c_str());
      view.fresh = getPoints(is, in + " fresh points");
      view.fresh_class = getClasses(is, in + " fresh classes", view.fresh.size(), classes);
      view.fresh_seen = getSeen(is, in + " fresh seen", view.fresh.size());
      if (!inst.views.emplace(rig, std::move(view)).second)
        throw std::runtime_error(in + ": listed twice");
    }
    getDecision(is, what, &inst);
    r.addInstance(std::move(inst), what);
  }
  r.earlier_points_ = getCells(is, "knn earlier session points", classes);
  *this = std::move(r);
}

// Version 1: one pass for the bus, written before passes were per rig. It becomes the pass of
// its last frame's rig, and every instance's origin.
void KnnChangeClassifier::readVersion1(std::istream& is) {
  Pass pass;
  pass.session = binio::getString(is, "knn session", 4096);
  pass.start_utime = binio::get<int64_t>(is, "knn session start");
  pass.frames = binio::get<int64_t>(is, "knn frames in session");
  if (pass.frames < 0) throw std::runtime_error("knn frames in session: negative");
  pass.evaluated_since_frame = getFlag(is, "knn evaluated flag");
  pass.last_frame = getFrameHeader(is, "knn last frame");
  const std::string rig = pass.last_frame.rig_id;

  const uint64_t classes = getClassTable(is, &class_ids_);

  const uint64_t n = binio::getCount(is, "knn instance count", kMaxInstances);
  for (uint64_t i = 0; i < n; ++i) {
    std::string what;
    Instance inst = readInstanceHead(is, &what);
    PassView view;
    view.reference = getPoints(is, what + " reference");
    view.reference_box = getBox(is, (what + " reference box").c_str());
    const bool has_reference = getFlag(is, (what + " reference flag").c_str());
    view.fresh = getPoints(is, what + " fresh points");
    view.fresh_class = getClasses(is, what + " fresh classes", view.fresh.size(), classes);
    view.fresh_seen = getSeen(is, what + " fresh seen", view.fresh.size());
    if (has_reference && pass.session.empty())
      throw std::runtime_error(what + " reference flag: set before any session");
    if (has_reference) inst.views.emplace(rig, std::move(view));
    if (!pass.session.empty()) inst.origin_rig = rig;
    getDecision(is, what, &inst);
    addInstance(std::move(inst), what);
  }
  earlier_points_ = getCells(is, "knn earlier session points", classes);
  pass.points = getCells(is, "knn session points", classes);
  if (!pass.session.empty()) passes_.emplace(rig, std::move(pass));
}

}  // namespace changemon
