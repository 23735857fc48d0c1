#include "detection/core/prior_views.h"

#include "detection/evidence/footprint_evidence.h"

namespace changemon {

PriorViewAnswer FramePriorViews::ask(const std::vector<Eigen::Vector3f>& voxels,
                                     const std::string& category, double voxel_size,
                                     int64_t before_utime) const {
  PriorViewAnswer a;
  a.votes.assign(voxels.size(), PriorVoxelVotes{});
  std::vector<VoxelEvidence> per_voxel;
  for (const DecodedFrame& f : frames) {
    if (f.utime >= before_utime) continue;
    EvidenceFrame ef(f, FootprintEvidenceParams());
    FootprintEvidence e = evaluateFootprint(ef, category, voxels, voxel_size, &per_voxel);
    if (e.support + e.contradicted() == 0) continue;
    ++a.views_with_evidence;
    if (e.contradicted() > 0 && (a.first_empty_utime == 0 || f.utime < a.first_empty_utime))
      a.first_empty_utime = f.utime;
    for (size_t i = 0; i < voxels.size(); ++i) {
      switch (per_voxel[i]) {
        case VoxelEvidence::kSupport:
          ++a.votes[i].own_class;
          break;
        case VoxelEvidence::kSeenThrough:
          ++a.votes[i].empty;
          break;
        case VoxelEvidence::kOtherClass:
          ++a.votes[i].other_class;
          break;
        default:
          break;
      }
    }
  }
  return a;
}

}  // namespace changemon
