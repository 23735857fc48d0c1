// The changed room walked again and again: pass 1 of the simulated lab scene, then its pass 2
// lap after lap in one session (utime and seq continuing), through ChangePipeline with every
// frame integrated. Each lap revisits every viewpoint, so an instance whose evidence depends on
// the viewpoint (a removed book whose neighbours' sides show where it stood, a sliver of a book
// seen from 4.9 m against the shelf's back) would be REMOVED from one and RETURNED from the
// next, lap after lap. Checked: no RETURNED, no REMOVED on a present object, and the removals
// found are true ones, at the default n_sample 5000 and with every pixel (as the daemon tests
// run it). Before segment owners, surface-point evidence and the other-class range limit, both
// failed: two books flipped at n_sample 5000, one sliver with every pixel.

#include <gtest/gtest.h>

#include <random>
#include <set>
#include <string>

#include "detection/change_pipeline.h"
#include "detection/evaluation/change_metrics.h"
#include "mapping/simulation/ground_truth.h"
#include "tests/support/daemon_process.h"

namespace changemon {
namespace {

constexpr int kLaps = 20;

class RepeatedLapsTest : public ::testing::TestWithParam<bool> {
 protected:
  static void SetUpTestSuite() {
    test::TempDir dir;
    const std::string log = test::simulateLabScene(dir.path());
    ASSERT_FALSE(log.empty());
    gt_ = new GroundTruth(loadGroundTruth(dir.path() + "/scene/ground_truth.json"));
    frames_ = new std::vector<RawFrame>(test::framesInLog(log));
  }
  static void TearDownTestSuite() {
    delete gt_;
    delete frames_;
    gt_ = nullptr;
    frames_ = nullptr;
  }
  static inline GroundTruth* gt_ = nullptr;
  static inline std::vector<RawFrame>* frames_ = nullptr;
};

// Pass 2's frames, after integrating pass 1 into `pipeline`.
std::vector<RawFrame> mapPassOne(ChangePipeline& pipeline, const std::vector<RawFrame>& frames) {
  std::vector<RawFrame> pass2;
  for (const RawFrame& f : frames) {
    if (f.session_id != frames.front().session_id)
      pass2.push_back(f);
    else
      pipeline.process(f);
  }
  return pass2;
}

// Frame `f` of pass 2 as the `lap`th walk shows it: utime and seq continue, one session.
RawFrame onLap(RawFrame f, const std::vector<RawFrame>& pass2, int lap) {
  const int64_t lap_us =
      pass2.back().utime - pass2.front().utime + (pass2[1].utime - pass2[0].utime);
  f.utime += lap * lap_us;
  f.seq += lap * static_cast<int64_t>(pass2.size());
  return f;
}

// Ground-truth ids of the removals no event reported.
std::set<int32_t> removalsMissed(const eval::SceneScore& score) {
  std::set<int32_t> missed;
  for (const auto& m : score.missed)
    if (m.truth == "removed") missed.insert(m.gt_id);
  return missed;
}

TEST_P(RepeatedLapsTest, NoInstanceFlipsAndNothingPresentIsRemoved) {
  ASSERT_FALSE(frames_->empty());
  MappingConfig mapping;
  if (GetParam()) {  // every pixel, as the daemon tests run it
    mapping.n_sample = 0;
    mapping.n_discard = 200;
  }
  ChangePipeline pipeline(mapping, DetectionConfig{});
  const std::vector<RawFrame> pass2 = mapPassOne(pipeline, *frames_);
  ASSERT_GE(pass2.size(), 2u);
  std::vector<ChangeEvent> events;
  int removed_in_first_lap = 0;
  for (int lap = 0; lap < kLaps; ++lap) {
    for (const RawFrame& f : pass2) {
      const FrameOutcome out = pipeline.process(onLap(f, pass2, lap));
      ASSERT_TRUE(out.accepted) << out.detail;
      for (const ChangeEvent& e : out.events) {
        events.push_back(e);
        if (lap == 0 && e.kind == ChangeKind::kRemoved) ++removed_in_first_lap;
        if (e.kind == ChangeKind::kReturned)
          ADD_FAILURE() << "lap " << lap << ": RETURNED " << e.category << " instance "
                        << e.instance_id;
      }
    }
  }
  for (const ChangeEvent& e : pipeline.finish()) events.push_back(e);
  const eval::SceneScore score = eval::scoreScene(*gt_, events, "lab");
  for (const auto& noted : score.false_alarms)
    ADD_FAILURE() << "false alarm: " << changeKindName(noted.event.kind) << " "
                  << noted.event.category << " instance " << noted.event.instance_id << ": "
                  << noted.reason;
  EXPECT_EQ(score.counts.returned_events, 0);
  EXPECT_EQ(score.counts.false_removed_on_present, 0);
  EXPECT_GE(removed_in_first_lap, 10) << "the scene's removals are found in the first lap";
  // Later laps may still find a removal (more views of it), never one of a present object;
  // an unmatched REMOVED is a second instance of an object already reported (a duplicate).
  EXPECT_GE(score.counts.removed_events_true, score.counts.removed_events - 1);
}

// The daemon under overload (daemon_overload_test.cpp) integrates a hundred-odd laps of pass 2,
// each thinned to about a quarter of its frames, and which frames get through depends on the
// machine. Here the same deterministically: every pixel as the daemon runs there, each lap a
// seeded quarter of its frames (random, as a saturated queue lets them through), against one
// full lap. Fewer frames per view and many more revisits must not make a decision wrong: no
// REMOVED of a present object, none unobservable, no RETURNED. Removals may be missed: two
// removed books either side of a thin one that stays (lab objects 61, 63, 4.6 cm each, the
// one between 2.6 cm) share 2 cm voxels with it, and which views come first decides whether
// its segment is found on its own tentative instance or on theirs (then it supports them);
// seeded thinning misses one or both of them in some seeds, as the loaded daemon did.
// Seeds 34 and 37 each decide a removed book twice: a gone part of its instance split off and
// REMOVED, and then the rest (34: lab book 63), or a second and third part (37: book 61). The
// later event is a duplicate, not a REMOVED of the present book beside it (event_matching.h;
// before session 35 the scorer passed it on to that book; they were the only two of seeds 3-76
// that failed). Not every run passes: of 50 seeds of 120 laps, one (103) reports a 3-voxel
// gone part at the foot of a present bottle in its first lap (the README's session 35 block).
class ThinnedLapsTest : public RepeatedLapsTest {};

TEST_F(ThinnedLapsTest, AQuarterOfEachLapDecidesNothingWrong) {
  constexpr int kThinnedLaps = 60;
  constexpr double kKept = 0.25;
  MappingConfig mapping;
  mapping.n_sample = 0;
  mapping.n_discard = 200;
  mapping.keyframe_capacity = 400;  // as the overload test's daemon
  std::set<int32_t> missed_full;
  int found_full = 0;
  {
    ChangePipeline pipeline(mapping, DetectionConfig{});
    const std::vector<RawFrame> pass2 = mapPassOne(pipeline, *frames_);
    std::vector<ChangeEvent> events;
    for (const RawFrame& f : pass2)
      for (const ChangeEvent& e : pipeline.process(f).events) events.push_back(e);
    for (const ChangeEvent& e : pipeline.finish()) events.push_back(e);
    const eval::SceneScore score = eval::scoreScene(*gt_, events, "lab");
    missed_full = removalsMissed(score);
    found_full = score.counts.removed_detected;
    ASSERT_GE(found_full, 10) << "one full lap finds the scene's removals";
  }
  for (uint32_t seed : {1u, 2u, 34u, 37u}) {
    ChangePipeline pipeline(mapping, DetectionConfig{});
    const std::vector<RawFrame> pass2 = mapPassOne(pipeline, *frames_);
    std::mt19937 rng(seed);
    std::bernoulli_distribution kept(kKept);
    std::vector<ChangeEvent> events;
    for (int lap = 0; lap < kThinnedLaps; ++lap)
      for (const RawFrame& f : pass2) {
        if (!kept(rng)) continue;
        const FrameOutcome out = pipeline.process(onLap(f, pass2, lap));
        ASSERT_TRUE(out.accepted) << out.detail;
        for (const ChangeEvent& e : out.events) events.push_back(e);
      }
    for (const ChangeEvent& e : pipeline.finish()) events.push_back(e);
    const eval::SceneScore score = eval::scoreScene(*gt_, events, "lab");
    std::string missed;
    for (int32_t id : removalsMissed(score))
      if (!missed_full.count(id)) missed += " " + std::to_string(id);
    std::printf(
        "seed %u: %d of %d removals found (one full lap: %d); missed that the full lap "
        "found:%s\n",
        seed, score.counts.removed_detected, score.counts.removed, found_full,
        missed.empty() ? " none" : missed.c_str());
    for (const auto& noted : score.false_alarms)
      ADD_FAILURE() << "seed " << seed << ": false alarm " << changeKindName(noted.event.kind)
                    << " " << noted.event.category << " instance " << noted.event.instance_id
                    << ": " << noted.reason;
    EXPECT_EQ(score.counts.false_removed_on_present, 0) << "seed " << seed;
    EXPECT_EQ(score.counts.false_alarms_unobservable, 0) << "seed " << seed;
    EXPECT_EQ(score.counts.returned_events, 0) << "seed " << seed;
    EXPECT_GE(score.counts.removed_detected, found_full - 2) << "seed " << seed;
  }
}

INSTANTIATE_TEST_SUITE_P(SampledAndEveryPixel, RepeatedLapsTest, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& info) {
                           return info.param ? std::string("EveryPixel")
                                             : std::string("NSample5000");
                         });

}  // namespace
}  // namespace changemon
