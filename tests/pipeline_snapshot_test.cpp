// ChangePipeline snapshots carry the detector's evidence state: a pipeline restored from a
// snapshot taken mid-scan (through the StateStore file encoding) decides the rest of the scan
// exactly as the uninterrupted one; a snapshot without the "detection" section (written before
// it existed) still loads; a broken section is rejected by name, and so is a visibility-detector
// state with a negative RETURNED count, and the k-NN detector decides alike after a restore, as
// do both detectors with two rigs on the bus.

#include <gtest/gtest.h>

#include <cstring>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "daemon/lcm/frame_message.h"
#include "daemon/lcm/lcm_log.h"
#include "detection/change_pipeline.h"
#include "detection/io/event_json.h"
#include "detection/visibility_detector.h"
#include "mapping/io/state_store.h"
#include "tests/support/lab_scene_pipeline.h"

namespace changemon {
namespace {

class PipelineSnapshotTest : public test::LabScenePipelineTest {
 protected:
  void SetUp() override {
    mapping_.n_discard = 200;  // confirms more instances: about a dozen removals decided here
  }

  void expectRestoredDecidesAlike(const std::vector<size_t>& cuts);
  void expectRestoredDecidesAlike(const std::vector<RawFrame>& frames,
                                  const std::vector<size_t>& cuts);

  MappingConfig mapping_;
  DetectionConfig detection_;
};

// Events of frames [begin, end) of `frames`.
void runFrames(ChangePipeline& p, const std::vector<RawFrame>& frames, size_t begin, size_t end,
               std::vector<std::string>* out) {
  for (size_t i = begin; i < end; ++i)
    for (const ChangeEvent& e : p.process(frames[i]).events) out->push_back(eventToJsonLine(e));
}

void PipelineSnapshotTest::expectRestoredDecidesAlike(const std::vector<size_t>& cuts) {
  ASSERT_EQ(frames_->size(), 180u);
  expectRestoredDecidesAlike(*frames_, cuts);
}

// Restores from a snapshot taken after frame `cut` and checks that the rest of the scan is decided
// as in the uninterrupted run.
void PipelineSnapshotTest::expectRestoredDecidesAlike(const std::vector<RawFrame>& frames,
                                                      const std::vector<size_t>& cuts) {
  std::vector<std::string> reference;
  {
    ChangePipeline p(mapping_, detection_);
    runFrames(p, frames, 0, frames.size(), &reference);
    finish(p, &reference);
  }
  ASSERT_GE(reference.size(), 5u) << "the scene must give events for this test to mean much";

  for (size_t cut : cuts) {
    std::vector<std::string> got;
    StateSnapshot saved;
    {
      ChangePipeline p(mapping_, detection_);
      runFrames(p, frames, 0, cut, &got);
      saved = roundTrip(p.snapshot(StateMeta{}));
    }
    ASSERT_TRUE(saved.sections.count("detection")) << "cut " << cut;
    ChangePipeline restored(mapping_, detection_, saved);
    // The restored pipeline snapshots the same state again (nothing was lost on the way).
    EXPECT_EQ(restored.snapshot(StateMeta{}).sections.at("detection"),
              saved.sections.at("detection"))
        << "cut " << cut;
    runFrames(restored, frames, cut, frames.size(), &got);
    finish(restored, &got);
    EXPECT_EQ(got, reference) << "restored at frame " << cut;
    if (got != reference) {  // where the runs part, for whoever has to find out why
      size_t i = 0;
      while (i < got.size() && i < reference.size() && got[i] == reference[i]) ++i;
      std::printf("cut %zu: %zu vs %zu events, first diff %zu\n got  %s\n want %s\n", cut,
                  got.size(), reference.size(), i,
                  i < got.size() ? got[i].substr(0, 330).c_str() : "-",
                  i < reference.size() ? reference[i].substr(0, 330).c_str() : "-");
    }
  }
}

TEST_F(PipelineSnapshotTest, RestoredMidScanDecidesLikeTheUninterruptedRun) {
  // In the first pass, at the session change, and three times while the second pass decides
  // (after its first mapping.registration_full_frames = 20 frames, while a solve every
  // registration_every_frames still refines its correction).
  expectRestoredDecidesAlike({45, 90, 115, 120, 150});
}

// Restored while the second pass is still being aligned (its frames 5 and 15): the snapshot
// carries the aligner's reference, not only its corrections, so the restart aligns to the same
// map the uninterrupted run did.
TEST_F(PipelineSnapshotTest, RestoredWhileTheSecondPassIsAlignedDecidesAlike) {
  expectRestoredDecidesAlike({95, 105});
}

TEST_F(PipelineSnapshotTest, WithoutTheEvidenceSectionTheRestartForgetsWhatItWasGathering) {
  // Evidence restarting empty (the old snapshots' behaviour) must make a difference somewhere in
  // the second pass, or the test above would prove nothing about the evidence state.
  std::vector<std::string> reference;
  {
    ChangePipeline p(mapping_, detection_);
    run(p, 0, frames_->size(), &reference);
  }
  int differing = 0;
  for (size_t cut = 95; cut < 180; cut += 5) {
    std::vector<std::string> got;
    StateSnapshot saved;
    {
      ChangePipeline p(mapping_, detection_);
      run(p, 0, cut, &got);
      saved = roundTrip(p.snapshot(StateMeta{}));
    }
    saved.sections.erase("detection");
    ChangePipeline restored(mapping_, detection_, saved);  // an old snapshot still loads
    run(restored, cut, frames_->size(), &got);
    if (got != reference) ++differing;
  }
  EXPECT_GT(differing, 0);
}

// A state with the map only (`changemon map --state`, or a snapshot from before the loop's
// state was saved), restored between the passes: the loop monitors the map's instances from the
// start, so the second pass finds every removal of an instance the map had, as the
// uninterrupted run does, and reports nothing that run did not.
TEST_F(PipelineSnapshotTest, AMapOnlyStateRestoredBetweenPassesFindsTheMapsRemovals) {
  const auto removedIds = [](const std::vector<ChangeEvent>& events) {
    std::set<int64_t> ids;
    for (const ChangeEvent& e : events)
      if (e.kind == ChangeKind::kRemoved) ids.insert(e.instance_id);
    return ids;
  };
  const auto runEvents = [](ChangePipeline& p, size_t begin, size_t end, bool last,
                            std::vector<ChangeEvent>* out) {
    for (size_t i = begin; i < end; ++i) {
      const auto ev = p.process((*frames_)[i]).events;
      out->insert(out->end(), ev.begin(), ev.end());
    }
    if (last) {
      const auto ev = p.finish();
      out->insert(out->end(), ev.begin(), ev.end());
    }
  };
  std::vector<ChangeEvent> reference;
  {
    ChangePipeline p(mapping_, detection_);
    runEvents(p, 0, frames_->size(), true, &reference);
  }
  StateSnapshot saved;
  std::set<int64_t> mapped;  // the map's instances at the cut
  {
    ChangePipeline p(mapping_, detection_);
    std::vector<ChangeEvent> first;
    runEvents(p, 0, 90, false, &first);
    for (const auto& info : p.map().registry().infos(true)) mapped.insert(info.id);
    saved = roundTrip(p.snapshot(StateMeta{}));
  }
  saved.sections.erase("detection");
  ChangePipeline restored(mapping_, detection_, saved);
  std::vector<ChangeEvent> second;
  runEvents(restored, 90, frames_->size(), true, &second);
  const std::set<int64_t> want = removedIds(reference), got = removedIds(second);
  std::set<int64_t> want_mapped;
  for (int64_t id : want)
    if (mapped.count(id)) want_mapped.insert(id);
  ASSERT_GE(want_mapped.size(), 10u);
  for (int64_t id : want_mapped) EXPECT_TRUE(got.count(id)) << "instance " << id << " missed";
  for (int64_t id : got)
    EXPECT_TRUE(want.count(id)) << "instance " << id << " not in the reference";
}

TEST_F(PipelineSnapshotTest, BrokenEvidenceSectionIsRejectedByName) {
  ChangePipeline p(mapping_, detection_);
  std::vector<std::string> ignored;
  run(p, 0, 100, &ignored);
  StateSnapshot saved = p.snapshot(StateMeta{});
  const std::string good = saved.sections.at("detection");
  for (size_t keep : {size_t{0}, size_t{3}, good.size() / 2, good.size() - 1}) {
    saved.sections["detection"] = good.substr(0, keep);
    try {
      ChangePipeline restored(mapping_, detection_, saved);
      ADD_FAILURE() << "a detection section cut to " << keep << " bytes was accepted";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("state section detection"), std::string::npos)
          << e.what();
    }
  }
  saved.sections["detection"] = "XXXX" + good.substr(4);
  EXPECT_THROW(ChangePipeline(mapping_, detection_, saved), std::runtime_error);
}

// The RETURNED count (state v2) doubles the evidence the next REMOVED needs, so a negative one
// would make an instance easier to remove than a fresh one: readStateFrom refuses it by name.
TEST(VisibilityDetectorStateTest, NegativeReturnedCountIsRejectedByName) {
  MonitoredInstance book;
  book.id = 7;
  book.category = "book";
  book.first_session = "t0";
  book.last_seen_utime = 1'000'000;
  for (int i = 0; i < 12; ++i)
    book.voxels.emplace_back(1.0f + 0.02f * (i % 4), 2.0f, 0.5f + 0.02f * (i / 4));
  book.bbox =
      Eigen::AlignedBox3d(Eigen::Vector3d(0.99, 1.99, 0.49), Eigen::Vector3d(1.07, 2.01, 0.55));
  DetectionConfig config;
  VisibilityDetector written(config);
  written.upsertInstance(book);
  std::ostringstream os;
  written.writeStateTo(os);
  const std::string good = os.str();

  // Where the field is, from the layout of VisibilityDetector::writeStateTo: each tracked
  // instance ends with  i32 returns | u8 added_pending | u8 added_recheck | i32 added_checks |
  // u8 added | ray memory (8-byte header, u64 count: empty here) | i64 last ray utime |
  // u8 part due | u8 split part | u8 watched | i64 x 4 watched evidence (shown, other object,
  // contradicted, seen through),  and the only tracked instance (the first) is also the last
  // thing in the state.
  const size_t watched_at = good.size() - (1 + 4 * 8);
  const size_t returns_at = watched_at - (4 + 1 + 1 + 4 + 1) - (8 + 8 + 8 + 1 + 1);
  auto withReturns = [&](int32_t returns) {
    std::string bytes = good;
    std::memcpy(&bytes[returns_at], &returns, sizeof returns);
    return bytes;
  };
  int32_t stored = -7;
  std::memcpy(&stored, &good[returns_at], sizeof stored);
  ASSERT_EQ(stored, 0) << "a fresh instance has returned no time";

  // A positive count at that offset is read and written back as it is: the offset is a field.
  {
    VisibilityDetector restored(config);
    std::istringstream is(withReturns(3));
    restored.readStateFrom(is);
    std::ostringstream again;
    restored.writeStateTo(again);
    EXPECT_EQ(again.str(), withReturns(3));
  }
  VisibilityDetector restored(config);
  {
    std::istringstream is(good);
    restored.readStateFrom(is);
  }
  std::istringstream bad(withReturns(-1));
  try {
    restored.readStateFrom(bad);
    ADD_FAILURE() << "a state with RETURNED count -1 was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("negative RETURNED count"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("tracked instance 7"), std::string::npos) << e.what();
  }
  // The watched evidence counts: a negative one, or more of a kind than the whole they are
  // part of, is refused by name too.
  auto withWatchedCount = [&](int index, int64_t n) {
    std::string bytes = good;
    std::memcpy(&bytes[watched_at + 1 + 8 * index], &n, sizeof n);
    return bytes;
  };
  for (const auto& [bytes, what] :
       {std::pair<std::string, std::string>{withWatchedCount(0, -1),
                                            "negative watched evidence count"},
        {withWatchedCount(1, 5), "watched evidence counts do not add up"},
        {withWatchedCount(3, 5), "watched evidence counts do not add up"}}) {
    std::istringstream is(bytes);
    try {
      restored.readStateFrom(is);
      ADD_FAILURE() << "a state with bad watched evidence was accepted: " << what;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("tracked instance 7"), std::string::npos) << e.what();
    }
  }
  // ... and the detector is left as it was.
  std::ostringstream after;
  restored.writeStateTo(after);
  EXPECT_EQ(after.str(), good);
}

// The k-NN detector restored mid-scan (every_frames 20, so that it decides during the second
// pass too) decides as the uninterrupted run: its section "knn" and the map carry all it uses.
TEST_F(PipelineSnapshotTest, KnnRestoredMidScanDecidesLikeTheUninterruptedRun) {
  detection_.detector = "knn";
  detection_.knn_every_frames = 20;
  // In the first pass while it is the alignment reference, late in it, at the session change,
  // while the second pass is aligned, between and right after the k-NN decisions.
  expectRestoredDecidesAlike({5, 15, 70, 90, 95, 105, 115, 130, 150, 175});
}

// Two rigs re-scanning the room at once (as scripts/two_rigs.py makes them): the scene's rig
// and "rig-2", which walks every pass backwards, its frames between the first rig's. Every part
// of the state that is per rig (the aligner's sessions, the view history's keyframe decisions,
// the map's and the detectors' passes) survives a restart: restored in either first pass, at
// the session changes of both rigs and while both second passes are aligned, the pipeline
// decides the rest as the uninterrupted run, for both detectors.
std::vector<RawFrame> twoRigs(const std::vector<RawFrame>& frames) {
  std::vector<RawFrame> out;
  for (size_t begin = 0; begin < frames.size();) {
    size_t end = begin;
    while (end < frames.size() && frames[end].session_id == frames[begin].session_id) ++end;
    for (size_t i = begin; i < end; ++i) {
      out.push_back(frames[i]);
      RawFrame other = frames[begin + end - 1 - i];
      other.rig_id = "rig-2";
      other.utime = frames[i].utime;
      other.seq = frames[i].seq;
      out.push_back(std::move(other));
    }
    begin = end;
  }
  return out;
}

TEST_F(PipelineSnapshotTest, TwoRigsRestoredMidScanDecideLikeTheUninterruptedRun) {
  const std::vector<RawFrame> frames = twoRigs(*frames_);
  ASSERT_EQ(frames.size(), 360u);
  // The second rig's passes both decide something.
  std::vector<std::string> events;
  {
    ChangePipeline p(mapping_, detection_);
    runFrames(p, frames, 0, frames.size(), &events);
    finish(p, &events);
  }
  std::set<std::string> rigs;
  for (const std::string& e : events)
    for (const char* rig : {"\"rig_id\":\"rig-2\"", "\"rig_id\":\"sim\""})
      if (e.find(rig) != std::string::npos) rigs.insert(rig);
  EXPECT_EQ(rigs.size(), 2u) << "both rigs' frames decide";
  // The first passes, between the two rigs' session changes (frames 180 and 181), while both
  // second passes are aligned (their first 20 frames: up to frame 221), and after.
  expectRestoredDecidesAlike(frames, {30, 181, 205, 300});
  detection_.detector = "knn";
  detection_.knn_every_frames = 20;
  expectRestoredDecidesAlike(frames, {181, 250});
}

}  // namespace
}  // namespace changemon
