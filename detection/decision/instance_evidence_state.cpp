#include "detection/decision/instance_evidence_state.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "mapping/io/binary_stream.h"

namespace changemon {
namespace {
constexpr char kEvidenceTag[4] = {'C', 'M', 'E', 'S'};
// Version 2 adds each episode's contradicted_bits; version 3 its supported_bits and the
// positions seen gone at the last REMOVED; version 4 its unlabelled_voxels.
constexpr uint32_t kEvidenceVersion = 4;

int32_t popcount(const std::vector<uint64_t>& bits) {
  int32_t n = 0;
  for (uint64_t w : bits) n += __builtin_popcountll(w);
  return n;
}
}  // namespace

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
  p.removed_min_contradicted_share = config.removed_min_contradicted_share;
  return p;
}

void EvidenceEpisode::reset(size_t footprint_size) {
  observed_bits.assign((footprint_size + 63) / 64, 0);
  contradicted_bits.assign(observed_bits.size(), 0);
  supported_bits.assign(observed_bits.size(), 0);
  observed_voxels = 0;
  frames = 0;
  first_utime = 0;
  evidence_voxels = 0;
  contradicted_voxels = 0;
  unlabelled_voxels = 0;
}

void EvidenceEpisode::add(const std::vector<VoxelEvidence>& per_voxel, const FootprintEvidence& e,
                          int64_t utime) {
  for (size_t i = 0; i < per_voxel.size() && i / 64 < observed_bits.size(); ++i) {
    VoxelEvidence v = per_voxel[i];
    if (v == VoxelEvidence::kUnobserved || v == VoxelEvidence::kOccluded ||
        v == VoxelEvidence::kOtherObject)
      continue;
    uint64_t bit = uint64_t{1} << (i % 64);
    if (!(observed_bits[i / 64] & bit)) {
      observed_bits[i / 64] |= bit;
      ++observed_voxels;
    }
    if ((v == VoxelEvidence::kSeenThrough || v == VoxelEvidence::kOtherClass) &&
        i / 64 < contradicted_bits.size())
      contradicted_bits[i / 64] |= bit;
    if (v == VoxelEvidence::kSupport && i / 64 < supported_bits.size())
      supported_bits[i / 64] |= bit;
  }
  if (frames == 0) first_utime = utime;
  ++frames;
  evidence_voxels += e.support + e.contradicted();
  contradicted_voxels += e.contradicted();
  unlabelled_voxels += e.unlabelled_surface;
}

InstanceEvidenceState::InstanceEvidenceState(size_t footprint_size, int64_t last_seen_utime)
    : last_seen_utime_(last_seen_utime) {
  resetFootprint(footprint_size);
}

void InstanceEvidenceState::resetFootprint(size_t footprint_size) {
  footprint_size_ = footprint_size;
  absent_.reset(footprint_size);
  present_.reset(footprint_size);
  gone_bits_.clear();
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
  // Shares of everything the frame revealed at the footprint: a surface at a voxel without the
  // instance's label (a segmenter miss) is no support, but it is something there, so it dilutes
  // the frame's seen-through and other-class share. A present cup the segmenter misses shows
  // its surface at most positions and is seen through only at the few positions of its opening
  // and rim; without this, those few would count as a fully contradicting frame.
  const double denom = evidence + e.unlabelled_surface;
  const double delta = weight * (params.logodds_seen_through * e.seen_through / denom +
                                 params.logodds_other_class * e.other_class / denom -
                                 params.logodds_support * e.support / denom);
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
         absent_.frames >= params.min_evidence_frames &&
         absent_.contradictedShareOfRevealed() >= params.removed_min_contradicted_share;
}

// A return is decided on as much of the footprint as a removal: a removed book's instance that
// also took in a strip of a neighbour that stays sees that strip supported from views that show
// only it, frame after frame over many revisits; that is no proof the book is back.
// And it is decided where the object was seen gone: support only at positions that were never
// seen gone (the neighbour's strip) says nothing about the book that stood beside it.
bool InstanceEvidenceState::returnDecided(const InstanceEvidenceParams& params) const {
  if (!(log_odds_ < 0 && present_.frames >= params.min_evidence_frames &&
        supportCoverage() >= params.min_coverage))
    return false;
  const int32_t gone = popcount(gone_bits_);
  if (gone == 0 || present_.supported_bits.size() != gone_bits_.size()) return true;
  int32_t back = 0;
  for (size_t w = 0; w < gone_bits_.size(); ++w)
    back += __builtin_popcountll(gone_bits_[w] & present_.supported_bits[w]);
  return back >= params.min_coverage * gone;
}

}  // namespace changemon

namespace changemon {

void EvidenceEpisode::writeTo(std::ostream& os) const {
  binio::putVector(os, observed_bits);
  binio::putVector(os, contradicted_bits);
  binio::putVector(os, supported_bits);
  binio::put(os, observed_voxels);
  binio::put(os, frames);
  binio::put(os, first_utime);
  binio::put(os, evidence_voxels);
  binio::put(os, contradicted_voxels);
  binio::put(os, unlabelled_voxels);
}

EvidenceEpisode EvidenceEpisode::readFrom(std::istream& is, size_t footprint_size,
                                          uint32_t version) {
  EvidenceEpisode e;
  e.observed_bits = binio::getVector<uint64_t>(is, "evidence episode bits", 1u << 24);
  if (e.observed_bits.size() != (footprint_size + 63) / 64)
    throw std::runtime_error("evidence episode: " + std::to_string(e.observed_bits.size()) +
                             " bit words for a footprint of " + std::to_string(footprint_size));
  // Per-voxel bits that mark a subset of the observed ones (version >= since; older: none).
  const auto subsetOfObserved = [&](uint32_t since, const std::string& what) {
    if (version < since) return std::vector<uint64_t>(e.observed_bits.size(), 0);
    auto bits =
        binio::getVector<uint64_t>(is, ("evidence episode " + what + " bits").c_str(), 1u << 24);
    if (bits.size() != e.observed_bits.size())
      throw std::runtime_error("evidence episode: " + std::to_string(bits.size()) + " " + what +
                               " bit words for a footprint of " + std::to_string(footprint_size));
    for (size_t w = 0; w < bits.size(); ++w)
      if (bits[w] & ~e.observed_bits[w])
        throw std::runtime_error("evidence episode: " + what + " voxels not observed");
    return bits;
  };
  // Before version 2 the contradicted positions are unknown: the event box is the whole.
  e.contradicted_bits = subsetOfObserved(2, "contradicted");
  e.supported_bits = subsetOfObserved(3, "supported");
  e.observed_voxels = binio::get<int32_t>(is, "evidence episode observed voxels");
  e.frames = binio::get<int32_t>(is, "evidence episode frames");
  e.first_utime = binio::get<int64_t>(is, "evidence episode first utime");
  e.evidence_voxels = binio::get<int64_t>(is, "evidence episode evidence voxels");
  e.contradicted_voxels = binio::get<int64_t>(is, "evidence episode contradicted voxels");
  // Before version 4 the unlabelled surface is unknown: none (the share is then of the support
  // and contradiction alone, as a REMOVED was decided before).
  if (version >= 4)
    e.unlabelled_voxels = binio::get<int64_t>(is, "evidence episode unlabelled voxels");
  if (popcount(e.observed_bits) != e.observed_voxels || e.frames < 0 || e.contradicted_voxels < 0 ||
      e.contradicted_voxels > e.evidence_voxels || e.unlabelled_voxels < 0)
    throw std::runtime_error("evidence episode: inconsistent counts");
  return e;
}

void InstanceEvidenceState::writeTo(std::ostream& os) const {
  binio::putHeader(os, kEvidenceTag, kEvidenceVersion);
  binio::put<uint64_t>(os, footprint_size_);
  binio::put(os, log_odds_);
  binio::put(os, last_seen_utime_);
  binio::put(os, frames_with_evidence_);
  absent_.writeTo(os);
  present_.writeTo(os);
  binio::putVector(os, gone_bits_);
}

InstanceEvidenceState InstanceEvidenceState::readFrom(std::istream& is) {
  const uint32_t version =
      binio::getHeader(is, kEvidenceTag, kEvidenceVersion, "instance evidence state");
  InstanceEvidenceState s;
  const uint64_t n = binio::get<uint64_t>(is, "evidence footprint size");
  if (n > (1u << 24)) throw std::runtime_error("evidence: implausible footprint size");
  s.footprint_size_ = static_cast<size_t>(n);
  s.log_odds_ = binio::get<double>(is, "evidence log-odds");
  if (!std::isfinite(s.log_odds_)) throw std::runtime_error("evidence: log-odds not finite");
  s.last_seen_utime_ = binio::get<int64_t>(is, "evidence last seen utime");
  s.frames_with_evidence_ = binio::get<int64_t>(is, "evidence frame count");
  s.absent_ = EvidenceEpisode::readFrom(is, s.footprint_size_, version);
  s.present_ = EvidenceEpisode::readFrom(is, s.footprint_size_, version);
  if (version >= 3) {
    s.gone_bits_ = binio::getVector<uint64_t>(is, "evidence gone bits", 1u << 24);
    if (!s.gone_bits_.empty() && s.gone_bits_.size() != (s.footprint_size_ + 63) / 64)
      throw std::runtime_error("evidence: " + std::to_string(s.gone_bits_.size()) +
                               " gone bit words for a footprint of " +
                               std::to_string(s.footprint_size_));
  }
  return s;
}

}  // namespace changemon
