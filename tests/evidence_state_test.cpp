// The per-instance evidence state's record of where its absent episode was contradicted (state
// version 2), where a removed instance must be seen again to return (version 3) and how much
// unlabelled surface its frames saw (version 4, for the REMOVED decision), and that older
// states still load.
#include "detection/decision/instance_evidence_state.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

#include "detection/detection_config.h"
#include "mapping/io/binary_stream.h"

namespace changemon {
namespace {

constexpr char kTag[4] = {'C', 'M', 'E', 'S'};

// One episode in the layout of EvidenceEpisode::writeTo; `version` 1 has no contradicted bits,
// versions before 4 no unlabelled voxels.
void putEpisode(std::ostream& os, uint32_t version, uint64_t observed, uint64_t contradicted,
                int32_t observed_voxels, int32_t frames, int64_t unlabelled = 0) {
  binio::putVector(os, std::vector<uint64_t>{observed});
  if (version >= 2) binio::putVector(os, std::vector<uint64_t>{contradicted});
  if (version >= 3) binio::putVector(os, std::vector<uint64_t>{0});  // supported bits
  binio::put<int32_t>(os, observed_voxels);
  binio::put<int32_t>(os, frames);
  binio::put<int64_t>(os, frames ? 5000 : 0);  // first utime
  binio::put<int64_t>(os, 6);                  // evidence voxels
  binio::put<int64_t>(os, frames ? 4 : 0);     // contradicted voxels
  if (version >= 4) binio::put<int64_t>(os, unlabelled);
}

// A state of a 10-voxel footprint whose absent episode observed voxels 0-2 in two frames.
std::string stateBytes(uint32_t version, uint64_t absent_contradicted,
                       int64_t absent_unlabelled = 0) {
  std::ostringstream os;
  binio::putHeader(os, kTag, version);
  binio::put<uint64_t>(os, 10);   // footprint size
  binio::put<double>(os, 1.5);    // log-odds
  binio::put<int64_t>(os, 4000);  // last seen
  binio::put<int64_t>(os, 7);     // frames with evidence
  putEpisode(os, version, 0b111, absent_contradicted, 3, 2, absent_unlabelled);
  putEpisode(os, version, 0, 0, 0, 0);
  if (version >= 3) binio::putVector(os, std::vector<uint64_t>{});  // gone bits: none
  return os.str();
}

InstanceEvidenceState read(const std::string& bytes) {
  std::istringstream is(bytes);
  return InstanceEvidenceState::readFrom(is);
}

TEST(EvidenceState, RecordsWhereTheAbsentEpisodeWasContradicted) {
  InstanceEvidenceParams params;
  InstanceEvidenceState s(6, 0);
  using V = VoxelEvidence;
  // Voxels 0-3 seen through or another class, 4 supported, 5 occluded: a contradicted frame.
  const std::vector<V> per_voxel = {V::kSeenThrough, V::kSeenThrough, V::kOtherClass,
                                    V::kSeenThrough, V::kSupport,     V::kOccluded};
  FootprintEvidence e;
  e.seen_through = 3;
  e.other_class = 1;
  e.support = 1;
  e.occluded = 1;
  EXPECT_EQ(s.update(e, per_voxel, 1000, params), FrameVerdict::kContradicted);
  const std::vector<bool> expected = {true, true, true, true, false, false};
  for (size_t i = 0; i < expected.size(); ++i)
    EXPECT_EQ(s.absentEpisode().contradictedAt(i), expected[i]) << i;

  // Kept by a round trip through the binary form.
  std::ostringstream os;
  s.writeTo(os);
  const InstanceEvidenceState back = read(os.str());
  for (size_t i = 0; i < expected.size(); ++i)
    EXPECT_EQ(back.absentEpisode().contradictedAt(i), expected[i]) << i;

  // A supported frame ends the episode: nothing is contradicted any more.
  FootprintEvidence all;
  all.support = 6;
  EXPECT_EQ(s.update(all, std::vector<V>(6, V::kSupport), 2000, params), FrameVerdict::kSupported);
  for (size_t i = 0; i < expected.size(); ++i) EXPECT_FALSE(s.absentEpisode().contradictedAt(i));
}

TEST(EvidenceState, AVersionOneStateLoadsWithNoContradictedVoxels) {
  const InstanceEvidenceState s = read(stateBytes(1, 0));
  EXPECT_EQ(s.footprintSize(), 10u);
  EXPECT_DOUBLE_EQ(s.logOdds(), 1.5);
  EXPECT_EQ(s.absentEpisode().observed_voxels, 3);
  EXPECT_EQ(s.absentEpisode().frames, 2);
  for (size_t i = 0; i < 10; ++i) EXPECT_FALSE(s.absentEpisode().contradictedAt(i)) << i;
  // Written back as version 4, which reads the same.
  std::ostringstream os;
  s.writeTo(os);
  EXPECT_EQ(os.str(), stateBytes(4, 0));
  EXPECT_EQ(read(stateBytes(2, 0)).absentEpisode().observed_voxels, 3);
}

TEST(EvidenceState, ContradictedVoxelsTheEpisodeNeverObservedAreRejected) {
  EXPECT_TRUE(read(stateBytes(2, 0b101)).absentEpisode().contradictedAt(2));
  try {
    read(stateBytes(2, 0b1001));  // voxel 3 was not observed
    ADD_FAILURE() << "a contradicted voxel outside the observed ones was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("contradicted voxels not observed"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(read(stateBytes(5, 0)), std::runtime_error);  // a version from the future
}

// Expects reading `bytes` to fail with a message containing `what`.
void expectRejected(const std::string& bytes, const std::string& what) {
  try {
    read(bytes);
    ADD_FAILURE() << "accepted; expected: " << what;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

TEST(EvidenceState, SupportedVoxelsTheEpisodeNeverObservedAndWrongGoneBitsAreRejected) {
  // Version 3: the absent episode's supported bits name voxel 3, which it never observed.
  std::string bytes = stateBytes(3, 0);
  std::ostringstream supported;
  binio::putVector(supported, std::vector<uint64_t>{0b1000});
  std::ostringstream none;
  binio::putVector(none, std::vector<uint64_t>{0});
  const size_t at = bytes.find(none.str(), bytes.find(none.str()) + 1);  // after contradicted
  ASSERT_NE(at, std::string::npos);
  expectRejected(bytes.substr(0, at) + supported.str() + bytes.substr(at + none.str().size()),
                 "supported voxels not observed");
  // Gone bits of two words for a 10-voxel footprint.
  std::ostringstream gone;
  binio::putVector(gone, std::vector<uint64_t>{1, 1});
  std::ostringstream empty;
  binio::putVector(empty, std::vector<uint64_t>{});
  ASSERT_EQ(bytes.substr(bytes.size() - empty.str().size()), empty.str());
  expectRejected(bytes.substr(0, bytes.size() - empty.str().size()) + gone.str(),
                 "gone bit words for a footprint of 10");
}

TEST(EvidenceState, AVersionThreeStateLoadsWithNoUnlabelledSurfaceAndANegativeCountIsRejected) {
  EXPECT_EQ(read(stateBytes(3, 0)).absentEpisode().unlabelled_voxels, 0);
  const InstanceEvidenceState s = read(stateBytes(4, 0, 7));
  EXPECT_EQ(s.absentEpisode().unlabelled_voxels, 7);
  // 4 contradicted of 6 evidence voxels and 7 unlabelled ones.
  EXPECT_DOUBLE_EQ(s.absentEpisode().contradictedShareOfRevealed(), 4.0 / 13.0);
  expectRejected(stateBytes(4, 0, -1), "inconsistent counts");
}

// A 50-voxel instance whose frames each see `seen_through` voxels through and the rest of it as
// a surface without a usable label, `frames` times.
InstanceEvidenceState seenThroughBesideUnlabelled(int seen_through, int frames,
                                                  const InstanceEvidenceParams& params) {
  using V = VoxelEvidence;
  InstanceEvidenceState s(50, 0);
  std::vector<V> per_voxel(50, V::kUnlabelledSurface);
  std::fill(per_voxel.begin(), per_voxel.begin() + seen_through, V::kSeenThrough);
  FootprintEvidence e;
  e.seen_through = seen_through;
  e.unlabelled_surface = 50 - seen_through;
  for (int f = 0; f < frames; ++f) s.update(e, per_voxel, 1000 * (f + 1), params);
  return s;
}

TEST(EvidenceState, ARemovalNeedsContradictionOverEnoughOfWhatTheFramesRevealed) {
  // A present book the segmenter keeps missing: its surface is there, unlabelled, and 10 of its
  // 50 positions (an edge) are seen through in each of 20 frames. The log-odds reach the
  // confidence and all of it was observed, yet a fifth of what was seen says it is gone.
  InstanceEvidenceParams params;
  ASSERT_DOUBLE_EQ(params.removed_min_contradicted_share, 0.55);
  const InstanceEvidenceState missed = seenThroughBesideUnlabelled(10, 20, params);
  ASSERT_GE(missed.absentProbability(), params.removed_confidence);
  ASSERT_DOUBLE_EQ(missed.coverage(), 1.0);
  EXPECT_DOUBLE_EQ(missed.absentEpisode().contradictedShareOfRevealed(), 0.2);
  EXPECT_FALSE(missed.removalDecided(params));
  InstanceEvidenceParams off = params;
  off.removed_min_contradicted_share = 0;
  EXPECT_TRUE(missed.removalDecided(off)) << "the share is what keeps it";
  // The setting comes from the configuration (detection.removed_min_contradicted_share).
  DetectionConfig config;
  EXPECT_DOUBLE_EQ(InstanceEvidenceParams::fromConfig(config).removed_min_contradicted_share,
                   params.removed_min_contradicted_share);
  config.removed_min_contradicted_share = 0.2;
  EXPECT_TRUE(missed.removalDecided(InstanceEvidenceParams::fromConfig(config)));
  // 30 of the 50 seen through, frame after frame: removed.
  const InstanceEvidenceState gone = seenThroughBesideUnlabelled(30, 20, params);
  EXPECT_DOUBLE_EQ(gone.absentEpisode().contradictedShareOfRevealed(), 0.6);
  EXPECT_TRUE(gone.removalDecided(params));
  // The count survives a round trip, so a restarted daemon decides the same.
  std::ostringstream os;
  missed.writeTo(os);
  EXPECT_FALSE(read(os.str()).removalDecided(params));
  EXPECT_TRUE(read(os.str()).removalDecided(off));
}

TEST(EvidenceState, AReturnNeedsSupportOverAsMuchOfTheFootprintAsARemoval) {
  // A 40-voxel instance seen gone, then supported only at voxels 0-11 (a neighbour's strip it
  // took in, seen from views that show nothing else): no return until min_coverage is seen.
  InstanceEvidenceParams params;
  constexpr int kVoxels = 40, kStrip = 12;
  InstanceEvidenceState s(kVoxels, 0);
  using V = VoxelEvidence;
  FootprintEvidence gone;
  gone.seen_through = kVoxels;
  const std::vector<V> all_gone(kVoxels, V::kSeenThrough);
  for (int i = 0; i < 5; ++i) s.update(gone, all_gone, 1000 + i, params);
  ASSERT_TRUE(s.removalDecided(params));
  std::vector<V> strip(kVoxels, V::kUnobserved);
  for (int i = 0; i < kStrip; ++i) strip[i] = V::kSupport;
  FootprintEvidence strip_seen;
  strip_seen.support = kStrip;
  for (int i = 0; i < 12; ++i)
    EXPECT_EQ(s.update(strip_seen, strip, 2000 + i, params), FrameVerdict::kSupported);
  EXPECT_LT(s.logOdds(), 0);
  EXPECT_DOUBLE_EQ(s.supportCoverage(), 0.3);
  EXPECT_FALSE(s.returnDecided(params));
  // Then a view of the whole footprint, supported: it is back.
  FootprintEvidence whole;
  whole.support = kVoxels;
  s.update(whole, std::vector<V>(kVoxels, V::kSupport), 3000, params);
  EXPECT_DOUBLE_EQ(s.supportCoverage(), 1.0);
  EXPECT_TRUE(s.returnDecided(params));
}

TEST(EvidenceState, AReturnIsSeenWhereTheObjectWasSeenGone) {
  // A 40-voxel instance: voxels 0-19 a neighbour's strip it took in, 20-39 the book, which is
  // seen gone. Then views that support the strip alone cover half the footprint, as much as a
  // removal needs, but the book is not back until its own positions are seen.
  InstanceEvidenceParams params;
  constexpr int kVoxels = 40, kStrip = 20;
  using V = VoxelEvidence;
  InstanceEvidenceState s(kVoxels, 0);
  std::vector<V> book_gone(kVoxels, V::kUnobserved);
  for (int i = kStrip; i < kVoxels; ++i) book_gone[i] = V::kSeenThrough;
  FootprintEvidence gone;
  gone.seen_through = kVoxels - kStrip;
  for (int i = 0; i < 5; ++i) s.update(gone, book_gone, 1000 + i, params);
  ASSERT_TRUE(s.removalDecided(params));
  s.markRemoved();
  // Saved and restored with the daemon's snapshot in between.
  std::ostringstream os;
  s.writeTo(os);
  InstanceEvidenceState back = read(os.str());
  std::vector<V> strip(kVoxels, V::kUnobserved);
  for (int i = 0; i < kStrip; ++i) strip[i] = V::kSupport;
  FootprintEvidence strip_seen;
  strip_seen.support = kStrip;
  for (InstanceEvidenceState* t : {&s, &back}) {
    for (int i = 0; i < 12; ++i) t->update(strip_seen, strip, 2000 + i, params);
    EXPECT_LT(t->logOdds(), 0);
    EXPECT_DOUBLE_EQ(t->supportCoverage(), 0.5);
    EXPECT_FALSE(t->returnDecided(params));
    FootprintEvidence whole;
    whole.support = kVoxels;
    t->update(whole, std::vector<V>(kVoxels, V::kSupport), 3000, params);
    EXPECT_TRUE(t->returnDecided(params));
  }
}

}  // namespace
}  // namespace changemon
