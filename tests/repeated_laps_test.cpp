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

TEST_P(RepeatedLapsTest, NoInstanceFlipsAndNothingPresentIsRemoved) {
  ASSERT_FALSE(frames_->empty());
  MappingConfig mapping;
  if (GetParam()) {  // every pixel, as the daemon tests run it
    mapping.n_sample = 0;
    mapping.n_discard = 200;
  }
  ChangePipeline pipeline(mapping, DetectionConfig{});
  std::vector<RawFrame> pass2;
  std::vector<ChangeEvent> events;
  for (const RawFrame& f : *frames_) {
    if (f.session_id != frames_->front().session_id) {
      pass2.push_back(f);
      continue;
    }
    for (const ChangeEvent& e : pipeline.process(f).events) events.push_back(e);
  }
  ASSERT_GE(pass2.size(), 2u);
  const int64_t lap_us =
      pass2.back().utime - pass2.front().utime + (pass2[1].utime - pass2[0].utime);
  int removed_in_first_lap = 0;
  for (int lap = 0; lap < kLaps; ++lap) {
    for (RawFrame f : pass2) {
      f.utime += lap * lap_us;
      f.seq += lap * static_cast<int64_t>(pass2.size());
      const FrameOutcome out = pipeline.process(f);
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

INSTANTIATE_TEST_SUITE_P(SampledAndEveryPixel, RepeatedLapsTest, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& info) {
                           return info.param ? std::string("EveryPixel")
                                             : std::string("NSample5000");
                         });

}  // namespace
}  // namespace changemon
