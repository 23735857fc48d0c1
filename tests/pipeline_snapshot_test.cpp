// ChangePipeline snapshots carry the detector's evidence state: a pipeline restored from a
// snapshot taken mid-scan (through the StateStore file encoding) decides the rest of the scan
// exactly as the uninterrupted one; a snapshot without the "detection" section (written before
// it existed) still loads; a broken section is rejected by name.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "daemon/lcm/frame_message.h"
#include "daemon/lcm/lcm_log.h"
#include "detection/change_pipeline.h"
#include "detection/io/event_json.h"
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

  MappingConfig mapping_;
  DetectionConfig detection_;
};

// Restores from a snapshot taken after frame `cut` and checks that the rest of the scan is decided
// as in the uninterrupted run.
void PipelineSnapshotTest::expectRestoredDecidesAlike(const std::vector<size_t>& cuts) {
  ASSERT_EQ(frames_->size(), 180u);
  std::vector<std::string> reference;
  {
    ChangePipeline p(mapping_, detection_);
    run(p, 0, frames_->size(), &reference);
    finish(p, &reference);
  }
  ASSERT_GE(reference.size(), 5u) << "the scene must give events for this test to mean much";

  for (size_t cut : cuts) {
    std::vector<std::string> got;
    StateSnapshot saved;
    {
      ChangePipeline p(mapping_, detection_);
      run(p, 0, cut, &got);
      saved = roundTrip(p.snapshot(StateMeta{}));
    }
    ASSERT_TRUE(saved.sections.count("detection")) << "cut " << cut;
    ChangePipeline restored(mapping_, detection_, saved);
    // The restored pipeline snapshots the same state again (nothing was lost on the way).
    EXPECT_EQ(restored.snapshot(StateMeta{}).sections.at("detection"),
              saved.sections.at("detection"))
        << "cut " << cut;
    run(restored, cut, frames_->size(), &got);
    finish(restored, &got);
    EXPECT_EQ(got, reference) << "restored at frame " << cut;
  }
}

TEST_F(PipelineSnapshotTest, RestoredMidScanDecidesLikeTheUninterruptedRun) {
  // In the first pass, at the session change, and three times while the second pass decides
  // (after its first mapping.registration_full_frames = 20 frames, which are aligned one by one).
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

}  // namespace
}  // namespace changemon
