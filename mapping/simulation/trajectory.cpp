#include "mapping/simulation/trajectory.h"

#include <algorithm>
#include <cmath>

#include "mapping/simulation/sim_random.h"

namespace changemon::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;
using Eigen::Vector2d;
using Eigen::Vector3d;

// A keyframe of the route: where the camera is and what it looks at, at route time `time`.
struct Key {
  double time;
  Vector3d eye;
  Vector3d target;
};

Vector3d clampInside(const Scene& scene, Vector3d p, double margin) {
  for (int a = 0; a < 2; ++a)
    p[a] = std::clamp(p[a], scene.room.min()[a] + margin, scene.room.max()[a] - margin);
  return p;
}

// Smooth pseudo-random wobble: a sum of three sinusoids with random frequency and phase.
struct Wobble {
  double freq[3], phase[3], amp[3];
  void init(std::mt19937_64& rng, double amplitude) {
    for (int i = 0; i < 3; ++i) {
      freq[i] = uniform(rng, 0.15, 1.5) * (i + 1);
      phase[i] = uniform(rng, 0, 2 * kPi);
      amp[i] = amplitude / (i + 1.5);
    }
  }
  double at(double t) const {
    double v = 0;
    for (int i = 0; i < 3; ++i) v += amp[i] * std::sin(2 * kPi * freq[i] * t + phase[i]);
    return v;
  }
};
}  // namespace

const char* coverageName(Coverage c) {
  switch (c) {
    case Coverage::kWell:
      return "well";
    case Coverage::kGlimpse:
      return "glimpse";
    case Coverage::kNone:
      return "none";
  }
  return "?";
}

Eigen::Isometry3d lookAt(const Vector3d& eye, const Vector3d& target) {
  Vector3d z = target - eye;
  if (z.norm() < 1e-9) z = Vector3d::UnitX();
  z.normalize();
  Vector3d x = z.cross(Vector3d::UnitZ());
  if (x.norm() < 1e-6) x = Vector3d::UnitX();  // looking straight up or down
  x.normalize();
  const Vector3d y = z.cross(x);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

std::vector<Coverage> planCoverage(const Scene& scene, int session, uint64_t seed,
                                   const TrajectoryOptions& options) {
  const int n = static_cast<int>(scene.view_targets.size());
  std::vector<Coverage> c(n, Coverage::kWell);
  if (session == 0 || n == 0) return c;
  std::mt19937_64 rng = makeRng(seed, "coverage", static_cast<uint64_t>(session));
  for (int i = 0; i < n; ++i) {
    const double r = uniform01(rng);
    c[i] = r < options.well_share                           ? Coverage::kWell
           : r < options.well_share + options.glimpse_share ? Coverage::kGlimpse
                                                            : Coverage::kNone;
  }
  // Every later pass has all three cases when there are enough targets.
  if (n >= 3 && options.well_share > 0 && options.glimpse_share > 0 &&
      options.well_share + options.glimpse_share < 1) {
    std::vector<int> order(n);
    for (int i = 0; i < n; ++i) order[i] = i;
    for (int i = n - 1; i > 0; --i) std::swap(order[i], order[uniformInt(rng, 0, i)]);
    auto has = [&](Coverage k) { return std::count(c.begin(), c.end(), k) > 0; };
    if (!has(Coverage::kWell)) c[order[0]] = Coverage::kWell;
    if (!has(Coverage::kGlimpse)) c[order[1]] = Coverage::kGlimpse;
    if (!has(Coverage::kNone)) c[order[2]] = Coverage::kNone;
  } else if (!std::count(c.begin(), c.end(), Coverage::kWell)) {
    c[0] = Coverage::kWell;
  }
  return c;
}

std::vector<Eigen::Isometry3d> makeTrajectory(const Scene& scene,
                                              const std::vector<Coverage>& coverage, int frames,
                                              int session, uint64_t seed,
                                              const TrajectoryOptions& options) {
  std::mt19937_64 rng = makeRng(seed, "trajectory", static_cast<uint64_t>(session));
  const Vector3d centre = scene.room.center();
  const double hmin = options.min_height_m, hmax = options.max_height_m;

  // Visit order: around the room by the angle of the furniture, from a random start and in a
  // random direction, so passes approach things from different sides.
  std::vector<int> order;
  for (int i = 0; i < static_cast<int>(scene.view_targets.size()); ++i)
    if (i >= static_cast<int>(coverage.size()) || coverage[i] != Coverage::kNone)
      order.push_back(i);
  auto angle = [&](int i) {
    const ViewTarget& v = scene.view_targets[i];
    const Vector2d p = v.look_at.head<2>() + v.front - centre.head<2>();
    return std::atan2(p.y(), p.x());
  };
  const double start = uniform(rng, -kPi, kPi);
  const bool ccw = bernoulli(rng, 0.5);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    double da = std::remainder(angle(a) - start, 2 * kPi) + kPi;
    double db = std::remainder(angle(b) - start, 2 * kPi) + kPi;
    return ccw ? da < db : da > db;
  });

  std::vector<Key> keys;
  double t = 0;
  auto addKey = [&](double dt, const Vector3d& eye, const Vector3d& target) {
    if (!keys.empty()) {
      // Walking from the previous key takes at least the distance at 0.8 m/s.
      dt = std::max(dt, (eye - keys.back().eye).norm() / 0.8);
      t += dt;
    }
    keys.push_back({t, eye, target});
  };
  // Start in the middle of the room, looking at the first target.
  const Vector3d first_target =
      order.empty() ? centre + Vector3d(1, 0, 0) : scene.view_targets[order[0]].look_at;
  addKey(0, Vector3d(centre.x(), centre.y(), uniform(rng, hmin, hmax)), first_target);

  for (int i : order) {
    const ViewTarget& v = scene.view_targets[i];
    const bool well = i >= static_cast<int>(coverage.size()) || coverage[i] == Coverage::kWell;
    const Vector2d tangent(-v.front.y(), v.front.x());
    const Vector3d tan3(tangent.x(), tangent.y(), 0), front3(v.front.x(), v.front.y(), 0);
    if (well) {
      // Sweep along the furniture, at two heights of the look point, from 1.0-1.6 m away.
      const double dist = uniform(rng, 1.0, 1.6);
      const double half = 0.5 * v.width + 0.15;
      const double dir = bernoulli(rng, 0.5) ? 1.0 : -1.0;
      const int steps = 3;
      for (int pass = 0; pass < 2; ++pass) {
        const double dz = (pass == 0 ? 0.25 : -0.25) * v.height;
        for (int k = 0; k <= steps; ++k) {
          const double s = dir * (pass == 0 ? 1 : -1) * (-half + 2 * half * k / steps);
          Vector3d eye = v.look_at + front3 * dist + tan3 * (0.6 * s);
          eye.z() = uniform(rng, hmin, hmax);
          eye = clampInside(scene, eye, 0.4);
          const Vector3d target = v.look_at + tan3 * s + Vector3d(0, 0, dz);
          addKey(k == 0 && pass == 0 ? 1.5 : 0.9, eye, target);
        }
      }
    } else {
      // A glimpse: passing by at a distance, the phone pointed at it for a moment, from one side.
      const double dist = uniform(rng, 2.0, 2.8);
      const double side = bernoulli(rng, 0.5) ? 1.0 : -1.0;
      const Vector3d offset = front3 * dist + tan3 * (side * uniform(rng, 0.5, 1.2));
      Vector3d eye = clampInside(scene, v.look_at + offset, 0.4);
      eye.z() = uniform(rng, hmin, hmax);
      const Vector3d from = v.look_at + tan3 * (side * 0.9 * v.width);
      const Vector3d to = v.look_at + tan3 * (-side * 0.2 * v.width);
      addKey(1.5, eye, from);
      addKey(0.35, eye + tan3 * (-side * 0.1), to);
      // Look away again (towards the room centre) before walking on.
      addKey(0.3, eye + tan3 * (-side * 0.2), Vector3d(centre.x(), centre.y(), eye.z() - 0.3));
    }
  }
  if (keys.size() == 1) addKey(2.0, keys[0].eye + Vector3d(0.2, 0, 0), keys[0].target);

  Wobble wob[6];
  for (int i = 0; i < 3; ++i) wob[i].init(rng, options.position_jitter_m);
  for (int i = 3; i < 6; ++i) wob[i].init(rng, options.rotation_jitter_deg * kPi / 180);

  std::vector<Eigen::Isometry3d> poses;
  poses.reserve(frames);
  const double total = keys.back().time;
  size_t seg = 0;
  for (int f = 0; f < frames; ++f) {
    const double tf = frames > 1 ? total * f / (frames - 1) : 0.0;
    while (seg + 2 < keys.size() && keys[seg + 1].time < tf) ++seg;
    const Key& a = keys[seg];
    const Key& b = keys[std::min(seg + 1, keys.size() - 1)];
    double u = b.time > a.time ? std::clamp((tf - a.time) / (b.time - a.time), 0.0, 1.0) : 0.0;
    u = u * u * (3 - 2 * u);  // ease in and out: people stop at each view
    Vector3d eye = a.eye + u * (b.eye - a.eye);
    // Interpolating the look point linearly turns the view smoothly between targets.
    const Vector3d target = a.target + u * (b.target - a.target);
    // Seconds of route time drive the wobble, so it looks the same at any frame budget.
    const double ts = tf;
    eye += Vector3d(wob[0].at(ts), wob[1].at(ts), wob[2].at(ts));
    std::mt19937_64 frng =
        makeRng(seed, "shake", static_cast<uint64_t>(session), static_cast<uint64_t>(f));
    eye += options.shake_m * Vector3d(gaussian(frng), gaussian(frng), gaussian(frng));
    // Never inside furniture: step towards the room centre until free.
    for (int k = 0; k < 40 && scene.occupied(eye, -1); ++k)
      eye += 0.05 * (Vector3d(centre.x(), centre.y(), eye.z()) - eye).normalized();
    Eigen::Isometry3d T = lookAt(eye, target);
    const double sr = options.shake_deg * kPi / 180;
    const Eigen::Matrix3d jitter =
        (Eigen::AngleAxisd(wob[3].at(ts) + sr * gaussian(frng), Vector3d::UnitX()) *
         Eigen::AngleAxisd(wob[4].at(ts) + sr * gaussian(frng), Vector3d::UnitY()) *
         Eigen::AngleAxisd(wob[5].at(ts) + sr * gaussian(frng), Vector3d::UnitZ()))
            .toRotationMatrix();
    T.linear() = T.linear() * jitter;
    poses.push_back(T);
  }
  return poses;
}

}  // namespace changemon::sim
