#include "mapping/simulation/session_changes.h"

#include <algorithm>
#include <cmath>

#include "mapping/simulation/scene_builder.h"
#include "mapping/simulation/sim_random.h"

namespace changemon::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;

void shuffle(std::vector<int>& v, std::mt19937_64& rng) {
  for (int i = static_cast<int>(v.size()) - 1; i > 0; --i)
    std::swap(v[i], v[uniformInt(rng, 0, i)]);
}
Eigen::Vector3d randomUnit(std::mt19937_64& rng) {
  Eigen::Vector3d v(gaussian(rng), gaussian(rng), gaussian(rng));
  return v.norm() < 1e-9 ? Eigen::Vector3d::UnitX() : v.normalized();
}
}  // namespace

bool supportsAnother(const Scene& scene, int index) {
  const Eigen::AlignedBox3d b = scene.objects[index].aabb();
  for (int i = 0; i < static_cast<int>(scene.objects.size()); ++i) {
    if (i == index || scene.objects[i].parts.empty() || !scene.objects[i].is_thing) continue;
    const Eigen::AlignedBox3d o = scene.objects[i].aabb();
    if (std::abs(o.min().z() - b.max().z()) < 0.004 && o.min().x() < b.max().x() &&
        o.max().x() > b.min().x() && o.min().y() < b.max().y() && o.max().y() > b.min().y())
      return true;
  }
  return false;
}

Eigen::Isometry3d registrationError(int session, uint64_t seed, const ChangeOptions& options) {
  Eigen::Isometry3d E = Eigen::Isometry3d::Identity();
  if (session == 0) return E;
  std::mt19937_64 rng = makeRng(seed, "registration", static_cast<uint64_t>(session));
  const double t = uniform(rng, 0.3, 1.0) * options.registration_error_m;
  const double a = uniform(rng, 0.3, 1.0) * options.registration_error_deg * kPi / 180;
  const Eigen::Vector3d td = randomUnit(rng), axis = randomUnit(rng);
  E.translate(t * td);
  E.rotate(Eigen::AngleAxisd(a, axis));
  return E;
}

Scene applySessionChanges(const Scene& previous, int session, uint64_t seed,
                          const ChangeOptions& options, std::set<int32_t>* changed,
                          int32_t* next_gt_id, SessionChangeSet* out) {
  *out = SessionChangeSet();
  out->registration_error = registrationError(session, seed, options);
  Scene scene = previous;
  std::mt19937_64 rng = makeRng(seed, "changes", static_cast<uint64_t>(session));

  std::vector<int> eligible;  // indices of monitored, not yet changed objects
  for (int i = 0; i < static_cast<int>(scene.objects.size()); ++i) {
    const SimObject& o = scene.objects[i];
    if (o.monitored && !changed->count(o.gt_id)) eligible.push_back(i);
  }
  const int n = static_cast<int>(eligible.size());
  std::set<int> remove, keep;  // object indices

  // A laptop leaves its keyboard behind.
  for (int i : eligible) {
    const SimObject& o = scene.objects[i];
    const int k = o.companion_gt_id ? scene.indexOf(o.companion_gt_id) : -1;
    if (o.category == "laptop" && k >= 0 && !changed->count(o.companion_gt_id)) {
      remove.insert(i);
      keep.insert(k);
      break;
    }
  }
  const double share = uniform(rng, options.remove_min_share, options.remove_max_share);
  const int lo = static_cast<int>(std::ceil(options.remove_min_share * n - 1e-9));
  const int hi = static_cast<int>(std::floor(options.remove_max_share * n + 1e-9));
  const int target = std::clamp(static_cast<int>(std::lround(share * n)), lo, std::max(lo, hi));
  // Small objects wedged between others: up to three of them, or a quarter of the removals.
  std::vector<int> wedged, rest;
  for (int i : eligible) {
    if (remove.count(i) || keep.count(i) || supportsAnother(scene, i)) continue;
    (scene.objects[i].wedged ? wedged : rest).push_back(i);
  }
  shuffle(wedged, rng);
  shuffle(rest, rng);
  const int wedged_quota =
      std::min<int>({3, static_cast<int>(wedged.size()), std::max(1, target / 4)});
  for (int k = 0; k < wedged_quota && static_cast<int>(remove.size()) < target; ++k)
    remove.insert(wedged[k]);
  for (int k = wedged_quota; k < static_cast<int>(wedged.size()); ++k) rest.push_back(wedged[k]);
  shuffle(rest, rng);
  // Neighbours of a removed wedged object stay (it leaves a gap between them), so they are put
  // last in the queue of removal candidates.
  auto touchesRemovedWedged = [&](int i) {
    const Eigen::AlignedBox3d b = scene.objects[i].aabb();
    for (int k = 0; k < wedged_quota; ++k) {
      const Eigen::AlignedBox3d w = scene.objects[wedged[k]].aabb();
      if (b.intersects(Eigen::AlignedBox3d(w.min().array() - 0.06, w.max().array() + 0.06)))
        return true;
    }
    return false;
  };
  std::stable_partition(rest.begin(), rest.end(), [&](int i) { return !touchesRemovedWedged(i); });
  size_t next = 0;
  while (static_cast<int>(remove.size()) < target && next < rest.size())
    remove.insert(rest[next++]);

  // Moves among the objects that stay.
  std::vector<int> movable(rest.begin() + next, rest.end());
  // Moves only between the first two passes: the ground truth describes a moved object as at
  // its old place in the first pass and at the new one from the second on.
  const int moves = session == 1 ? uniformInt(rng, options.min_moves, options.max_moves) : 0;
  std::vector<int> moved_idx;
  SceneBuilder builder(&scene, &rng, *next_gt_id);
  for (int i : movable) {
    if (static_cast<int>(moved_idx.size()) >= moves) break;
    if (keep.count(i) || touchesRemovedWedged(i)) continue;
    SimObject& o = scene.objects[i];
    bool ok = false;
    if (o.support < 0) {
      ok = builder.moveOnFloor(i);
    } else if (!scene.supports.empty()) {
      for (int attempt = 0; attempt < 6 && !ok; ++attempt)
        ok = builder.relocate(i, uniformInt(rng, 0, static_cast<int>(scene.supports.size()) - 1));
    }
    if (ok) moved_idx.push_back(i);
  }

  for (int i : moved_idx) {
    out->moved.push_back(scene.objects[i].gt_id);
    changed->insert(scene.objects[i].gt_id);
  }
  for (int i : remove) {
    out->removed.push_back(scene.objects[i].gt_id);
    changed->insert(scene.objects[i].gt_id);
  }
  // Erase from the back so indices stay valid.
  for (auto it = remove.rbegin(); it != remove.rend(); ++it)
    scene.objects.erase(scene.objects.begin() + *it);

  // Additions: new things put down on random supports.
  const int additions =
      std::max(options.min_additions, static_cast<int>(std::lround(options.add_share * n)));
  static const ItemKind kKinds[] = {ItemKind::kBook,  ItemKind::kBottle,   ItemKind::kCup,
                                    ItemKind::kPhone, ItemKind::kKeyboard, ItemKind::kLaptop,
                                    ItemKind::kBook,  ItemKind::kCup};
  for (int attempt = 0; attempt < 8 * additions &&
                        static_cast<int>(out->added.size()) < additions && !scene.supports.empty();
       ++attempt) {
    const int support = uniformInt(rng, 0, static_cast<int>(scene.supports.size()) - 1);
    for (int32_t id : builder.place(kKinds[uniformInt(rng, 0, 7)], support)) {
      out->added.push_back(id);
      changed->insert(id);
    }
  }
  *next_gt_id = builder.nextGtId();
  // The room faces were the first objects and removals came after them: indices unchanged.
  scene.build();
  return scene;
}

}  // namespace changemon::sim
