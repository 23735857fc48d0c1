#pragma once
// What happens in the room between two passes: 15-30 % of the monitored objects are taken
// away (always including small ones wedged between others when there are any, and a laptop
// that leaves its external keyboard behind), a few new ones are put down, a few are moved (a
// removal at the old place plus an addition at the new one), the rest stays. Each later pass
// also gets a registration error: its poses are reported in a slightly wrong world frame.
// An object changes at most once over all passes.

#include <Eigen/Geometry>
#include <cstdint>
#include <set>
#include <vector>

#include "mapping/simulation/scene.h"

namespace changemon::sim {

struct ChangeOptions {
  double remove_min_share = 0.15;  // of the monitored objects that have not changed yet
  double remove_max_share = 0.30;
  double add_share = 0.1;  // additions per monitored object of the pass before
  int min_additions = 2;
  int min_moves = 1;  // moves happen between t0 and t1 only
  int max_moves = 3;
  double registration_error_m = 0.015;  // maximum translation error of a later pass
  double registration_error_deg = 0.5;  // maximum rotation error of a later pass
};

struct SessionChangeSet {
  std::vector<int32_t> removed, added, moved;  // gt ids
  // reported_world_T_world of the pass: poses are published as error * true pose.
  Eigen::Isometry3d registration_error = Eigen::Isometry3d::Identity();
};

// The scene of pass `session` (>= 1) from the one before. `changed` holds the gt ids that have
// changed in earlier passes (they change no more) and is extended; *next_gt_id gives ids to
// additions.
Scene applySessionChanges(const Scene& previous, int session, uint64_t seed,
                          const ChangeOptions& options, std::set<int32_t>* changed,
                          int32_t* next_gt_id, SessionChangeSet* out);

// A random rigid error with translation and rotation up to the options' maxima (identity for
// pass 0).
Eigen::Isometry3d registrationError(int session, uint64_t seed, const ChangeOptions& options);

// True if another object rests on top of object `index` (a book under a book): taking it away
// would leave the other floating, so the change generator does not remove or move it.
bool supportsAnother(const Scene& scene, int index);

}  // namespace changemon::sim
