#pragma once
// A simulated room as the sensor sees it in one pass: the room shell (floor, ceiling, walls),
// furniture and objects, with a bounding volume hierarchy over all primitives so that a frame
// of 256x192 rays against hundreds of primitives stays fast.

#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "mapping/simulation/sim_object.h"

namespace changemon::sim {

struct RayHit {
  double t = 0;        // ray parameter (depth when dir has unit camera z)
  int object = -1;     // index into Scene::objects
  int primitive = -1;  // internal primitive index (a hint for the next, neighbouring ray)
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
};

class Scene {
 public:
  std::string preset;
  Eigen::AlignedBox3d room;  // interior: floor at room.min().z(), ceiling at room.max().z()
  std::vector<SimObject> objects;
  std::vector<SupportSurface> supports;
  std::vector<ViewTarget> view_targets;
  // Objects holding the six room faces (-x, +x, -y, +y, floor, ceiling); they have no parts,
  // the interior box is intersected analytically.
  std::array<int, 6> room_face_object{{-1, -1, -1, -1, -1, -1}};

  // Must be called after objects change and before any query.
  void build();

  // Nearest hit of origin + t * dir, t > t_min. Rays from inside the room always hit.
  // hint_primitive: the primitive a neighbouring ray hit (RayHit::primitive), tried first to
  // bound the traversal; -1 for none.
  bool castRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_min, RayHit* hit,
               int hint_primitive = -1) const;
  // True if p is inside some part of an object other than exclude_object (room shell counts:
  // outside the interior is inside a wall).
  bool occupied(const Eigen::Vector3d& p, int exclude_object) const;

  int indexOf(int32_t gt_id) const;  // -1 if absent

 private:
  struct Node {
    double lo[3], hi[3];
    int left = -1, right = -1;  // children; -1 for a leaf
    int first = 0, count = 0;   // leaf: range in prim_order_
  };
  int buildNode(int first, int count);

  std::vector<Primitive> prims_;
  std::vector<int> prim_object_;
  std::vector<Eigen::AlignedBox3d> prim_box_;
  std::vector<int> prim_order_;
  std::vector<Node> nodes_;
};

}  // namespace changemon::sim
