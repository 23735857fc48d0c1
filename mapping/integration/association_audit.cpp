// LabelledMap::auditAssociation (labelled_map.h, AssociationAudit): each monitored segment's
// outcome after steps 1-4b (and 2x), judged by outside names of the objects. Diagnosis only: it
// reads the round and the map and changes neither.
#include <algorithm>
#include <map>

#include "mapping/integration/labelled_map.h"

namespace changemon {

void LabelledMap::auditAssociation(const DecodedFrame& frame, const AssociationRound& round) {
  // An instance is named by its footprint, with the segment's index for the category (the
  // instance is of the segment's class wherever it is asked about).
  std::map<uint32_t, int64_t> instance_name;
  const auto instanceName = [&](uint32_t root, uint32_t s) {
    auto it = instance_name.find(root);
    if (it != instance_name.end()) return it->second;
    const InstanceRecord* rec = registry_.instance(root);
    int64_t name = -1;
    if (rec) {
      std::vector<Eigen::Vector3d> footprint;
      for (const auto& k : rec->footprint) footprint.push_back(registry_.voxelCenter(k));
      name = audit_names_(frame, s, footprint);
    }
    instance_name.emplace(root, name);
    return name;
  };

  std::vector<int64_t> names(segment_instance_.size(), -1);
  std::vector<Eigen::Vector3d> centres;
  for (uint32_t s : round.order) {
    segmentVoxelCentres(s, &centres);
    names[s] = audit_names_(frame, s, centres);
  }
  for (uint32_t s : round.order) {
    const int64_t name = names[s];
    if (name < 0) {
      ++audit_.unnamed;
      continue;
    }
    if (round.abstain[s]) {
      ++audit_.sat_out;
      continue;
    }
    // Its object's instance among those the frame shows (rendered_ is ordered by root).
    uint32_t own = 0;
    for (const RenderedOverlap& r : rendered_) {
      if (r.visible < render_params_.min_hits) continue;
      const InstanceRecord* rec = registry_.instance(r.root);
      if (!rec || rec->class_id != segment_class_[s] || instanceName(r.root, s) != name) continue;
      own = registry_.find(r.root);
      break;
    }
    if (segment_instance_[s] != 0) {
      const uint32_t joined = registry_.find(segment_instance_[s]);
      if (instanceName(joined, s) == name)
        ++audit_.joined_own;
      else if (own != 0)
        ++audit_.joined_other_own_in_view;
      else
        ++audit_.joined_other_none_in_view;
      continue;
    }
    if (own == 0) {
      ++audit_.new_none_in_view;
      continue;
    }
    bool taken_by_same = false, taken_by_other = false;
    for (uint32_t t : round.order) {
      if (t == s || segment_instance_[t] == 0 || registry_.find(segment_instance_[t]) != own)
        continue;
      (names[t] == name ? taken_by_same : taken_by_other) = true;
    }
    const bool voted = std::any_of(
        round.votes.begin(), round.votes.end(),
        [&](const AssociationVote& v) { return v.segment == s && registry_.find(v.root) == own; });
    if (taken_by_same)
      ++audit_.new_own_taken_by_same;
    else if (taken_by_other)
      ++audit_.new_own_taken_by_other;
    else if (voted && seenElsewhere(s, own))
      ++audit_.new_own_vetoed;
    else
      ++audit_.new_own_unmatched;
  }
}

}  // namespace changemon
