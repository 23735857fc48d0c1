// Confirmation at the end of a pass (instance_registry.h, confirmApartAtPassEnd): a tentative
// instance the pass showed in a few frames, found consistently and lying apart from the
// confirmed instances of its class, is confirmed when the pass ends, and so is a large one seen
// in fewer frames with many points; a fragment inside its object's box, an instance of another
// pass, or one with too few frames or points is not.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "mapping/integration/labelled_map.h"
#include "mapping/io/map_state.h"
#include "tests/support/box_frames.h"

namespace changemon {
namespace {

// min_frames 6 and 100 points: the regular rules need more than the instances below have.
RegistryParams params() {
  RegistryParams p;
  p.n_discard = 100;
  p.min_frames = 6;
  return p;
}

// Voxels x0..x0+n-1 of a row at y, z (keys around the origin).
std::vector<octomap::OcTreeKey> row(int x0, int n, int y = 0, int z = 0) {
  std::vector<octomap::OcTreeKey> keys;
  for (int i = 0; i < n; ++i)
    keys.emplace_back(uint16_t(32768 + x0 + i), uint16_t(32768 + y), uint16_t(32768 + z));
  return keys;
}

// An instance of `category` with these voxels, shown and found in `frames` frames of
// `session` with `points` points each.
uint32_t seen(InstanceRegistry* reg, const std::string& category,
              const std::vector<octomap::OcTreeKey>& keys, int frames, double points,
              const std::string& session = "t0", int shown = -1) {
  const uint32_t id = reg->createInstance(reg->categoryId(category, true), 0, session);
  for (const auto& k : keys) reg->assignVoxel(k, id);
  for (int f = 0; f < (shown < 0 ? frames : shown); ++f) reg->recordInView(id, f);
  for (int f = 0; f < frames; ++f)
    reg->recordObservation(id, f, int64_t(points), points, 1000 * f, session);
  return id;
}

// Two rows of voxels.
std::vector<octomap::OcTreeKey> rows(std::vector<octomap::OcTreeKey> a,
                                     const std::vector<octomap::OcTreeKey>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// A confirmed book on every map below: its box holds keys x 0..9, y 0..2, z 0.
uint32_t confirmedBook(InstanceRegistry* reg) {
  const uint32_t id = seen(reg, "book", rows(row(0, 10, 0), row(0, 10, 2)), 8, 20.0);
  EXPECT_TRUE(reg->instance(id)->confirmed());
  return id;
}

// With the route (or a part of it) off in `off`, an instance of `category` seen in `frames`
// frames of `points` each, alone on the map, stays tentative at its pass end.
void expectTentativeWithRuleOff(const RegistryParams& off, const std::string& category, int frames,
                                double points) {
  InstanceRegistry none(0.02, off);
  const uint32_t id = seen(&none, category, row(0, 10, 2), frames, points);
  EXPECT_TRUE(none.confirmApartAtPassEnd("t0").empty());
  EXPECT_FALSE(none.instance(id)->confirmed());
}

TEST(ApartConfirmation, APassEndConfirmsABriefInstanceLyingApartAndOnlyOnce) {
  InstanceRegistry reg(0.02, params());
  confirmedBook(&reg);
  // Beside the book, not in its box: 4 frames of 10 points, 40 of the 100.
  const uint32_t apart = seen(&reg, "book", row(0, 10, 4), 4, 10.0);
  EXPECT_FALSE(reg.instance(apart)->confirmed());
  EXPECT_DOUBLE_EQ(reg.largestShareInConfirmedBox(apart), 0.0);
  EXPECT_EQ(reg.confirmApartAtPassEnd("t1"), std::vector<uint32_t>{});  // another pass's end
  EXPECT_FALSE(reg.instance(apart)->confirmed());
  EXPECT_EQ(reg.confirmApartAtPassEnd("t0"), std::vector<uint32_t>{apart});
  EXPECT_TRUE(reg.instance(apart)->confirmed());
  EXPECT_EQ(reg.confirmApartAtPassEnd("t0"), std::vector<uint32_t>{});
}

TEST(ApartConfirmation, AFragmentInsideItsObjectsBoxStaysTentative) {
  // 10 voxels between the book's two rows, k of them inside its box, the rest beyond its end.
  for (int k : {7, 8, 10}) {
    InstanceRegistry reg(0.02, params());
    confirmedBook(&reg);
    const uint32_t piece = seen(&reg, "book", row(10 - k, 10, 1), 4, 10.0);
    EXPECT_DOUBLE_EQ(reg.largestShareInConfirmedBox(piece), k / 10.0) << k;
    const bool apart = k <= 7;  // apart_max_inside 0.7
    EXPECT_EQ(reg.confirmApartAtPassEnd("t0").size(), apart ? 1u : 0u) << k;
    EXPECT_EQ(reg.instance(piece)->confirmed(), apart) << k;
  }
}

TEST(ApartConfirmation, ItsObjectIsOneInstanceNotTheBooksAroundItTogether) {
  InstanceRegistry reg(0.02, params());
  // Two confirmed books whose boxes hold 4 of its 10 voxels each: 0.4 in either, 0.8 in both.
  seen(&reg, "book", rows(row(0, 4, 0), row(0, 4, 2)), 8, 20.0);
  seen(&reg, "book", rows(row(6, 4, 0), row(6, 4, 2)), 8, 20.0);
  const uint32_t book = seen(&reg, "book", row(0, 10, 1), 4, 10.0);
  EXPECT_DOUBLE_EQ(reg.largestShareInConfirmedBox(book), 0.4);
  EXPECT_EQ(reg.confirmApartAtPassEnd("t0"), std::vector<uint32_t>{book});
}

TEST(ApartConfirmation, OnlyConfirmedInstancesOfItsClassCountAsItsObject) {
  InstanceRegistry reg(0.02, params());
  // The boxes of a tentative book (3 frames: not asked about itself) and of a confirmed cup
  // hold this book's voxels (y 0, z 1); neither is its object.
  const uint32_t tentative = seen(&reg, "book", rows(row(0, 10, 0, 0), row(0, 10, 0, 2)), 3, 20.0);
  const uint32_t cup = seen(&reg, "cup", rows(row(0, 10, -1, 0), row(0, 10, 1, 2)), 8, 20.0);
  ASSERT_TRUE(reg.instance(cup)->confirmed());
  const uint32_t book = seen(&reg, "book", row(0, 10, 0, 1), 4, 10.0);
  EXPECT_DOUBLE_EQ(reg.largestShareInConfirmedBox(book), 0.0);
  EXPECT_EQ(reg.confirmApartAtPassEnd("t0"), std::vector<uint32_t>{book});
  EXPECT_FALSE(reg.instance(tentative)->confirmed());
  // Confirmed, the other book is its object.
  InstanceRegistry same(0.02, params());
  seen(&same, "book", rows(row(0, 10, 0, 0), row(0, 10, 0, 2)), 8, 20.0);
  const uint32_t inside = seen(&same, "book", row(0, 10, 0, 1), 4, 10.0);
  EXPECT_DOUBLE_EQ(same.largestShareInConfirmedBox(inside), 1.0);
  EXPECT_TRUE(same.confirmApartAtPassEnd("t0").empty());
}

TEST(ApartConfirmation, TooFewFramesOrPointsOrFoundInFewFramesStayTentative) {
  InstanceRegistry reg(0.02, params());
  confirmedBook(&reg);
  const uint32_t three_frames = seen(&reg, "book", row(0, 10, 4), 3, 20.0);           // 60 points
  const uint32_t few_points = seen(&reg, "book", row(0, 10, 6), 4, 9.5);              // 38 of 40
  const uint32_t rarely_found = seen(&reg, "book", row(0, 10, 8), 4, 10.0, "t0", 9);  // 4 of 9
  const uint32_t enough = seen(&reg, "book", row(0, 10, 10), 4, 10.0, "t0", 8);       // 4 of 8
  EXPECT_EQ(reg.confirmApartAtPassEnd("t0"), std::vector<uint32_t>{enough});
  for (uint32_t id : {three_frames, few_points, rarely_found})
    EXPECT_FALSE(reg.instance(id)->confirmed()) << id;
  // The rule off: nothing is confirmed.
  RegistryParams off = params();
  off.apart_points_share = 0;
  expectTentativeWithRuleOff(off, "book", 4, 10.0);
}

TEST(ApartConfirmation, AStrayVoxelDoesNotStretchItsInstancesBox) {
  // The confirmed book (x 0..9, y 0..2) with one more voxel at x 20, y 2: 11 keys from the rest,
  // its exact box spans x 0..20, over a book at x 12..19 that the pass showed briefly.
  for (int stray_voxels : {4, 0}) {
    RegistryParams p = params();
    p.apart_stray_voxels = stray_voxels;
    InstanceRegistry reg(0.02, p);
    const uint32_t book = confirmedBook(&reg);
    reg.assignVoxel(row(20, 1, 2)[0], book);
    const uint32_t brief = seen(&reg, "book", row(12, 8, 1), 4, 10.0);
    EXPECT_DOUBLE_EQ(reg.largestShareInConfirmedBox(brief), stray_voxels ? 0.0 : 1.0);
    EXPECT_FALSE(reg.instance(brief)->confirmed());
    EXPECT_EQ(reg.confirmApartAtPassEnd("t0").size(), stray_voxels ? 1u : 0u) << stray_voxels;
  }
  // A voxel 4 keys from the rest (x 13) is no stray: the box reaches x 13 and holds 2 of the
  // brief book's 8 voxels (x 12, 13).
  InstanceRegistry reg(0.02, params());
  const uint32_t book = confirmedBook(&reg);
  reg.assignVoxel(row(13, 1, 2)[0], book);
  const uint32_t brief = seen(&reg, "book", row(12, 8, 1), 4, 10.0);
  EXPECT_DOUBLE_EQ(reg.largestShareInConfirmedBox(brief), 0.25);
}

TEST(ApartConfirmation, ALargeInstanceNeedsFewerFramesButManyPoints) {
  InstanceRegistry reg(0.02, params());
  confirmedBook(&reg);
  // Chairs apart from the book: 3 frames of 200 points (600, 6 times n_discard) confirm; 3 of
  // 160 (480, under the 500 asked) and 2 of 300 (under the 3 frames asked) do not.
  const uint32_t large = seen(&reg, "chair", row(0, 10, 4), 3, 200.0);
  const uint32_t fewer_points = seen(&reg, "chair", row(0, 10, 6), 3, 160.0);
  const uint32_t two_frames = seen(&reg, "chair", row(0, 10, 8), 2, 300.0);
  // Found in 3 of the 7 frames showing it: not consistently.
  const uint32_t rarely_found = seen(&reg, "chair", row(0, 10, 10), 3, 200.0, "t0", 7);
  // A large fragment inside the book's box stays tentative too.
  const uint32_t inside = seen(&reg, "book", row(0, 10, 1), 3, 200.0);
  EXPECT_EQ(reg.confirmApartAtPassEnd("t0"), std::vector<uint32_t>{large});
  for (uint32_t id : {fewer_points, two_frames, rarely_found, inside})
    EXPECT_FALSE(reg.instance(id)->confirmed()) << id;
  // This part off: the large instance waits for the regular rules.
  RegistryParams off = params();
  off.apart_large_points_share = 0;
  expectTentativeWithRuleOff(off, "chair", 3, 200.0);
}

// A cup on the table, shown in the first 4 frames of pass t0 at every pixel.
MappingConfig briefConfig() {
  MappingConfig c = test::everyPixelConfig();
  c.min_frames = 6;  // 4 frames: the regular rules wait
  c.n_discard = 100;
  return c;
}
const test::Box kCup{Eigen::Vector3d(0.0, -0.05, 0.7), Eigen::Vector3d(0.1, 0.05, 0.82), "cup"};

uint32_t cupOf(const LabelledMap& map) {
  for (const auto& [id, r] : map.registry().records())
    if (map.registry().category(r.class_id).name == "cup") return id;
  return 0;
}

// A map that integrated the cup's 4 frames of t0.
std::unique_ptr<LabelledMap> briefCupMap() {
  auto map = std::make_unique<LabelledMap>(briefConfig());
  for (int i = 0; i < 4; ++i)
    map->integrate(test::renderBoxes({test::tableBox(), kCup}, test::frontView(i), i, 100000 * i,
                                     "t0", 128, 96, 106.0, 100 * i + 1));
  return map;
}

TEST(ApartConfirmation, TheFirstFrameOfTheNextPassEndsThePassAlsoAfterARestart) {
  for (bool restart : {false, true}) {
    auto map = briefCupMap();
    const uint32_t cup = cupOf(*map);
    ASSERT_NE(cup, 0u);
    ASSERT_FALSE(map->registry().instance(cup)->confirmed());
    if (restart) {
      StateMeta meta;
      map = restoreLabelledMap(briefConfig(), labelledMapSnapshot(*map, meta));
    }
    // Another frame of t0 does not end it (restarted, the next frame is the next pass's: the
    // map knows which pass it was in from its instances); the next pass's first frame does,
    // before its own evidence (the camera looks away from the table).
    if (!restart) {
      const IntegrationResult same = map->integrate(test::renderBoxes(
          {test::tableBox(), kCup}, test::frontView(4), 4, 400000, "t0", 128, 96, 106.0, 401));
      EXPECT_EQ(same.confirmed_at_pass_end, 0u);
      EXPECT_FALSE(map->registry().instance(cup)->confirmed());
      // Nor does a frame of another rig in its own session: each rig has its pass.
      DecodedFrame other = test::renderBoxes({test::tableBox()}, test::frontView(5), 1, 450000,
                                             "s9", 128, 96, 106.0, 451);
      other.rig_id = "second-rig";
      EXPECT_EQ(map->integrate(other).confirmed_at_pass_end, 0u);
      EXPECT_FALSE(map->registry().instance(cup)->confirmed());
    }
    const IntegrationResult next = map->integrate(test::renderBoxes(
        {test::tableBox()},
        test::lookAt(Eigen::Vector3d(-0.8, 0.0, 1.0), Eigen::Vector3d(-0.8, -1.0, 0.7)), 5,
        3600000000, "t1", 128, 96, 106.0, 501));
    EXPECT_EQ(next.confirmed_at_pass_end, 1u) << restart;
    EXPECT_TRUE(map->registry().instance(cup)->confirmed()) << restart;
    EXPECT_TRUE(map->finishPass().empty());  // t1 showed nothing brief
  }
}

TEST(ApartConfirmation, ARestoredMapsPassEndsWhereItWasSaved) {
  auto map = briefCupMap();
  const uint32_t cup = cupOf(*map);
  ASSERT_NE(cup, 0u);
  StateMeta meta;
  map = restoreLabelledMap(briefConfig(), labelledMapSnapshot(*map, meta));
  ASSERT_FALSE(map->registry().instance(cup)->confirmed());
  // No frame since the restart: finishing the pass finishes t0, and the loop can take the cup.
  EXPECT_EQ(map->finishPass(), std::vector<uint32_t>{cup});
  EXPECT_TRUE(map->registry().instance(cup)->confirmed());
  EXPECT_EQ(map->takeConfirmedAtPassEnd(), std::vector<uint32_t>{cup});
  EXPECT_TRUE(map->takeConfirmedAtPassEnd().empty());
  // A new map has no pass to finish.
  LabelledMap fresh(briefConfig());
  EXPECT_TRUE(fresh.finishPass().empty());
}

}  // namespace
}  // namespace changemon
