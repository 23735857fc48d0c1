#include "daemon/lcm/status_text.h"

#include <cstdio>

namespace changemon {

std::string formatStatusLine(const status_t& s) {
  std::string rejects;
  for (int i = 0; i < s.num_reject_reasons; ++i) {
    if (s.reject_counts[i] == 0) continue;
    rejects += (rejects.empty() ? " (" : ", ") + s.reject_reasons[i] + " " +
               std::to_string(s.reject_counts[i]);
  }
  if (!rejects.empty()) rejects += ")";
  char buf[768];
  std::snprintf(
      buf, sizeof buf,
      "frames %lld received, %lld integrated (%lld while registration settled), %lld "
      "dropped, %lld rejected%s; queue %d; "
      "instances %d tentative, %d confirmed, %d removed; events %lld; map %lld nodes "
      "%.1f MB; integrate p50 %.1f ms p99 %.1f ms; up %.0f s%s%s",
      static_cast<long long>(s.frames_received), static_cast<long long>(s.frames_integrated),
      static_cast<long long>(s.frames_unsettled), static_cast<long long>(s.frames_dropped),
      static_cast<long long>(s.frames_rejected), rejects.c_str(), s.queue_depth,
      s.instances_tentative, s.instances_confirmed, s.instances_removed,
      static_cast<long long>(s.events_published), static_cast<long long>(s.map_nodes),
      static_cast<double>(s.map_bytes) / 1e6, s.integrate_ms_p50, s.integrate_ms_p99, s.uptime_s,
      s.state_error.empty() ? "" : "; STATE ERROR: ", s.state_error.c_str());
  return buf;
}

}  // namespace changemon
