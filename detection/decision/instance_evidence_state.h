#pragma once
// Evidence about one instance accumulated over frames: a clamped log-odds of "absent", and the
// evidence episode since the instance was last seen (supported), whose coverage (share of the
// footprint observed) gates a REMOVED decision so missing evidence never removes anything.
//
// Robustness lives in the frame weights: occlusion and unobserved voxels are no evidence at
// all; another-class contradiction weighs less than seen-through (segmenters mislabel and miss);
// a frame's shares are of everything it revealed at the footprint, a surface there without the
// instance's label included (a segmenter miss: no support, but no empty space either);
// a frame's weight is its evidence share, so a few edge voxels off by registration error cannot
// outvote the rest; the clamp keeps an instance that sat still for an hour able to flip within a
// few frames.

#include <algorithm>
#include <cstdint>
#include <istream>
#include <ostream>
#include <vector>

#include "detection/detection_config.h"
#include "detection/evidence/footprint_evidence.h"

namespace changemon {

struct InstanceEvidenceParams {
  double logodds_seen_through = 1.0;
  double logodds_other_class = 0.6;
  double logodds_support = 1.0;
  double logodds_min = -2.0;
  double logodds_max = 4.0;
  double returned_support = 0.6;  // support share of a frame's evidence that means "seen"
  int min_frame_voxels = 4;       // evidence voxels a frame needs to count
  double removed_confidence = 0.95;
  double min_coverage = 0.5;
  int min_evidence_frames = 3;
  // REMOVED also needs the absent episode's contradicted voxels to be at least this share of
  // everything it revealed (support, contradiction and unlabelled surface, summed over its
  // frames). The log-odds already weigh each frame's contradiction against the unlabelled
  // surface beside it, but summed over many frames a small share still adds up to the
  // confidence: a present book the segmenter keeps missing (its surface there, unlabelled, at
  // most positions) seen through at a few edge positions every frame. 0: off.
  double removed_min_contradicted_share = 0.55;

  static InstanceEvidenceParams fromConfig(const DetectionConfig& config);
};

// What one frame said about an instance.
enum class FrameVerdict : uint8_t {
  kNoEvidence = 0,  // too few evidence voxels (out of view, occluded, unobserved)
  kSupported,       // mostly support: the instance is there
  kContradicted,    // mostly seen-through or another class
  kMixed,           // neither: counts towards the log-odds only
};

// A run of frames with evidence: since the last supported frame (for REMOVED) or since the last
// contradicting frame (for RETURNED).
struct EvidenceEpisode {
  std::vector<uint64_t> observed_bits;  // one bit per footprint voxel observed in the episode
  // One bit per footprint voxel seen through or seen as another class in some frame of the
  // episode (a subset of observed_bits): where the evidence says the object is gone, so a
  // REMOVED can be placed on that part of an instance that also took in a neighbour.
  std::vector<uint64_t> contradicted_bits;
  // One bit per footprint voxel supported in some frame of the episode (version 3).
  std::vector<uint64_t> supported_bits;
  int32_t observed_voxels = 0;  // bits set
  int32_t frames = 0;           // frames with evidence in the episode
  int64_t first_utime = 0;      // first of those frames (0 = none yet)
  int64_t evidence_voxels = 0;  // support + contradiction voxels summed over the frames
  int64_t contradicted_voxels = 0;
  int64_t unlabelled_voxels = 0;  // surface without a usable label, summed (version 4)

  void reset(size_t footprint_size);
  void add(const std::vector<VoxelEvidence>& per_voxel, const FootprintEvidence& e, int64_t utime);
  bool contradictedAt(size_t i) const {
    return i / 64 < contradicted_bits.size() && (contradicted_bits[i / 64] >> (i % 64)) & 1u;
  }
  double contradictedFraction() const {
    return evidence_voxels ? static_cast<double>(contradicted_voxels) / evidence_voxels : 0.0;
  }
  // Contradicted voxels over everything the frames revealed, unlabelled surface included.
  double contradictedShareOfRevealed() const {
    const int64_t revealed = evidence_voxels + unlabelled_voxels;
    return revealed ? static_cast<double>(contradicted_voxels) / revealed : 0.0;
  }

  // Binary form for the daemon's snapshots (mapping/io/binary_stream.h); readFrom throws
  // std::runtime_error naming the field that is truncated or inconsistent with footprint_size.
  // `version`: of the enclosing evidence state (1 has no contradicted_bits: read as none).
  void writeTo(std::ostream& os) const;
  static EvidenceEpisode readFrom(std::istream& is, size_t footprint_size, uint32_t version);
};

class InstanceEvidenceState {
 public:
  InstanceEvidenceState() = default;
  // `footprint_size`: voxels in the instance's footprint subsample; `last_seen_utime`: when the
  // map last saw the instance (its registry entry).
  InstanceEvidenceState(size_t footprint_size, int64_t last_seen_utime);

  // A new footprint subsample (the instance grew while present): coverage restarts.
  void resetFootprint(size_t footprint_size);

  // A new pass begins: the log-odds of absence restarts from no less than the neutral prior (the
  // previous pass's support is about then; the episodes and coverage are kept).
  void startPass() { log_odds_ = std::max(log_odds_, 0.0); }

  // Folds one frame in. `per_voxel` is the kernel's per-voxel output for the footprint.
  FrameVerdict update(const FootprintEvidence& e, const std::vector<VoxelEvidence>& per_voxel,
                      int64_t utime, const InstanceEvidenceParams& params);

  double logOdds() const { return log_odds_; }
  double absentProbability() const;
  size_t footprintSize() const { return footprint_size_; }
  // Share of the footprint observed since the instance was last supported.
  double coverage() const;
  // Share of the footprint observed in the current run of supported frames.
  double supportCoverage() const;
  const EvidenceEpisode& absentEpisode() const { return absent_; }
  const EvidenceEpisode& presentEpisode() const { return present_; }
  int64_t lastSeenUtime() const { return last_seen_utime_; }
  int64_t framesWithEvidence() const { return frames_with_evidence_; }

  // REMOVED: confident of absence, enough of the footprint observed, over enough frames, and
  // contradiction a large enough share of what those frames revealed.
  bool removalDecided(const InstanceEvidenceParams& params) const;
  // The REMOVED was reported: the positions seen gone in the absent episode are where a return
  // must be seen (returnDecided).
  void markRemoved() { gone_bits_ = absent_.contradicted_bits; }
  // Starts out removed at `log_odds` of absence: a part split off an instance because it was
  // seen gone (VisibilityDetector::splitOff, which decides its return on its rays).
  void startRemoved(double log_odds) { log_odds_ = log_odds; }
  // RETURNED (for a removed instance): more likely present than absent again, after at least
  // min_evidence_frames supported frames in a row that observed min_coverage of the footprint
  // and supported min_coverage of the positions seen gone when it was removed.
  bool returnDecided(const InstanceEvidenceParams& params) const;

  // Everything above, so a restarted daemon goes on deciding where it stopped (binary, tagged
  // and versioned; readFrom throws std::runtime_error naming what is wrong).
  void writeTo(std::ostream& os) const;
  static InstanceEvidenceState readFrom(std::istream& is);

 private:
  size_t footprint_size_ = 0;
  double log_odds_ = 0;
  int64_t last_seen_utime_ = 0;
  int64_t frames_with_evidence_ = 0;
  EvidenceEpisode absent_;   // since the last supported frame
  EvidenceEpisode present_;  // supported frames since the last contradicting frame
  // Positions seen gone when the instance was last REMOVED (markRemoved; empty: unknown, as
  // in a state saved before version 3 or after a new footprint).
  std::vector<uint64_t> gone_bits_;
};

}  // namespace changemon
