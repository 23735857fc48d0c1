#pragma once
// Earlier views of the scene, for "was this space seen empty before?" (ADDED). The mapping's
// view history of downsampled keyframes provides them; a keyframe is a DecodedFrame (depth,
// confidence and labels, usually at reduced resolution with scaled intrinsics).

#include <cstdint>
#include <functional>

#include "mapping/core/frame.h"

namespace changemon {

class PriorViews {
 public:
  virtual ~PriorViews() = default;
  // Calls `fn` for every stored keyframe with utime < before_utime, oldest first. `fn` returns
  // false to stop early.
  virtual void forEachBefore(int64_t before_utime,
                             const std::function<bool(const DecodedFrame&)>& fn) const = 0;
};

}  // namespace changemon
