#pragma once
// Geometric primitives of the simulated world (after voxblox's simulation objects, but oriented
// and with exact ray intersection): oriented boxes and cylinders. Every object of a scene is a
// union of these.

#include <Eigen/Geometry>
#include <vector>

namespace changemon::sim {

// A point on an object's surface with its outward normal (world frame).
struct SurfacePoint {
  Eigen::Vector3d position;
  Eigen::Vector3d normal;
};

struct Primitive {
  enum class Shape : uint8_t { kBox, kCylinder };

  Shape shape = Shape::kBox;
  // Pose of the primitive's centre; a cylinder's axis is its local z.
  Eigen::Matrix3d world_R_local = Eigen::Matrix3d::Identity();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  // Box: half sizes along local x, y, z. Cylinder: (radius, radius, half height).
  Eigen::Vector3d half = Eigen::Vector3d::Zero();

  static Primitive box(const Eigen::Isometry3d& world_T_centre, const Eigen::Vector3d& size);
  static Primitive cylinder(const Eigen::Isometry3d& world_T_centre, double radius, double height);

  Eigen::AlignedBox3d worldAabb() const;
  double surfaceArea() const;

  // First intersection of the ray origin + t * dir with t in (t_min, t_max); dir need not be
  // unit length (t is in units of dir). Returns false when there is none. The normal points
  // outwards of the primitive.
  bool intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_min,
                 double t_max, double* t, Eigen::Vector3d* normal) const;

  // True if p lies inside (grown by margin; margin may be negative).
  bool contains(const Eigen::Vector3d& p, double margin = 0.0) const;

  // Deterministic samples on a regular grid of the given spacing (metres), one per cell centre.
  void sampleSurface(double spacing, std::vector<SurfacePoint>* out) const;

  // Rigid motion of the primitive (used to move objects between passes).
  void transform(const Eigen::Isometry3d& T);
};

}  // namespace changemon::sim
