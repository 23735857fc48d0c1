#include "mapping/simulation/scene_presets.h"

#include <cmath>
#include <stdexcept>

#include "mapping/simulation/scene_builder.h"
#include "mapping/simulation/sim_random.h"

namespace changemon::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;
using Eigen::Vector2d;

// Furniture with its back against one of the walls: 0 = far wall (y = sy), 1 = left (x = 0),
// 2 = near (y = 0), 3 = right (x = sx). `along` runs along the wall; returns centre and yaw.
struct WallPlacement {
  Vector2d centre;
  double yaw;
};
WallPlacement againstWall(const Scene& s, int wall, double along, double depth) {
  const double sx = s.room.max().x(), sy = s.room.max().y(), off = depth / 2 + 0.03;
  switch (wall) {
    case 0:
      return {Vector2d(along, sy - off), 0.0};
    case 1:
      return {Vector2d(off, along), kPi / 2};
    case 2:
      return {Vector2d(along, off), kPi};
    default:
      return {Vector2d(sx - off, along), -kPi / 2};
  }
}
double wallLength(const Scene& s, int wall) {
  return wall % 2 == 0 ? s.room.max().x() : s.room.max().y();
}
// Chair in front of a desk, facing it.
void chairAt(SceneBuilder& b, std::mt19937_64& rng, const WallPlacement& desk, double depth) {
  const Vector2d front = Eigen::Rotation2Dd(desk.yaw) * Vector2d(0, -1);
  const Vector2d c = desk.centre + front * (depth / 2 + uniform(rng, 0.2, 0.45)) +
                     Eigen::Rotation2Dd(desk.yaw) * Vector2d(uniform(rng, -0.3, 0.3), 0);
  b.chair(c, desk.yaw + kPi + uniform(rng, -0.4, 0.4));
}

void fillWorkDesk(SceneBuilder& b, std::mt19937_64& rng, int support, bool laptop_keyboard) {
  if (laptop_keyboard) {
    b.laptopWithKeyboard(support);
  } else if (bernoulli(rng, 0.6)) {
    b.place(ItemKind::kMonitor, support);
    b.place(ItemKind::kKeyboard, support);
    b.place(ItemKind::kMouse, support);
  } else {
    b.place(ItemKind::kLaptop, support);
  }
  b.phoneRow(support, uniformInt(rng, 1, 3));
  for (int i = uniformInt(rng, 1, 2); i > 0; --i) b.place(ItemKind::kCup, support);
  if (bernoulli(rng, 0.6)) b.place(ItemKind::kBottle, support);
  if (bernoulli(rng, 0.6)) b.place(ItemKind::kBookStack, support);
  if (bernoulli(rng, 0.5)) b.place(ItemKind::kBook, support);
  if (bernoulli(rng, 0.2)) b.place(ItemKind::kSmallPlant, support);
}

void fillShelf(SceneBuilder& b, std::mt19937_64& rng, const std::vector<int>& boards,
               const Scene& s, double fill) {
  for (int board : boards) {
    const double len = 2 * s.supports[board].half_size.x();
    if (bernoulli(rng, fill)) {
      const double row = uniform(rng, 0.12, 0.36) * std::min(1.0, len / 0.8);
      b.bookRow(board, uniform(rng, 0.0, std::max(0.0, len - row)), row);
    }
    if (bernoulli(rng, 0.4)) b.place(ItemKind::kBottle, board);
    if (bernoulli(rng, 0.3)) b.place(ItemKind::kCup, board);
    if (bernoulli(rng, 0.25)) b.place(ItemKind::kBookStack, board);
  }
}

void office(SceneBuilder& b, Scene& s, std::mt19937_64& rng) {
  b.room(uniform(rng, 6.0, 8.0), uniform(rng, 5.0, 6.5), 2.7);
  const double dw = 1.4, dd = 0.7;
  // Desks on the far wall and the left wall, shelves on the near and right walls.
  int desk_count = 0;
  for (int wall : {0, 1}) {
    const double len = wallLength(s, wall);
    const int n = wall == 0 ? (len > 7 ? 3 : 2) : 1;
    for (int i = 0; i < n; ++i) {
      const WallPlacement p = againstWall(s, wall, len * (i + 1) / (n + 1), dd);
      const int top = b.desk(p.centre, p.yaw, dw, dd, 0.75);
      fillWorkDesk(b, rng, top, desk_count == 0 || (desk_count == 2 && bernoulli(rng, 0.5)));
      chairAt(b, rng, p, dd);
      ++desk_count;
    }
  }
  for (int wall : {2, 3}) {
    const WallPlacement p =
        againstWall(s, wall, wallLength(s, wall) * uniform(rng, 0.35, 0.65), 0.32);
    fillShelf(b, rng, b.shelf(p.centre, p.yaw, uniform(rng, 0.8, 1.1), 0.32, 1.8, 4), s, 0.7);
  }
  b.floorPlant(Vector2d(0.35, 0.35));
}

void lab(SceneBuilder& b, Scene& s, std::mt19937_64& rng) {
  b.room(uniform(rng, 6.5, 8.0), uniform(rng, 5.5, 7.0), 3.0);
  const double sx = s.room.max().x(), sy = s.room.max().y();
  for (int i = 0; i < 2; ++i) {
    const Vector2d c(sx * 0.5, sy * (0.38 + 0.3 * i));
    const int top = b.desk(c, 0.0, 2.2, 0.8, 0.9);
    // A free-standing bench is worth looking at from both sides.
    ViewTarget back = s.view_targets.back();
    back.front = -back.front;
    s.view_targets.push_back(back);
    for (int k = uniformInt(rng, 3, 5); k > 0; --k) b.place(ItemKind::kBottle, top);
    for (int k = uniformInt(rng, 1, 3); k > 0; --k) b.place(ItemKind::kCup, top);
    b.place(i == 0 ? ItemKind::kLaptop : ItemKind::kKeyboard, top);
    b.phoneRow(top, uniformInt(rng, 1, 3));
    if (bernoulli(rng, 0.5)) b.place(ItemKind::kBookStack, top);
    b.chair(c + Vector2d(uniform(rng, -0.6, 0.6), -0.75), kPi + uniform(rng, -0.3, 0.3));
    b.chair(c + Vector2d(uniform(rng, -0.6, 0.6), 0.75), uniform(rng, -0.3, 0.3));
  }
  const WallPlacement d = againstWall(s, 1, sy * 0.5, 0.7);
  fillWorkDesk(b, rng, b.desk(d.centre, d.yaw, 1.4, 0.7, 0.75), bernoulli(rng, 0.5));
  chairAt(b, rng, d, 0.7);
  for (int wall : {0, 3}) {
    const WallPlacement p = againstWall(s, wall, wallLength(s, wall) * 0.5, 0.4);
    const std::vector<int> boards = b.shelf(p.centre, p.yaw, 1.2, 0.4, 1.9, 4);
    for (int board : boards)
      for (int k = uniformInt(rng, 1, 4); k > 0; --k) b.place(ItemKind::kBottle, board);
    fillShelf(b, rng, boards, s, 0.4);
  }
}

void livingRoom(SceneBuilder& b, Scene& s, std::mt19937_64& rng) {
  b.room(uniform(rng, 5.0, 7.0), uniform(rng, 4.0, 6.0), 2.6);
  const double sx = s.room.max().x(), sy = s.room.max().y();
  const WallPlacement c = againstWall(s, 2, sx * 0.4, 0.9);
  b.couch(c.centre, c.yaw + kPi, 2.0);  // its back rest against the wall
  const int coffee = b.desk(c.centre + Vector2d(0, 1.0), kPi, 1.1, 0.6, 0.45);
  b.phoneRow(coffee, uniformInt(rng, 2, 3));
  b.place(ItemKind::kRemote, coffee);
  for (int k = uniformInt(rng, 1, 3); k > 0; --k) b.place(ItemKind::kCup, coffee);
  b.place(ItemKind::kBookStack, coffee);
  if (bernoulli(rng, 0.5)) b.place(ItemKind::kLaptop, coffee);
  const WallPlacement tv = againstWall(s, 0, sx * 0.4, 0.45);
  const int stand = b.cabinet(tv.centre, tv.yaw, 1.6, 0.45, 0.5);
  b.place(ItemKind::kMonitor, stand);
  b.place(ItemKind::kSmallPlant, stand);
  b.place(ItemKind::kBottle, stand);
  const WallPlacement bs = againstWall(s, 3, sy * 0.35, 0.3);
  fillShelf(b, rng, b.shelf(bs.centre, bs.yaw, 1.0, 0.3, 1.9, 5), s, 0.85);
  // Dining table with chairs on its four sides.
  const Vector2d t(sx * 0.72, sy * 0.72);
  const int table = b.desk(t, 0.0, 1.4, 0.85, 0.75);
  ViewTarget other = s.view_targets.back();
  other.front = -other.front;
  s.view_targets.push_back(other);
  for (int k = uniformInt(rng, 2, 4); k > 0; --k) b.place(ItemKind::kCup, table);
  for (int k = uniformInt(rng, 1, 2); k > 0; --k) b.place(ItemKind::kBottle, table);
  b.place(ItemKind::kBook, table);
  b.chair(t + Vector2d(-0.35, -0.65), kPi);
  b.chair(t + Vector2d(0.35, -0.65), kPi);
  b.chair(t + Vector2d(-0.35, 0.65), 0);
  b.chair(t + Vector2d(0.35, 0.65), 0);
  b.floorPlant(Vector2d(0.4, sy - 0.4));
}

void denseShelf(SceneBuilder& b, Scene& s, std::mt19937_64& rng) {
  b.room(uniform(rng, 4.0, 5.0), uniform(rng, 4.0, 5.0), 2.5);
  for (int wall : {0, 1, 3}) {
    const double len = wallLength(s, wall);
    const int n = len > 4.5 ? 2 : 1;
    for (int i = 0; i < n; ++i) {
      const WallPlacement p = againstWall(s, wall, len * (i + 1) / (n + 1), 0.3);
      fillShelf(b, rng, b.shelf(p.centre, p.yaw, 1.1, 0.3, 2.0, 5), s, 0.95);
    }
  }
  const Vector2d t(s.room.max().x() * 0.5, s.room.max().y() * 0.35);
  const int table = b.desk(t, 0.0, 1.2, 0.7, 0.75);
  b.phoneRow(table, 3);
  b.place(ItemKind::kLaptop, table);
  b.place(ItemKind::kCup, table);
  b.place(ItemKind::kBookStack, table);
  b.chair(t + Vector2d(0, -0.6), kPi);
}

void randomRoom(SceneBuilder& b, Scene& s, std::mt19937_64& rng) {
  b.room(uniform(rng, 4.0, 8.0), uniform(rng, 4.0, 8.0), uniform(rng, 2.4, 3.0));
  for (int wall = 0; wall < 4; ++wall) {
    const double len = wallLength(s, wall);
    const int slots = std::max(1, static_cast<int>(len / 1.8));
    for (int i = 0; i < slots; ++i) {
      const double along = len * (i + 1) / (slots + 1);
      const double r = uniform01(rng);
      if (r < 0.35) {
        const WallPlacement p = againstWall(s, wall, along, 0.7);
        fillWorkDesk(b, rng, b.desk(p.centre, p.yaw, 1.3, 0.7, 0.75), bernoulli(rng, 0.4));
        if (bernoulli(rng, 0.7)) chairAt(b, rng, p, 0.7);
      } else if (r < 0.65) {
        const WallPlacement p = againstWall(s, wall, along, 0.32);
        fillShelf(b, rng,
                  b.shelf(p.centre, p.yaw, uniform(rng, 0.8, 1.2), 0.32, uniform(rng, 1.4, 2.0),
                          uniformInt(rng, 3, 5)),
                  s, 0.7);
      } else if (r < 0.75) {
        const WallPlacement p = againstWall(s, wall, along, 0.45);
        const int top = b.cabinet(p.centre, p.yaw, 1.0, 0.45, 0.8);
        b.place(ItemKind::kBottle, top);
        b.place(ItemKind::kCup, top);
        b.place(ItemKind::kBookStack, top);
      } else if (r < 0.85) {
        b.floorPlant(againstWall(s, wall, along, 0.5).centre);
      }
    }
  }
  if (bernoulli(rng, 0.6)) {
    const Vector2d t = s.room.center().head<2>();
    const int table = b.desk(t, uniform(rng, -0.5, 0.5), 1.2, 0.8, 0.75);
    ViewTarget other = s.view_targets.back();
    other.front = -other.front;
    s.view_targets.push_back(other);
    for (int k = uniformInt(rng, 1, 3); k > 0; --k) b.place(ItemKind::kCup, table);
    b.place(ItemKind::kBottle, table);
    b.phoneRow(table, uniformInt(rng, 1, 3));
    b.place(ItemKind::kBookStack, table);
  }
}
}  // namespace

const std::vector<std::string>& presetNames() {
  static const std::vector<std::string> names = {"office", "lab", "living_room", "dense_shelf",
                                                 "random"};
  return names;
}

Scene buildPreset(const std::string& name, uint64_t seed) {
  Scene s;
  s.preset = name;
  std::mt19937_64 rng = makeRng(seed, "scene/" + name);
  SceneBuilder b(&s, &rng);
  if (name == "office")
    office(b, s, rng);
  else if (name == "lab")
    lab(b, s, rng);
  else if (name == "living_room")
    livingRoom(b, s, rng);
  else if (name == "dense_shelf")
    denseShelf(b, s, rng);
  else if (name == "random")
    randomRoom(b, s, rng);
  else {
    std::string known;
    for (const auto& n : presetNames()) known += (known.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown scene preset '" + name + "' (known: " + known + ")");
  }
  s.build();
  return s;
}

}  // namespace changemon::sim
