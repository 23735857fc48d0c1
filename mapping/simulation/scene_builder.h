#pragma once
// Building blocks of the simulated rooms: the room shell, furniture (desks, tables, shelves,
// cabinets, chairs, couches) and the objects standing on them, each made of boxes and
// cylinders that resemble the real thing. Used by the presets and by the change generator
// (which adds objects between passes).

#include <Eigen/Geometry>
#include <optional>
#include <random>
#include <string>

#include "mapping/simulation/scene.h"

namespace changemon::sim {

// Object kinds the builder can place on a support surface.
enum class ItemKind {
  kBook,
  kBookStack,
  kBottle,
  kCup,
  kKeyboard,
  kLaptop,
  kPhone,
  kMouse,
  kRemote,
  kMonitor,
  kSmallPlant
};

class SceneBuilder {
 public:
  // Builds into *scene; new objects get gt ids from next_gt_id on.
  SceneBuilder(Scene* scene, std::mt19937_64* rng, int32_t next_gt_id = 1);

  // Interior [0, sx] x [0, sy] x [0, height] with floor, ceiling and walls (stuff).
  void room(double sx, double sy, double height);

  // Furniture: pose of the footprint centre on the floor and yaw. Local x runs along the
  // width, the front (where one stands) is local -y. Returns the support index of the top.
  int desk(const Eigen::Vector2d& centre, double yaw, double width, double depth, double height,
           const std::string& category = "table");
  // Shelf unit with boards; returns the support indices of its boards, bottom up.
  std::vector<int> shelf(const Eigen::Vector2d& centre, double yaw, double width, double depth,
                         double height, int boards);
  int cabinet(const Eigen::Vector2d& centre, double yaw, double width, double depth, double height);
  // A chair whose seat front faces yaw + 90 deg (local -y faces away from the back rest).
  int32_t chair(const Eigen::Vector2d& centre, double yaw);
  int32_t couch(const Eigen::Vector2d& centre, double yaw, double width);
  int32_t floorPlant(const Eigen::Vector2d& centre);

  // Items on supports. Each returns the gt ids placed (empty if there was no free spot).
  std::vector<int32_t> place(ItemKind kind, int support);
  // Books standing side by side, touching, along the board from local x offset `from` (metres
  // from the left end); returns the ids in order. Interior books are marked wedged.
  std::vector<int32_t> bookRow(int support, double from, double length);
  // Cell phones lying side by side 1-5 cm apart.
  std::vector<int32_t> phoneRow(int support, int count);
  // A laptop with an external keyboard in front of it (laptop.companion_gt_id = keyboard).
  std::vector<int32_t> laptopWithKeyboard(int support);

  // Moves an existing object to a free spot on the support (a random new yaw); false if none.
  bool relocate(int object_index, int support);
  // Moves a floor-standing object (a chair) 0.6-1.5 m to a free place; false if none.
  bool moveOnFloor(int object_index);

  int32_t nextGtId() const { return next_id_; }

 private:
  int32_t addObject(SimObject object);
  SimObject makeObject(const std::string& category);
  // A free pose on the support for a footprint of the given half sizes (object-local x/y)
  // and height, with a small random yaw; nullopt if none was found.
  std::optional<Eigen::Isometry3d> findSpot(int support, const Eigen::Vector2d& half, double height,
                                            double yaw_jitter = 0.25);
  bool footprintFree(int support, const Eigen::Isometry3d& world_T_base,
                     const Eigen::Vector2d& half) const;

  Scene* scene_;
  std::mt19937_64* rng_;
  int32_t next_id_;
};

// Pose helpers: rotation about world z, and a pose from position + yaw.
Eigen::Isometry3d poseXYZYaw(const Eigen::Vector3d& p, double yaw);

}  // namespace changemon::sim
