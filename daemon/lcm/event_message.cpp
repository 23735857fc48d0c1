#include "daemon/lcm/event_message.h"

#include <stdexcept>

#include "daemon/lcm/lcm_log.h"

namespace changemon {

change_event_t toEventMessage(const ChangeEvent& e) {
  change_event_t m;
  m.utime = e.utime;
  m.event_seq = e.event_seq;
  m.rig_id = e.rig_id;
  m.session_id = e.session_id;
  m.instance_id = e.instance_id;
  m.category = e.category;
  m.kind = static_cast<int8_t>(e.kind);
  m.confidence = e.confidence;
  m.observed_fraction = e.observed_fraction;
  m.contradicted_fraction = e.contradicted_fraction;
  m.evidence_frames = e.evidence_frames;
  m.voxel_count = e.voxel_count;
  for (int i = 0; i < 3; ++i) {
    m.bbox_min[i] = e.bbox_min[i];
    m.bbox_max[i] = e.bbox_max[i];
  }
  m.last_seen_utime = e.last_seen_utime;
  m.first_evidence_utime = e.first_evidence_utime;
  return m;
}

ChangeEvent toChangeEvent(const change_event_t& m) {
  if (m.kind != change_event_t::REMOVED && m.kind != change_event_t::ADDED &&
      m.kind != change_event_t::RETURNED)
    throw std::runtime_error("change_event_t.kind: unknown value " + std::to_string(m.kind));
  ChangeEvent e;
  e.utime = m.utime;
  e.event_seq = m.event_seq;
  e.rig_id = m.rig_id;
  e.session_id = m.session_id;
  e.instance_id = m.instance_id;
  e.category = m.category;
  e.kind = static_cast<ChangeKind>(m.kind);
  e.confidence = m.confidence;
  e.observed_fraction = m.observed_fraction;
  e.contradicted_fraction = m.contradicted_fraction;
  e.evidence_frames = m.evidence_frames;
  e.voxel_count = m.voxel_count;
  for (int i = 0; i < 3; ++i) {
    e.bbox_min[i] = m.bbox_min[i];
    e.bbox_max[i] = m.bbox_max[i];
  }
  e.last_seen_utime = m.last_seen_utime;
  e.first_evidence_utime = m.first_evidence_utime;
  return e;
}

std::vector<ChangeEvent> readEventsFromLcmLog(const std::string& path, const std::string& channel) {
  LcmLogReader reader(path);
  std::vector<ChangeEvent> events;
  for (int64_t index = 0;; ++index) {
    std::optional<LogMessage> msg = reader.next();
    if (!msg) break;
    if (msg->channel != channel) continue;
    const std::string where = path + ": message " + std::to_string(index) + " on " + channel;
    change_event_t m;
    if (!decodeMessage(msg->data, &m)) throw std::runtime_error(where + ": not a change_event_t");
    try {
      events.push_back(toChangeEvent(m));
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(where + ": " + e.what());
    }
  }
  return events;
}

}  // namespace changemon
