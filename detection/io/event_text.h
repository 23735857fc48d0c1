#pragma once
// The readable one-line form of a change event, for operators: the daemon's log line per event
// and `changemon events` print exactly this.

#include <string>

#include "detection/core/change_event.h"

namespace changemon {

// e.g. "#12 REMOVED laptop (instance 7) confidence 0.97: observed 82 % of 1204 voxels, 91 %
// contradicted, over 14 frames; box [1.20 0.40 0.72]..[1.55 0.68 0.76] m; last seen 12.3 s
// before; session t1 rig sim; t=1700000123.456789"
std::string formatEventLine(const ChangeEvent& event);

}  // namespace changemon
