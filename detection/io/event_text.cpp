#include "detection/io/event_text.h"

#include <cctype>
#include <cstdio>

namespace changemon {

std::string formatEventLine(const ChangeEvent& e) {
  std::string kind = changeKindName(e.kind);
  for (char& c : kind) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  char last_seen[64] = "never seen";
  if (e.last_seen_utime > 0)
    std::snprintf(last_seen, sizeof last_seen, "last seen %.1f s before",
                  static_cast<double>(e.utime - e.last_seen_utime) * 1e-6);
  char buf[640];
  std::snprintf(buf, sizeof buf,
                "#%lld %s %s (instance %lld) confidence %.2f: observed %.0f %% of %d voxels, "
                "%.0f %% contradicted, over %d frames; box [%.2f %.2f %.2f]..[%.2f %.2f %.2f] m; "
                "%s; session %s rig %s; t=%lld.%06lld",
                static_cast<long long>(e.event_seq), kind.c_str(), e.category.c_str(),
                static_cast<long long>(e.instance_id), e.confidence, 100.0 * e.observed_fraction,
                e.voxel_count, 100.0 * e.contradicted_fraction, e.evidence_frames, e.bbox_min[0],
                e.bbox_min[1], e.bbox_min[2], e.bbox_max[0], e.bbox_max[1], e.bbox_max[2],
                last_seen, e.session_id.c_str(), e.rig_id.c_str(),
                static_cast<long long>(e.utime / 1000000),
                static_cast<long long>(e.utime % 1000000));
  return buf;
}

}  // namespace changemon
