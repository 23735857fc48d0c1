#include "mapping/simulation/primitives.h"

#include <algorithm>
#include <cmath>

namespace changemon::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;
int cellsFor(double length, double spacing) {
  return std::max(1, static_cast<int>(std::ceil(length / spacing - 1e-9)));
}
}  // namespace

Primitive Primitive::box(const Eigen::Isometry3d& world_T_centre, const Eigen::Vector3d& size) {
  Primitive p;
  p.shape = Shape::kBox;
  p.world_R_local = world_T_centre.rotation();
  p.centre = world_T_centre.translation();
  p.half = 0.5 * size;
  return p;
}

Primitive Primitive::cylinder(const Eigen::Isometry3d& world_T_centre, double radius,
                              double height) {
  Primitive p;
  p.shape = Shape::kCylinder;
  p.world_R_local = world_T_centre.rotation();
  p.centre = world_T_centre.translation();
  p.half = Eigen::Vector3d(radius, radius, 0.5 * height);
  return p;
}

Eigen::AlignedBox3d Primitive::worldAabb() const {
  // Extent of a rotated box along each world axis: sum of |R_ij| * half_j. For a cylinder the
  // exact extent of the rotated disc is tighter, but the box bound is conservative and simple.
  Eigen::Vector3d extent = world_R_local.cwiseAbs() * half;
  return Eigen::AlignedBox3d(centre - extent, centre + extent);
}

double Primitive::surfaceArea() const {
  if (shape == Shape::kBox)
    return 8.0 * (half.x() * half.y() + half.y() * half.z() + half.x() * half.z());
  double r = half.x();
  return 2.0 * kPi * r * r + 2.0 * kPi * r * 2.0 * half.z();
}

bool Primitive::intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_min,
                          double t_max, double* t_out, Eigen::Vector3d* normal) const {
  const Eigen::Vector3d o = world_R_local.transpose() * (origin - centre);
  const Eigen::Vector3d d = world_R_local.transpose() * dir;
  if (shape == Shape::kBox) {
    double t0 = t_min, t1 = t_max;
    int axis0 = -1;
    double sign0 = 0;
    for (int a = 0; a < 3; ++a) {
      if (std::abs(d[a]) < 1e-15) {
        if (o[a] < -half[a] || o[a] > half[a]) return false;
        continue;
      }
      double inv = 1.0 / d[a];
      double ta = (-half[a] - o[a]) * inv;
      double tb = (half[a] - o[a]) * inv;
      double s = -1.0;  // the face entered first: -half when the ray goes in +a
      if (ta > tb) {
        std::swap(ta, tb);
        s = 1.0;
      }
      if (ta > t0) {
        t0 = ta;
        axis0 = a;
        sign0 = s;
      }
      if (tb < t1) t1 = tb;
      if (t0 > t1) return false;
    }
    if (axis0 < 0) return false;  // origin inside the box: not a surface hit from outside
    *t_out = t0;
    if (normal) *normal = world_R_local.col(axis0) * sign0;
    return true;
  }
  // Cylinder along local z: side (x^2 + y^2 = r^2) and the two caps.
  const double r = half.x(), h = half.z();
  double best = t_max;
  Eigen::Vector3d best_n_local;
  bool hit = false;
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a > 1e-18) {
    const double b = o.x() * d.x() + o.y() * d.y();
    const double c = o.x() * o.x() + o.y() * o.y() - r * r;
    const double disc = b * b - a * c;
    if (disc >= 0) {
      const double t = (-b - std::sqrt(disc)) / a;  // entering root
      if (t > t_min && t < best) {
        const double z = o.z() + t * d.z();
        if (z >= -h && z <= h) {
          best = t;
          best_n_local = Eigen::Vector3d(o.x() + t * d.x(), o.y() + t * d.y(), 0).normalized();
          hit = true;
        }
      }
    }
  }
  if (std::abs(d.z()) > 1e-15) {
    for (double cap : {-h, h}) {
      // Only the cap facing the ray can be entered.
      if ((cap > 0) == (d.z() > 0)) continue;
      const double t = (cap - o.z()) / d.z();
      if (t <= t_min || t >= best) continue;
      const double x = o.x() + t * d.x(), y = o.y() + t * d.y();
      if (x * x + y * y <= r * r) {
        best = t;
        best_n_local = Eigen::Vector3d(0, 0, cap > 0 ? 1.0 : -1.0);
        hit = true;
      }
    }
  }
  if (!hit) return false;
  *t_out = best;
  if (normal) *normal = world_R_local * best_n_local;
  return true;
}

bool Primitive::contains(const Eigen::Vector3d& p, double margin) const {
  const Eigen::Vector3d q = world_R_local.transpose() * (p - centre);
  if (shape == Shape::kBox)
    return std::abs(q.x()) <= half.x() + margin && std::abs(q.y()) <= half.y() + margin &&
           std::abs(q.z()) <= half.z() + margin;
  const double r = half.x() + margin;
  return std::abs(q.z()) <= half.z() + margin && q.x() * q.x() + q.y() * q.y() <= r * r;
}

void Primitive::sampleSurface(double spacing, std::vector<SurfacePoint>* out) const {
  auto emit = [&](const Eigen::Vector3d& local, const Eigen::Vector3d& n_local) {
    out->push_back({centre + world_R_local * local, world_R_local * n_local});
  };
  if (shape == Shape::kBox) {
    for (int a = 0; a < 3; ++a) {
      const int b = (a + 1) % 3, c = (a + 2) % 3;
      const int nb = cellsFor(2 * half[b], spacing), nc = cellsFor(2 * half[c], spacing);
      for (double s : {-1.0, 1.0}) {
        Eigen::Vector3d n = Eigen::Vector3d::Zero();
        n[a] = s;
        for (int i = 0; i < nb; ++i)
          for (int j = 0; j < nc; ++j) {
            Eigen::Vector3d l;
            l[a] = s * half[a];
            l[b] = -half[b] + (i + 0.5) * 2 * half[b] / nb;
            l[c] = -half[c] + (j + 0.5) * 2 * half[c] / nc;
            emit(l, n);
          }
      }
    }
    return;
  }
  const double r = half.x(), h = half.z();
  const int na = std::max(6, cellsFor(2 * kPi * r, spacing)), nh = cellsFor(2 * h, spacing);
  for (int i = 0; i < na; ++i) {
    const double phi = (i + 0.5) * 2 * kPi / na;
    const Eigen::Vector3d n(std::cos(phi), std::sin(phi), 0);
    for (int j = 0; j < nh; ++j)
      emit(Eigen::Vector3d(r * n.x(), r * n.y(), -h + (j + 0.5) * 2 * h / nh), n);
  }
  // Caps: concentric rings of roughly equal area per point.
  const int rings = cellsFor(r, spacing);
  for (double s : {-1.0, 1.0}) {
    for (int k = 0; k < rings; ++k) {
      const double rr = (k + 0.5) * r / rings;
      const int np = k == 0 && rings == 1 ? 1 : std::max(1, cellsFor(2 * kPi * rr, spacing));
      for (int i = 0; i < np; ++i) {
        const double phi = (i + 0.5) * 2 * kPi / np;
        const double rad = np == 1 ? 0.0 : rr;
        emit(Eigen::Vector3d(rad * std::cos(phi), rad * std::sin(phi), s * h),
             Eigen::Vector3d(0, 0, s));
      }
    }
  }
}

void Primitive::transform(const Eigen::Isometry3d& T) {
  world_R_local = T.rotation() * world_R_local;
  centre = T * centre;
}

}  // namespace changemon::sim
