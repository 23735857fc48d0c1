// Confirmation on consistent evidence (instance_registry.h): an instance with part of n_discard
// is confirmed when the segmenter found it in enough of the frames that showed it, not when it
// was found in few of them (a fragment whose pixels usually belong to its object's segment).
#include <gtest/gtest.h>

#include <sstream>

#include "mapping/instances/instance_registry.h"

namespace changemon {
namespace {

// The default rule (70 of 100 points, found in half the frames showing it) unless told.
RegistryParams params(double frames_share = RegistryParams().consistent_frames_share) {
  RegistryParams p;
  p.n_discard = 100;
  p.min_frames = 5;
  p.consistent_frames_share = frames_share;
  return p;
}

// An instance shown in `in_view` frames and found in the first `found` of them, 12 points
// each time (a small object at n_sample 5000).
uint32_t observe(InstanceRegistry* reg, int in_view, int found) {
  const uint16_t cls = reg->categoryId("cell phone", true);
  const uint32_t id = reg->createInstance(cls, 0, "t0");
  for (int f = 0; f < in_view; ++f) {
    reg->recordInView(id, f);
    if (f < found) reg->recordObservation(id, f, 12, 12.0, 1000 * f, "t0");
  }
  return id;
}

TEST(ConsistentConfirmation, FoundInMostFramesShowingItConfirmsWithHalfTheEvidence) {
  InstanceRegistry reg(0.02, params());
  const uint32_t id = observe(&reg, 8, 6);  // 72 points, 6 of 8 frames
  EXPECT_TRUE(reg.instance(id)->confirmed());
  EXPECT_EQ(reg.instance(id)->frames_in_view, 8);
  EXPECT_EQ(reg.instance(id)->frames_seen, 6);
}

TEST(ConsistentConfirmation, FoundInFewFramesShowingItStaysTentative) {
  InstanceRegistry reg(0.02, params());
  const uint16_t cls = reg.categoryId("cell phone", true);
  const uint32_t id = reg.createInstance(cls, 0, "t0");
  // Shown in 30 frames first (its pixels held by its object's segment), then found in 6.
  for (int f = 0; f < 30; ++f) reg.recordInView(id, f);
  for (int f = 30; f < 36; ++f) {
    reg.recordInView(id, f);
    reg.recordObservation(id, f, 12, 12.0, 1000 * f, "t0");
  }
  EXPECT_FALSE(reg.instance(id)->confirmed());  // 6 of 36 frames
  // The full evidence still confirms it.
  for (int f = 36; f < 40; ++f) reg.recordObservation(id, f, 12, 12.0, 1000 * f, "t0");
  EXPECT_TRUE(reg.instance(id)->confirmed());
}

TEST(ConsistentConfirmation, TooFewPointsOrFramesOrTheRuleOffStayTentative) {
  {
    InstanceRegistry reg(0.02, params());
    const uint16_t cls = reg.categoryId("cup", true);
    const uint32_t id = reg.createInstance(cls, 0, "t0");
    for (int f = 0; f < 6; ++f) reg.recordObservation(id, f, 11, 11.0, f, "t0");  // 66 < 70
    EXPECT_FALSE(reg.instance(id)->confirmed());
  }
  {
    InstanceRegistry reg(0.02, params());
    const uint32_t id = observe(&reg, 4, 4);  // 4 < min_frames
    EXPECT_FALSE(reg.instance(id)->confirmed());
  }
  {
    InstanceRegistry reg(0.02, params(0.0));
    const uint32_t id = observe(&reg, 8, 6);
    EXPECT_FALSE(reg.instance(id)->confirmed());
  }
}

// A new instance of the later pass shown and found in frames 0 .. frames-1, 10 points each.
uint32_t foundInEveryFrame(InstanceRegistry* reg, int frames) {
  const uint32_t id = reg->createInstance(reg->categoryId("cell phone", true), 0, "t1");
  for (int f = 0; f < frames; ++f) {
    reg->recordInView(id, f);
    reg->recordObservation(id, f, 10, 10.0, 1000 * f, "t1");
  }
  return id;
}

TEST(ConsistentConfirmation, TheFreshSpaceRuleAsksOnlyForConsistentInstancesWithItsShare) {
  // 10 points a frame: the fresh rule's 50 at min_frames (5), below the consistent rule's 70.
  for (int frames = 1; frames <= 6; ++frames) {
    InstanceRegistry reg(0.02, params());
    const uint32_t id = foundInEveryFrame(&reg, frames);
    EXPECT_EQ(reg.awaitsFreshSpace(id), frames >= 5) << frames;
    EXPECT_FALSE(reg.instance(id)->confirmed());
    if (frames < 6) continue;
    // Shown in 7 more frames and found in none: 6 of 13, a fragment's share.
    InstanceRegistry fragment(0.02, params());
    const uint32_t f = foundInEveryFrame(&fragment, 6);
    for (int k = 6; k < 13; ++k) fragment.recordInView(f, k);
    EXPECT_FALSE(fragment.awaitsFreshSpace(f));
    // Confirmed: nothing to ask.
    reg.setState(id, InstanceState::kPresent);
    EXPECT_FALSE(reg.awaitsFreshSpace(id));
  }
  // Fewer points than the share, or the rule off (its share 0, or the consistent rule off).
  for (double fresh : {0.7, 0.0}) {
    RegistryParams p = params();
    p.fresh_points_share = fresh;
    InstanceRegistry reg(0.02, p);
    EXPECT_FALSE(reg.awaitsFreshSpace(foundInEveryFrame(&reg, 6))) << fresh;
  }
  InstanceRegistry off(0.02, params(0.0));
  EXPECT_FALSE(off.awaitsFreshSpace(foundInEveryFrame(&off, 6)));
}

TEST(ConsistentConfirmation, InViewCountsEachFrameOnceAndAddsUpOnMerge) {
  InstanceRegistry reg(0.02, params());
  const uint16_t cls = reg.categoryId("book", true);
  const uint32_t a = reg.createInstance(cls, 0, "t0");
  const uint32_t b = reg.createInstance(cls, 0, "t0");
  reg.recordInView(a, 1);
  reg.recordInView(a, 1);
  reg.recordInView(a, 2);
  reg.recordInView(b, 3);
  EXPECT_EQ(reg.instance(a)->frames_in_view, 2);
  ASSERT_EQ(reg.merge(a, b, 10), a);
  EXPECT_EQ(reg.instance(a)->frames_in_view, 3);
}

TEST(ConsistentConfirmation, FramesInViewSurviveASaveAndLoad) {
  InstanceRegistry reg(0.02, params());
  const uint32_t id = observe(&reg, 9, 3);
  std::stringstream ss;
  reg.writeTo(ss);
  InstanceRegistry back = InstanceRegistry::readFrom(ss);
  back.setParams(params());
  ASSERT_NE(back.instance(id), nullptr);
  EXPECT_EQ(back.instance(id)->frames_in_view, 9);
  EXPECT_EQ(back.instance(id)->frames_seen, 3);
  // It goes on counting where it left off: found in 3 more frames of 3 more shown, 6 of 12
  // (72 points).
  for (int f = 9; f < 12; ++f) {
    back.recordInView(id, f);
    back.recordObservation(id, f, 12, 12.0, 1000 * f, "t0");
  }
  EXPECT_EQ(back.instance(id)->frames_in_view, 12);
  EXPECT_TRUE(back.instance(id)->confirmed());
}

TEST(ConsistentConfirmation, AVersion1RegistryLoadsWithTheRuleOff) {
  // A version-2 file turned into the version-1 layout (no frames_in_view and
  // last_view_frame_index after last_frame_index), as an older snapshot is.
  InstanceRegistry reg(0.02, params());
  const uint32_t id = observe(&reg, 8, 4);  // 48 points in 4 frames: tentative
  for (int f = 0; f < 12345; ++f) reg.recordInView(id, 100 + f);
  std::stringstream ss;
  reg.writeTo(ss);
  std::string bytes = ss.str();
  const int32_t in_view = 12345 + 8;
  const int64_t last_view = 100 + 12344;
  std::string pattern(reinterpret_cast<const char*>(&in_view), 4);
  pattern.append(reinterpret_cast<const char*>(&last_view), 8);
  const size_t at = bytes.find(pattern);
  ASSERT_NE(at, std::string::npos);
  bytes.erase(at, pattern.size());
  const uint32_t v1 = 1;
  bytes.replace(4, 4, reinterpret_cast<const char*>(&v1), 4);
  std::stringstream old_file(bytes);
  InstanceRegistry back = InstanceRegistry::readFrom(old_file);
  back.setParams(params());
  ASSERT_NE(back.instance(id), nullptr);
  EXPECT_EQ(back.instance(id)->frames_in_view, InstanceRegistry::kUnknownFramesInView);
  EXPECT_EQ(back.instance(id)->frames_seen, 4);
  // Found in 2 more frames, 72 points, 6 of 6 frames since: the rule stays off, it waits for
  // n_discard.
  for (int f = 20000; f < 20002; ++f) {
    back.recordInView(id, f);
    back.recordObservation(id, f, 12, 12.0, 1000 * f, "t0");
  }
  EXPECT_FALSE(back.instance(id)->confirmed());
  for (int f = 20002; f < 20005; ++f) back.recordObservation(id, f, 12, 12.0, 1000 * f, "t0");
  EXPECT_TRUE(back.instance(id)->confirmed());  // 108 points
}

TEST(ConsistentConfirmation, ByDefaultAnInstanceSeenInFiveFramesIsAFragmentAndStaysTentative) {
  // The default min_frames (6): a segment a split or bled mask starts is usually repeated for a
  // few frames at most, so five frames with all the points needed still do not confirm it.
  const RegistryParams defaults;
  EXPECT_EQ(defaults.min_frames, 6);
  InstanceRegistry reg(0.02, defaults);
  const uint16_t cls = reg.categoryId("book", true);
  const uint32_t id = reg.createInstance(cls, 0, "t0");
  for (int f = 0; f < 5; ++f) {
    reg.recordInView(id, f);
    reg.recordObservation(id, f, 40, 40.0, 1000 * f, "t0");  // 200 points, twice n_discard
  }
  EXPECT_FALSE(reg.instance(id)->confirmed());
  reg.recordInView(id, 5);
  reg.recordObservation(id, 5, 40, 40.0, 5000, "t0");
  EXPECT_TRUE(reg.instance(id)->confirmed());
}

}  // namespace
}  // namespace changemon
