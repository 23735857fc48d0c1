#pragma once
// A confident change of one instance: the plain form of change_event_t (same field names),
// used by the detectors, the event journal, the evaluation and the tools.

#include <array>
#include <cstdint>
#include <optional>
#include <string>

namespace changemon {

enum class ChangeKind : int8_t { kRemoved = 1, kAdded = 2, kReturned = 3 };

// "removed", "added", "returned" (the JSON form); parse returns nullopt for anything else.
const char* changeKindName(ChangeKind kind);
std::optional<ChangeKind> parseChangeKind(const std::string& name);

struct ChangeEvent {
  int64_t utime = 0;      // sensor time of the deciding frame, microseconds
  int64_t event_seq = 0;  // 1, 2, 3 ... assigned by the journal, never reused
  std::string rig_id;
  std::string session_id;
  int64_t instance_id = 0;
  std::string category;
  ChangeKind kind = ChangeKind::kRemoved;
  float confidence = 0;             // 0..1
  float observed_fraction = 0;      // share of the instance's volume observed in the evidence
  float contradicted_fraction = 0;  // share of the observed part seen empty or another class
  int32_t evidence_frames = 0;
  int32_t voxel_count = 0;
  std::array<double, 3> bbox_min{};
  std::array<double, 3> bbox_max{};
  int64_t last_seen_utime = 0;
  int64_t first_evidence_utime = 0;
};

}  // namespace changemon
