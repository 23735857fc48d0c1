#include "mapping/simulation/scene_builder.h"

#include <algorithm>
#include <cmath>

#include "mapping/simulation/sim_categories.h"
#include "mapping/simulation/sim_random.h"

namespace changemon::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;
using Eigen::Isometry3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

// Pose of a part relative to an object's base pose (base = bottom centre, z up).
Isometry3d at(const Isometry3d& base, double x, double y, double z) {
  return base * Eigen::Translation3d(x, y, z);
}
Primitive boxAt(const Isometry3d& base, double x, double y, double z, double sx, double sy,
                double sz) {
  return Primitive::box(at(base, x, y, z), Vector3d(sx, sy, sz));
}
Primitive cylAt(const Isometry3d& base, double x, double y, double z, double r, double h) {
  return Primitive::cylinder(at(base, x, y, z), r, h);
}
}  // namespace

Isometry3d poseXYZYaw(const Vector3d& p, double yaw) {
  Isometry3d T = Isometry3d::Identity();
  T.translate(p);
  T.rotate(Eigen::AngleAxisd(yaw, Vector3d::UnitZ()));
  return T;
}

SceneBuilder::SceneBuilder(Scene* scene, std::mt19937_64* rng, int32_t next_gt_id)
    : scene_(scene), rng_(rng), next_id_(next_gt_id) {}

SimObject SceneBuilder::makeObject(const std::string& category) {
  const CategoryInfo& info = categoryInfo(category);
  SimObject o;
  o.category = info.name;
  o.category_id = info.category_id;
  o.is_thing = info.is_thing;
  o.monitored = info.monitored;
  return o;
}

int32_t SceneBuilder::addObject(SimObject object) {
  object.gt_id = next_id_++;
  scene_->objects.push_back(std::move(object));
  return scene_->objects.back().gt_id;
}

void SceneBuilder::room(double sx, double sy, double height) {
  scene_->room = Eigen::AlignedBox3d(Vector3d(0, 0, 0), Vector3d(sx, sy, height));
  const char* faces[6] = {"wall", "wall", "wall", "wall", "floor", "ceiling"};
  for (int f = 0; f < 6; ++f) {
    SimObject o = makeObject(faces[f]);
    scene_->room_face_object[f] = static_cast<int>(scene_->objects.size());
    addObject(std::move(o));
  }
}

int SceneBuilder::desk(const Vector2d& c, double yaw, double w, double d, double h,
                       const std::string& category) {
  SimObject o = makeObject(category);
  const Isometry3d base = poseXYZYaw(Vector3d(c.x(), c.y(), 0), yaw);
  const double top = 0.03, leg = 0.045;
  o.parts.push_back(boxAt(base, 0, 0, h - top / 2, w, d, top));
  for (double sx : {-1.0, 1.0})
    for (double sy : {-1.0, 1.0})
      o.parts.push_back(
          boxAt(base, sx * (w / 2 - leg), sy * (d / 2 - leg), (h - top) / 2, leg, leg, h - top));
  const int32_t id = addObject(std::move(o));
  SupportSurface s;
  s.world_T_surface = at(base, 0, 0, h);
  s.half_size = Vector2d(w / 2, d / 2);
  s.clearance = 1.0;
  s.furniture_gt_id = id;
  scene_->supports.push_back(s);
  ViewTarget v;
  v.look_at = at(base, 0, 0, h + 0.12).translation();
  v.front = Eigen::Rotation2Dd(yaw) * Vector2d(0, -1);
  v.width = w;
  v.height = 0.35;
  v.furniture_gt_id = id;
  scene_->view_targets.push_back(v);
  return static_cast<int>(scene_->supports.size()) - 1;
}

std::vector<int> SceneBuilder::shelf(const Vector2d& c, double yaw, double w, double d, double h,
                                     int boards) {
  SimObject o = makeObject("shelf");
  const Isometry3d base = poseXYZYaw(Vector3d(c.x(), c.y(), 0), yaw);
  const double side = 0.02, board = 0.02, back = 0.01;
  for (double sx : {-1.0, 1.0})
    o.parts.push_back(boxAt(base, sx * (w / 2 - side / 2), 0, h / 2, side, d, h));
  o.parts.push_back(boxAt(base, 0, d / 2 - back / 2, h / 2, w - 2 * side, back, h));
  const double bottom = 0.08;  // plinth height of the lowest board
  const double spacing = (h - bottom - board) / boards;
  std::vector<double> board_tops;
  for (int i = 0; i <= boards; ++i) {
    const double z = bottom + i * spacing;
    o.parts.push_back(boxAt(base, 0, -back / 2, z + board / 2, w - 2 * side, d - back, board));
    board_tops.push_back(z + board);
  }
  const int32_t id = addObject(std::move(o));
  std::vector<int> supports;
  for (int i = 0; i <= boards; ++i) {
    if (i == boards && h > 1.3) break;  // the top of a tall unit is out of sight
    SupportSurface s;
    s.world_T_surface = at(base, 0, -back / 2, board_tops[i]);
    s.half_size = Vector2d(w / 2 - side, (d - back) / 2);
    s.clearance = i == boards ? 0.6 : spacing - board;
    s.furniture_gt_id = id;
    scene_->supports.push_back(s);
    supports.push_back(static_cast<int>(scene_->supports.size()) - 1);
  }
  ViewTarget v;
  v.look_at = at(base, 0, 0, std::min(h / 2 + 0.1, 1.2)).translation();
  v.front = Eigen::Rotation2Dd(yaw) * Vector2d(0, -1);
  v.width = w;
  v.height = std::min(h, 1.6);
  v.furniture_gt_id = id;
  scene_->view_targets.push_back(v);
  return supports;
}

int SceneBuilder::cabinet(const Vector2d& c, double yaw, double w, double d, double h) {
  SimObject o = makeObject("cabinet");
  const Isometry3d base = poseXYZYaw(Vector3d(c.x(), c.y(), 0), yaw);
  o.parts.push_back(boxAt(base, 0, 0, h / 2, w, d, h));
  const int32_t id = addObject(std::move(o));
  SupportSurface s;
  s.world_T_surface = at(base, 0, 0, h);
  s.half_size = Vector2d(w / 2, d / 2);
  s.furniture_gt_id = id;
  scene_->supports.push_back(s);
  ViewTarget v;
  v.look_at = at(base, 0, 0, h + 0.25).translation();
  v.front = Eigen::Rotation2Dd(yaw) * Vector2d(0, -1);
  v.width = w;
  v.height = 0.6;
  v.furniture_gt_id = id;
  scene_->view_targets.push_back(v);
  return static_cast<int>(scene_->supports.size()) - 1;
}

int32_t SceneBuilder::chair(const Vector2d& c, double yaw) {
  SimObject o = makeObject("chair");
  const Isometry3d base = poseXYZYaw(Vector3d(c.x(), c.y(), 0), yaw);
  const double seat_h = uniform(*rng_, 0.43, 0.48), s = uniform(*rng_, 0.42, 0.48);
  const double leg_r = 0.014;
  o.parts.push_back(boxAt(base, 0, 0, seat_h - 0.02, s, s, 0.04));
  for (double sx : {-1.0, 1.0})
    for (double sy : {-1.0, 1.0})
      o.parts.push_back(cylAt(base, sx * (s / 2 - 0.03), sy * (s / 2 - 0.03), (seat_h - 0.04) / 2,
                              leg_r, seat_h - 0.04));
  const double back_h = uniform(*rng_, 0.35, 0.45);
  // Back rest on two posts at the local +y edge.
  o.parts.push_back(boxAt(base, 0, s / 2 - 0.015, seat_h + 0.12 + back_h / 2, s, 0.03, back_h));
  for (double sx : {-1.0, 1.0})
    o.parts.push_back(
        boxAt(base, sx * (s / 2 - 0.03), s / 2 - 0.015, seat_h + 0.06, 0.03, 0.03, 0.12));
  return addObject(std::move(o));
}

int32_t SceneBuilder::couch(const Vector2d& c, double yaw, double w) {
  SimObject o = makeObject("couch");
  const Isometry3d base = poseXYZYaw(Vector3d(c.x(), c.y(), 0), yaw);
  const double d = 0.9;
  o.parts.push_back(boxAt(base, 0, 0, 0.22, w, d, 0.44));
  o.parts.push_back(boxAt(base, 0, d / 2 - 0.1, 0.6, w, 0.2, 0.36));
  for (double sx : {-1.0, 1.0})
    o.parts.push_back(boxAt(base, sx * (w / 2 - 0.1), 0, 0.55, 0.2, d, 0.22));
  return addObject(std::move(o));
}

int32_t SceneBuilder::floorPlant(const Vector2d& c) {
  SimObject o = makeObject("potted plant");
  const Isometry3d base = poseXYZYaw(Vector3d(c.x(), c.y(), 0), 0);
  const double pr = uniform(*rng_, 0.12, 0.18), ph = uniform(*rng_, 0.25, 0.35);
  const double fr = uniform(*rng_, 0.22, 0.32), fh = uniform(*rng_, 0.4, 0.8);
  o.parts.push_back(cylAt(base, 0, 0, ph / 2, pr, ph));
  o.parts.push_back(cylAt(base, 0, 0, ph + fh / 2, fr, fh));
  o.parts.push_back(cylAt(base, 0, 0, ph + fh + 0.08, fr * 0.6, 0.16));
  return addObject(std::move(o));
}

bool SceneBuilder::footprintFree(int support, const Isometry3d& world_T_base,
                                 const Vector2d& half) const {
  const SupportSurface& s = scene_->supports[support];
  const Isometry3d surface_T_base = s.world_T_surface.inverse() * world_T_base;
  Eigen::AlignedBox2d fp;
  for (double sx : {-1.0, 1.0})
    for (double sy : {-1.0, 1.0}) {
      const Vector3d corner_s = surface_T_base * Vector3d(sx * half.x(), sy * half.y(), 0);
      if (std::abs(corner_s.x()) > s.half_size.x() - 0.005 ||
          std::abs(corner_s.y()) > s.half_size.y() - 0.005)
        return false;
      fp.extend((world_T_base * Vector3d(sx * half.x(), sy * half.y(), 0)).head<2>());
    }
  const double z = world_T_base.translation().z();
  for (const auto& o : scene_->objects) {
    if (o.parts.empty()) continue;
    const Eigen::AlignedBox3d b = o.aabb();
    // Only objects at the height of this surface can collide with the footprint.
    if (b.max().z() < z + 0.002 || b.min().z() > z + 0.05) continue;
    if (o.gt_id == s.furniture_gt_id) continue;
    const double m = 0.01;
    if (fp.min().x() < b.max().x() + m && fp.max().x() > b.min().x() - m &&
        fp.min().y() < b.max().y() + m && fp.max().y() > b.min().y() - m)
      return false;
  }
  return true;
}

std::optional<Isometry3d> SceneBuilder::findSpot(int support, const Vector2d& half, double height,
                                                 double yaw_jitter) {
  const SupportSurface& s = scene_->supports[support];
  if (height > s.clearance - 0.02) return std::nullopt;
  for (int attempt = 0; attempt < 40; ++attempt) {
    const double x = uniform(*rng_, -s.half_size.x(), s.half_size.x());
    const double y = uniform(*rng_, -s.half_size.y(), s.half_size.y());
    const double yaw = uniform(*rng_, -yaw_jitter, yaw_jitter);
    const Isometry3d pose = s.world_T_surface * Eigen::Translation3d(x, y, 0) *
                            Eigen::AngleAxisd(yaw, Vector3d::UnitZ());
    if (footprintFree(support, pose, half)) return pose;
  }
  return std::nullopt;
}

std::vector<int32_t> SceneBuilder::place(ItemKind kind, int support) {
  std::vector<int32_t> ids;
  switch (kind) {
    case ItemKind::kBook: {
      const double w = uniform(*rng_, 0.14, 0.22), l = uniform(*rng_, 0.2, 0.28),
                   t = uniform(*rng_, 0.015, 0.045);
      auto pose = findSpot(support, Vector2d(w / 2, l / 2), t, kPi);
      if (!pose) break;
      SimObject o = makeObject("book");
      o.support = support;
      o.parts.push_back(boxAt(*pose, 0, 0, t / 2, w, l, t));
      ids.push_back(addObject(std::move(o)));
      break;
    }
    case ItemKind::kBookStack: {
      const int n = uniformInt(*rng_, 2, 4);
      const double w = 0.22, l = 0.28;
      auto pose = findSpot(support, Vector2d(w / 2 + 0.01, l / 2 + 0.01), 0.15, 0.4);
      if (!pose) break;
      double z = 0;
      for (int i = 0; i < n; ++i) {
        const double bw = uniform(*rng_, 0.15, 0.21), bl = uniform(*rng_, 0.2, 0.26),
                     t = uniform(*rng_, 0.015, 0.04);
        SimObject o = makeObject("book");
        o.support = support;
        const Isometry3d b =
            *pose *
            Eigen::Translation3d(uniform(*rng_, -0.01, 0.01), uniform(*rng_, -0.01, 0.01), z) *
            Eigen::AngleAxisd(uniform(*rng_, -0.12, 0.12), Vector3d::UnitZ());
        o.parts.push_back(boxAt(b, 0, 0, t / 2, bw, bl, t));
        ids.push_back(addObject(std::move(o)));
        z += t;
      }
      break;
    }
    case ItemKind::kBottle: {
      const double r = uniform(*rng_, 0.03, 0.042), h = uniform(*rng_, 0.17, 0.26);
      auto pose = findSpot(support, Vector2d(r, r), h + 0.06);
      if (!pose) break;
      SimObject o = makeObject("bottle");
      o.support = support;
      o.parts.push_back(cylAt(*pose, 0, 0, h / 2, r, h));
      o.parts.push_back(cylAt(*pose, 0, 0, h + 0.025, 0.5 * r, 0.05));
      o.parts.push_back(cylAt(*pose, 0, 0, h + 0.06, 0.013, 0.02));
      ids.push_back(addObject(std::move(o)));
      break;
    }
    case ItemKind::kCup: {
      const double r = uniform(*rng_, 0.035, 0.045), h = uniform(*rng_, 0.08, 0.11);
      auto pose = findSpot(support, Vector2d(r + 0.02, r), h, kPi);
      if (!pose) break;
      SimObject o = makeObject("cup");
      o.support = support;
      o.parts.push_back(cylAt(*pose, 0, 0, h / 2, r, h));
      o.parts.push_back(boxAt(*pose, r + 0.008, 0, h / 2, 0.016, 0.012, 0.6 * h));
      ids.push_back(addObject(std::move(o)));
      break;
    }
    case ItemKind::kKeyboard: {
      const double w = uniform(*rng_, 0.36, 0.45), d = uniform(*rng_, 0.12, 0.15);
      auto pose = findSpot(support, Vector2d(w / 2, d / 2), 0.03, 0.15);
      if (!pose) break;
      SimObject o = makeObject("keyboard");
      o.support = support;
      o.parts.push_back(boxAt(*pose, 0, 0, 0.0125, w, d, 0.025));
      ids.push_back(addObject(std::move(o)));
      break;
    }
    case ItemKind::kLaptop: {
      const double w = uniform(*rng_, 0.3, 0.36), d = uniform(*rng_, 0.21, 0.24);
      auto pose = findSpot(support, Vector2d(w / 2, d / 2 + 0.03), 0.25, 0.3);
      if (!pose) break;
      SimObject o = makeObject("laptop");
      o.support = support;
      o.parts.push_back(boxAt(*pose, 0, 0, 0.009, w, d, 0.018));
      // Lid hinged at the back edge (local +y), opened 100-120 degrees from closed.
      const double open = uniform(*rng_, 100, 120) * kPi / 180;
      const Isometry3d hinge =
          at(*pose, 0, d / 2, 0.018) * Eigen::AngleAxisd(kPi / 2 - open, Vector3d::UnitX());
      o.parts.push_back(Primitive::box(at(hinge, 0, 0.003, d / 2), Vector3d(w, 0.006, d)));
      ids.push_back(addObject(std::move(o)));
      break;
    }
    case ItemKind::kPhone:
      return phoneRow(support, 1);
    case ItemKind::kMouse: {
      auto pose = findSpot(support, Vector2d(0.035, 0.055), 0.04, 0.4);
      if (!pose) break;
      SimObject o = makeObject("mouse");
      o.support = support;
      o.parts.push_back(boxAt(*pose, 0, 0, 0.016, 0.06, 0.1, 0.032));
      ids.push_back(addObject(std::move(o)));
      break;
    }
    case ItemKind::kRemote: {
      auto pose = findSpot(support, Vector2d(0.025, 0.09), 0.03, kPi);
      if (!pose) break;
      SimObject o = makeObject("remote");
      o.support = support;
      o.parts.push_back(boxAt(*pose, 0, 0, 0.01, 0.045, 0.17, 0.02));
      ids.push_back(addObject(std::move(o)));
      break;
    }
    case ItemKind::kMonitor: {
      const double w = uniform(*rng_, 0.5, 0.62), h = uniform(*rng_, 0.3, 0.37);
      auto pose = findSpot(support, Vector2d(w / 2, 0.1), 0.6, 0.1);
      if (!pose) break;
      SimObject o = makeObject("tv");
      o.support = support;
      o.parts.push_back(boxAt(*pose, 0, 0, 0.008, 0.22, 0.18, 0.016));
      o.parts.push_back(boxAt(*pose, 0, 0.02, 0.1, 0.05, 0.03, 0.18));
      o.parts.push_back(boxAt(*pose, 0, 0, 0.12 + h / 2, w, 0.03, h));
      ids.push_back(addObject(std::move(o)));
      break;
    }
    case ItemKind::kSmallPlant: {
      const double pr = uniform(*rng_, 0.05, 0.07);
      auto pose = findSpot(support, Vector2d(pr + 0.04, pr + 0.04), 0.3);
      if (!pose) break;
      SimObject o = makeObject("potted plant");
      o.support = support;
      o.parts.push_back(cylAt(*pose, 0, 0, 0.05, pr, 0.1));
      o.parts.push_back(cylAt(*pose, 0, 0, 0.18, pr + 0.04, 0.16));
      ids.push_back(addObject(std::move(o)));
      break;
    }
  }
  return ids;
}

std::vector<int32_t> SceneBuilder::bookRow(int support, double from, double length) {
  const SupportSurface& s = scene_->supports[support];
  std::vector<int32_t> ids;
  const double max_h = std::min(0.3, s.clearance - 0.03);
  if (max_h < 0.12) return ids;
  const double depth_avail = 2 * s.half_size.y();
  double x = -s.half_size.x() + from;
  const double end = std::min(s.half_size.x() - 0.005, x + length);
  std::vector<bool> touches_previous;
  bool previous_placed = false;
  while (true) {
    const double t = uniform(*rng_, 0.015, 0.05);
    if (x + t > end) break;
    const double h = uniform(*rng_, 0.6, 1.0) * max_h;
    const double d = std::min(depth_avail - 0.01, uniform(*rng_, 0.13, 0.23));
    // Pushed to the back of the board, spine to the front (local -y).
    const Isometry3d base =
        s.world_T_surface * Eigen::Translation3d(x + t / 2, s.half_size.y() - d / 2 - 0.002, 0);
    // Something already stands there (a bottle): leave a gap and go on after it.
    if (!footprintFree(support, base, Vector2d(std::max(0.001, t / 2 - 0.011), d / 2 - 0.011))) {
      x += 0.01;
      previous_placed = false;
      continue;
    }
    SimObject o = makeObject("book");
    o.support = support;
    o.parts.push_back(boxAt(base, 0, 0, h / 2, t, d, h));
    ids.push_back(addObject(std::move(o)));
    touches_previous.push_back(previous_placed);
    previous_placed = true;
    x += t;  // touching the next one
  }
  // Wedged: touching a book on both sides.
  for (size_t i = 0; i + 1 < ids.size(); ++i)
    if (touches_previous[i] && touches_previous[i + 1])
      scene_->objects[scene_->indexOf(ids[i])].wedged = true;
  return ids;
}

std::vector<int32_t> SceneBuilder::phoneRow(int support, int count) {
  std::vector<int32_t> ids;
  std::vector<double> gaps;
  double total = 0;
  const double w = uniform(*rng_, 0.068, 0.078), l = uniform(*rng_, 0.14, 0.16);
  for (int i = 0; i < count; ++i) {
    if (i > 0) {
      gaps.push_back(uniform(*rng_, 0.01, 0.05));
      total += gaps.back();
    }
    total += w;
  }
  auto pose = findSpot(support, Vector2d(total / 2, l / 2), 0.01, 0.3);
  if (!pose) return ids;
  double x = -total / 2;
  for (int i = 0; i < count; ++i) {
    SimObject o = makeObject("cell phone");
    o.support = support;
    o.wedged = count >= 3 && i > 0 && i + 1 < count;
    const Isometry3d b = *pose * Eigen::Translation3d(x + w / 2, uniform(*rng_, -0.01, 0.01), 0);
    o.parts.push_back(boxAt(b, 0, 0, 0.004, w, l, 0.008));
    ids.push_back(addObject(std::move(o)));
    x += w + (i < count - 1 ? gaps[i] : 0);
  }
  return ids;
}

std::vector<int32_t> SceneBuilder::laptopWithKeyboard(int support) {
  std::vector<int32_t> ids;
  const double lw = uniform(*rng_, 0.3, 0.36), ld = uniform(*rng_, 0.21, 0.24);
  const double kw = uniform(*rng_, 0.38, 0.45), kd = uniform(*rng_, 0.12, 0.15);
  const double gap = uniform(*rng_, 0.01, 0.03);
  const double total_d = ld + gap + kd + 0.03;  // + the lid's overhang behind the base
  auto pose = findSpot(support, Vector2d(std::max(lw, kw) / 2, total_d / 2), 0.3, 0.1);
  if (!pose) return ids;
  // Keyboard at the front (local -y), laptop behind it.
  const Isometry3d kb = at(*pose, 0, -total_d / 2 + kd / 2, 0);
  const Isometry3d lp = at(*pose, 0, -total_d / 2 + kd + gap + ld / 2, 0);
  SimObject k = makeObject("keyboard");
  k.support = support;
  k.parts.push_back(boxAt(kb, 0, 0, 0.0125, kw, kd, 0.025));
  const int32_t kid = addObject(std::move(k));
  SimObject l = makeObject("laptop");
  l.support = support;
  l.companion_gt_id = kid;
  l.parts.push_back(boxAt(lp, 0, 0, 0.009, lw, ld, 0.018));
  const double open = uniform(*rng_, 100, 120) * kPi / 180;
  const Isometry3d hinge =
      at(lp, 0, ld / 2, 0.018) * Eigen::AngleAxisd(kPi / 2 - open, Vector3d::UnitX());
  l.parts.push_back(Primitive::box(at(hinge, 0, 0.003, ld / 2), Vector3d(lw, 0.006, ld)));
  ids.push_back(addObject(std::move(l)));
  ids.push_back(kid);
  return ids;
}

bool SceneBuilder::relocate(int object_index, int support) {
  SimObject o = scene_->objects[object_index];
  scene_->objects.erase(scene_->objects.begin() + object_index);
  const Eigen::AlignedBox3d box = o.aabb();
  const Vector3d bottom(box.center().x(), box.center().y(), box.min().z());
  const Vector2d half = 0.5 * box.sizes().head<2>();
  // The box is axis-aligned; any yaw of it fits in the circle around it.
  const double r = half.norm();
  bool moved = false;
  for (int attempt = 0; attempt < 5 && !moved; ++attempt) {
    auto pose = findSpot(support, Vector2d(r, r), box.sizes().z(), 0.0);
    if (!pose) continue;
    if ((pose->translation() - bottom).norm() < 0.3) continue;  // a move, not a nudge
    const Eigen::Isometry3d T = *pose *
                                Eigen::AngleAxisd(uniform(*rng_, -0.6, 0.6), Vector3d::UnitZ()) *
                                Eigen::Translation3d(-bottom);
    o.transform(T);
    o.support = support;
    o.wedged = false;
    moved = true;
  }
  scene_->objects.insert(scene_->objects.begin() + object_index, std::move(o));
  return moved;
}

bool SceneBuilder::moveOnFloor(int object_index) {
  SimObject o = scene_->objects[object_index];
  const Eigen::AlignedBox3d box = o.aabb();
  const Vector3d c(box.center().x(), box.center().y(), 0);
  for (int attempt = 0; attempt < 40; ++attempt) {
    const double a = uniform(*rng_, -kPi, kPi), d = uniform(*rng_, 0.6, 1.5);
    const Eigen::Isometry3d T =
        Eigen::Translation3d(c + d * Vector3d(std::cos(a), std::sin(a), 0)) *
        Eigen::AngleAxisd(uniform(*rng_, -0.8, 0.8), Vector3d::UnitZ()) * Eigen::Translation3d(-c);
    SimObject moved = o;
    moved.transform(T);
    const Eigen::AlignedBox3d nb = moved.aabb();
    Eigen::AlignedBox3d inner = scene_->room;
    inner.min() += Vector3d(0.1, 0.1, -1);
    inner.max() -= Vector3d(0.1, 0.1, -1);
    if (!inner.contains(nb)) continue;
    bool free = true;
    for (int i = 0; i < static_cast<int>(scene_->objects.size()) && free; ++i) {
      if (i == object_index || scene_->objects[i].parts.empty()) continue;
      const Eigen::AlignedBox3d b = scene_->objects[i].aabb();
      free = !b.intersects(Eigen::AlignedBox3d(nb.min() - Vector3d(0.05, 0.05, 0),
                                               nb.max() + Vector3d(0.05, 0.05, 0)));
    }
    if (!free) continue;
    scene_->objects[object_index] = std::move(moved);
    return true;
  }
  return false;
}

}  // namespace changemon::sim
