// The fresh-space rule (instance_registry.h, mapping/core/fresh_space.h): a consistently found
// instance with fresh_points_share of n_discard is confirmed when keyframes of earlier sessions
// saw its place empty of its class, and stays tentative where they saw it occupied, did not look,
// or when the rule is off.
#include <gtest/gtest.h>

#include <algorithm>

#include "mapping/core/fresh_space.h"
#include "mapping/integration/labelled_map.h"
#include "tests/support/box_frames.h"

namespace changemon {
namespace {

using test::Box;
using test::everyPixelConfig;
using test::frontView;
using test::lookAt;
using test::renderBoxes;
using test::tableBox;

// A cup put on the table between the passes.
const Box kCup{Eigen::Vector3d(0.0, -0.05, 0.7), Eigen::Vector3d(0.1, 0.05, 0.82), "cup"};

enum class EarlierPass { kTableBare, kCupUnlabelled, kLookedAway, kNone };

MappingConfig bandConfig(double n_discard, double fresh_share) {
  MappingConfig c = everyPixelConfig();
  c.min_frames = 6;
  c.n_discard = int(n_discard);
  c.confirm_fresh_points_share = fresh_share;
  return c;
}

// The map after an earlier pass (t0, 10 frames) and 8 frames of the later pass (t1) that sees
// the cup; returns the cup's instance (0 if none).
uint32_t cupAfterTwoPasses(LabelledMap* map, EarlierPass earlier) {
  Box unlabelled = kCup;
  unlabelled.labelled = false;
  int64_t t = 0;
  for (int i = 0; i < 10 && earlier != EarlierPass::kNone; ++i, t += 100000) {
    std::vector<Box> boxes = {tableBox()};
    if (earlier == EarlierPass::kCupUnlabelled) boxes.push_back(unlabelled);
    // Looking away: along the table's edge, the cup's place 90 degrees to the left.
    const Eigen::Isometry3d pose =
        earlier == EarlierPass::kLookedAway
            ? lookAt(Eigen::Vector3d(-0.8, 0.0, 1.0), Eigen::Vector3d(-0.8, -1.0, 0.7))
            : frontView(i);
    map->integrate(renderBoxes(boxes, pose, i, t, "t0", 128, 96, 106.0, 100 * i + 1));
  }
  for (int i = 0; i < 8; ++i, t += 100000)
    map->integrate(renderBoxes({tableBox(), kCup}, frontView(i + 20), 20 + i, t, "t1", 128, 96,
                               106.0, 100 * i + 7));
  for (const auto& [id, r] : map->registry().records())
    if (map->registry().category(r.class_id).name == "cup") return id;
  return 0;
}

// The cup's points after its 8 frames, measured with confirmation out of reach.
double cupPoints() {
  LabelledMap map(bandConfig(1e8, 0.0));
  const uint32_t id = cupAfterTwoPasses(&map, EarlierPass::kTableBare);
  return id ? map.registry().instance(id)->equivalent_points : 0.0;
}

TEST(FreshSpaceConfirmation, ACupWhereTheEarlierPassSawTheBareTableIsConfirmed) {
  const double points = cupPoints();
  ASSERT_GT(points, 50.0);
  // n_discard such that the cup has 0.6 of it: below the consistent rule's 0.7, above 0.5.
  const double n_discard = points / 0.6;
  LabelledMap map(bandConfig(n_discard, 0.5));
  const uint32_t id = cupAfterTwoPasses(&map, EarlierPass::kTableBare);
  ASSERT_NE(id, 0u);
  EXPECT_TRUE(map.registry().instance(id)->confirmed());
  EXPECT_EQ(map.registry().instance(id)->first_session, "t1");
  // The same map with the rule off: the cup waits for more points.
  LabelledMap off(bandConfig(n_discard, 0.0));
  const uint32_t off_id = cupAfterTwoPasses(&off, EarlierPass::kTableBare);
  ASSERT_NE(off_id, 0u);
  EXPECT_FALSE(off.registry().instance(off_id)->confirmed());
  // And with the rule on but fewer points than its share.
  LabelledMap few(bandConfig(points / 0.4, 0.5));
  const uint32_t few_id = cupAfterTwoPasses(&few, EarlierPass::kTableBare);
  ASSERT_NE(few_id, 0u);
  EXPECT_FALSE(few.registry().instance(few_id)->confirmed());
}

TEST(FreshSpaceConfirmation, APlaceTheEarlierPassSawOccupiedOrNeverSawIsNoEvidence) {
  const double n_discard = cupPoints() / 0.6;
  for (EarlierPass earlier :
       {EarlierPass::kCupUnlabelled, EarlierPass::kLookedAway, EarlierPass::kNone}) {
    LabelledMap map(bandConfig(n_discard, 0.5));
    const uint32_t id = cupAfterTwoPasses(&map, earlier);
    ASSERT_NE(id, 0u) << int(earlier);
    EXPECT_FALSE(map.registry().instance(id)->confirmed()) << int(earlier);
  }
}

TEST(FreshSpaceConfirmation, OnlyOtherSessionsBeforeTheTimeCount) {
  // The history of the bare table (t0) and then of the cup on it (t1).
  LabelledMap map(bandConfig(1e8, 0.0));
  const uint32_t id = cupAfterTwoPasses(&map, EarlierPass::kTableBare);
  ASSERT_NE(id, 0u);
  const InstanceRecord& r = *map.registry().instance(id);
  std::vector<Eigen::Vector3d> centres;
  for (const auto& k : r.footprint) centres.push_back(map.registry().voxelCenter(k));
  const ViewHistory& views = map.viewHistory();
  const FreshSpaceAnswer fresh =
      earlierSessionsSawEmpty(views, centres, "cup", r.last_seen_utime + 1, "t1");
  EXPECT_TRUE(fresh.fresh);
  // An even stride over the footprint: at most 64 voxels, at least half of that many.
  ASSERT_GT(centres.size(), 64u);
  EXPECT_LE(fresh.asked, 64);
  EXPECT_GE(fresh.asked, 32);
  EXPECT_EQ(fresh.observed, fresh.asked);
  EXPECT_GE(fresh.empty, 3);
  // Only t1's views (the cup itself) are no evidence of an empty place ...
  EXPECT_FALSE(earlierSessionsSawEmpty(views, centres, "cup", r.last_seen_utime + 1, "t0").fresh);
  // ... and neither are the views before the earlier pass began.
  const FreshSpaceAnswer before = earlierSessionsSawEmpty(views, centres, "cup", 0, "t1");
  EXPECT_FALSE(before.fresh);
  EXPECT_EQ(before.observed, 0);
}

}  // namespace
}  // namespace changemon
