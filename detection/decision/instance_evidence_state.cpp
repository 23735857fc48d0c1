#include "detection/decision/instance_evidence_state.h"

#include <algorithm>
#include <cmath>

namespace changemon {

InstanceEvidenceParams InstanceEvidenceParams::fromConfig(const DetectionConfig& config) {
  InstanceEvidenceParams p;
  p.logodds_seen_through = config.logodds_seen_through;
  p.logodds_other_class = config.logodds_other_class;
  p.logodds_support = config.logodds_support;
  p.logodds_min = config.logodds_min;
  p.logodds_max = config.logodds_max;
  p.returned_support = config.returned_support;
  p.min_frame_voxels = config.min_frame_voxels;
  p.removed_confidence = config.removed_confidence;
  p.min_coverage = config.min_coverage;
  p.min_evidence_frames = config.min_evidence_frames;
  return p;
}

void EvidenceEpisode::reset(size_t footprint_size) {
  observed_bits.assign((footprint_size + 63) / 64, 0);
  observed_voxels = 0;
  frames = 0;
  first_utime = 0;
  evidence_voxels = 0;
  contradicted_voxels = 0;
}

void EvidenceEpisode::add(const std::vector<VoxelEvidence>& per_voxel, const FootprintEvidence& e,
                          int64_t utime) {
  for (size_t i = 0; i < per_voxel.size() && i / 64 < observed_bits.size(); ++i) {
    VoxelEvidence v = per_voxel[i];
    if (v == VoxelEvidence::kUnobserved || v == VoxelEvidence::kOccluded) continue;
    uint64_t bit = uint64_t{1} << (i % 64);
    if (!(observed_bits[i / 64] & bit)) {
      observed_bits[i / 64] |= bit;
      ++observed_voxels;
    }
  }
  if (frames == 0) first_utime = utime;
  ++frames;
  evidence_voxels += e.support + e.contradicted();
  contradicted_voxels += e.contradicted();
}

InstanceEvidenceState::InstanceEvidenceState(size_t footprint_size, int64_t last_seen_utime)
    : last_seen_utime_(last_seen_utime) {
  resetFootprint(footprint_size);
}

void InstanceEvidenceState::resetFootprint(size_t footprint_size) {
  footprint_size_ = footprint_size;
  absent_.reset(footprint_size);
  present_.reset(footprint_size);
}

FrameVerdict InstanceEvidenceState::update(const FootprintEvidence& e,
                                           const std::vector<VoxelEvidence>& per_voxel,
                                           int64_t utime, const InstanceEvidenceParams& params) {
  const int32_t evidence = e.support + e.contradicted();
  if (evidence < std::max(1, params.min_frame_voxels)) return FrameVerdict::kNoEvidence;
  ++frames_with_evidence_;

  const double support_share = static_cast<double>(e.support) / evidence;
  // A frame that saw only a sliver of the footprint weighs less: a handful of edge voxels that
  // registration error pushed off the object must not count like a full view.
  const double sliver = std::max<double>(params.min_frame_voxels, 0.1 * footprint_size_);
  const double weight = std::min(1.0, evidence / sliver);
  const double delta = weight * (params.logodds_seen_through * e.seen_through / evidence +
                                 params.logodds_other_class * e.other_class / evidence -
                                 params.logodds_support * support_share);
  log_odds_ = std::clamp(log_odds_ + delta, params.logodds_min, params.logodds_max);

  FrameVerdict verdict;
  if (support_share >= params.returned_support) {
    verdict = FrameVerdict::kSupported;
    last_seen_utime_ = utime;
    absent_.reset(footprint_size_);
    present_.add(per_voxel, e, utime);
  } else {
    verdict = support_share <= 1.0 - params.returned_support ? FrameVerdict::kContradicted
                                                             : FrameVerdict::kMixed;
    if (verdict == FrameVerdict::kContradicted) present_.reset(footprint_size_);
    absent_.add(per_voxel, e, utime);
  }
  return verdict;
}

double InstanceEvidenceState::absentProbability() const {
  return 1.0 / (1.0 + std::exp(-log_odds_));
}

double InstanceEvidenceState::coverage() const {
  return footprint_size_ ? static_cast<double>(absent_.observed_voxels) / footprint_size_ : 0.0;
}

double InstanceEvidenceState::supportCoverage() const {
  return footprint_size_ ? static_cast<double>(present_.observed_voxels) / footprint_size_ : 0.0;
}

bool InstanceEvidenceState::removalDecided(const InstanceEvidenceParams& params) const {
  return absentProbability() >= params.removed_confidence && coverage() >= params.min_coverage &&
         absent_.frames >= params.min_evidence_frames;
}

bool InstanceEvidenceState::returnDecided(const InstanceEvidenceParams& params) const {
  return log_odds_ < 0 && present_.frames >= params.min_evidence_frames;
}

}  // namespace changemon
