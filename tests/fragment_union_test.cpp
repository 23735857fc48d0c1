// Step 6 of the association (segment_association.cpp): a tentative instance beside a known one
// of its class, never seen apart from it, whose segment holds a fair share of the known one's
// view, is a fragment of it and joins it.
#include <gtest/gtest.h>

#include "mapping/integration/labelled_map.h"
#include "tests/support/box_frames.h"
#include "tests/support/registry_queries.h"

namespace changemon {
namespace {

using test::Box;
using test::lookAt;
using test::oneSegmentFor;
using test::renderBoxes;
using test::rootsOfCategory;
using test::tableBox;

// A flat book lying on the table, 30 cm wide and three voxels high, seen edge-on from 0.4 m at
// its own height: its front face is a wall of 16 x 3 voxels, and no top face shows. The bottom
// row and the two rows above it are separate boxes so that a frame can label them apart.
const Box kBottomRow{Eigen::Vector3d(0.005, -0.149, 0.701), Eigen::Vector3d(0.1, 0.149, 0.72),
                     "book"};
const Box kUpperRows{Eigen::Vector3d(0.005, -0.149, 0.72), Eigen::Vector3d(0.1, 0.149, 0.759),
                     "book"};

Eigen::Isometry3d edgeOnView(int i) {
  return lookAt(Eigen::Vector3d(-0.4, 0.005 * i, 0.73), Eigen::Vector3d(0, 0.005 * i, 0.73));
}

DecodedFrame frameOf(const std::vector<Box>& boxes, int i) {
  return renderBoxes(boxes, edgeOnView(i), i, 1000 * i, "t0", 128, 96, 106.0, 100 * i + 1);
}

// Instances confirm at their third frame (and no point count), so the fragment a frame starts
// is still tentative when step 6 looks at it.
MappingConfig config() {
  MappingConfig c = test::everyPixelConfig();
  c.min_frames = 3;
  return c;
}

// The book instance other than `known` (the map must hold exactly two).
uint32_t otherBook(const LabelledMap& map, uint32_t known) {
  const auto books = rootsOfCategory(map.registry(), "book");
  EXPECT_EQ(books.size(), 2u);
  return books.size() == 2 && books[0] == known ? books.at(1) : books.at(0);
}

// Three frames showing only the bottom row (the rest on unlabelled pixels): one confirmed
// instance holding that row. Returns its id.
uint32_t knowBottomRow(LabelledMap* map) {
  Box upper_missed = kUpperRows;
  upper_missed.labelled = false;
  for (int i = 0; i < 3; ++i) map->integrate(frameOf({tableBox(), kBottomRow, upper_missed}, i));
  const auto books = rootsOfCategory(map->registry(), "book");
  EXPECT_EQ(books.size(), 1u);
  EXPECT_TRUE(map->registry().instance(books.at(0))->confirmed());
  return books.at(0);
}

// Then a frame whose book mask misses the bottom row left of y = `edge` and takes in the two
// rows above: by voxels it lies mostly off the known instance, and the rendered match asks for
// more of the instance's view than the part of the bottom row it holds, so the mask starts a
// new instance on the two upper rows. Half of its voxels lie on top of the bottom row.
IntegrationResult seeUpperRowsWithBottomFrom(LabelledMap* map, double edge, int i) {
  Box bottom_left = kBottomRow, bottom_right = kBottomRow;
  bottom_left.max.y() = edge;
  bottom_left.labelled = false;
  bottom_right.min.y() = edge;
  return map->integrate(
      oneSegmentFor(frameOf({tableBox(), bottom_left, bottom_right, kUpperRows}, i), "book"));
}

// The book instances of a fresh map with config `c` after knowBottomRow and then
// seeUpperRowsWithBottomFrom(edge); *merges gets that frame's unions.
size_t booksAfterFragmentFrame(const MappingConfig& c, double edge, int* merges) {
  LabelledMap map(c);
  knowBottomRow(&map);
  const IntegrationResult r = seeUpperRowsWithBottomFrom(&map, edge, 3);
  EXPECT_EQ(r.new_instances, 1);
  *merges = r.merges;
  return rootsOfCategory(map.registry(), "book").size();
}

TEST(FragmentUnion, AFragmentBesideAKnownObjectNeverSeenApartFromItJoinsIt) {
  LabelledMap map(config());
  const uint32_t known = knowBottomRow(&map);
  const size_t known_voxels = map.registry().instance(known)->footprint.size();
  // The mask holds 9 of the bottom row's 16 columns: over half of the instance's view.
  const IntegrationResult r = seeUpperRowsWithBottomFrom(&map, -0.03, 3);
  EXPECT_EQ(r.new_instances, 1);
  EXPECT_EQ(r.merges, 1);
  const auto books = rootsOfCategory(map.registry(), "book");
  ASSERT_EQ(books.size(), 1u);
  EXPECT_EQ(books[0], known);  // the older id stays
  ASSERT_EQ(map.registry().unionFind().history().size(), 1u);
  EXPECT_EQ(map.registry().unionFind().history()[0].absorbed, known + 1);
  // It now holds the upper rows too: about three times the bottom row.
  EXPECT_GE(map.registry().instance(known)->footprint.size(), 2 * known_voxels);

  // Off: the fragment stays an instance of its own.
  MappingConfig off = config();
  off.association_fragment_touch_share = 0;
  int merges = -1;
  EXPECT_EQ(booksAfterFragmentFrame(off, -0.03, &merges), 2u);
  EXPECT_EQ(merges, 0);
}

TEST(FragmentUnion, TooFewOfItsVoxelsBesideTheKnownOneKeepItApart) {
  // Half of the fragment's voxels (the lower of its two rows) lie beside the bottom row.
  MappingConfig c = config();
  c.association_fragment_touch_share = 0.6;
  int merges = -1;
  EXPECT_EQ(booksAfterFragmentFrame(c, -0.03, &merges), 2u);
  EXPECT_EQ(merges, 0);
}

TEST(FragmentUnion, AMaskHoldingLittleOfTheKnownOnesViewKeepsItApart) {
  // The mask holds 4 of the bottom row's 16 columns; the rest of the row shows on unlabelled
  // pixels, as a known object the segmenter missed beside a new one would.
  int merges = -1;
  EXPECT_EQ(booksAfterFragmentFrame(config(), 0.07, &merges), 2u);
  EXPECT_EQ(merges, 0);
}

TEST(FragmentUnion, InstancesOnceSeenAsSeparateSegmentsStayApart) {
  LabelledMap map(config());
  const uint32_t known = knowBottomRow(&map);
  // A frame with the upper rows as a mask of their own beside the bottom row's: a second
  // instance, cannot-linked with the first.
  map.integrate(frameOf({tableBox(), kBottomRow, kUpperRows}, 3));
  const uint32_t upper = otherBook(map, known);
  EXPECT_TRUE(map.registry().cannotLink(known, upper));
  ASSERT_FALSE(map.registry().instance(upper)->confirmed());
  // The frame that would unite a fragment with the bottom row's instance: the mask takes the
  // upper rows' instance, which lies beside the bottom row and whose segment holds over half of
  // the bottom row's view, but the two were seen apart.
  EXPECT_EQ(seeUpperRowsWithBottomFrom(&map, -0.03, 4).merges, 0);
  EXPECT_EQ(rootsOfCategory(map.registry(), "book").size(), 2u);
}

TEST(FragmentUnion, AnInstanceOfAnotherClassBesideItIsNotItsObject) {
  // The bottom row is a keyboard, and a second keyboard lies further right, so that this
  // class is rendered in the frame too; the book's mask bleeds over the keyboard's right part.
  Box keyboard = kBottomRow, other_keyboard = kBottomRow;
  keyboard.category = other_keyboard.category = "keyboard";
  other_keyboard.min.y() = 0.19;
  other_keyboard.max.y() = 0.23;
  Box upper_missed = kUpperRows;
  upper_missed.labelled = false;
  LabelledMap map(config());
  for (int i = 0; i < 3; ++i) map.integrate(frameOf({tableBox(), keyboard, upper_missed}, i));
  ASSERT_EQ(rootsOfCategory(map.registry(), "keyboard").size(), 1u);
  Box keyboard_left = keyboard, bled_over = kBottomRow;
  keyboard_left.max.y() = bled_over.min.y() = -0.03;
  keyboard_left.labelled = false;
  const IntegrationResult r = map.integrate(oneSegmentFor(
      frameOf({tableBox(), keyboard_left, bled_over, kUpperRows, other_keyboard}, 3), "book"));
  EXPECT_EQ(r.merges, 0);
  EXPECT_EQ(rootsOfCategory(map.registry(), "book").size(), 1u);
  EXPECT_EQ(rootsOfCategory(map.registry(), "keyboard").size(), 2u);
}

TEST(FragmentUnion, AConfirmedInstanceIsNoFragment) {
  // The upper rows seen alone in three frames (the bottom row on unlabelled pixels): an instance
  // of their own, never seen apart from the bottom row's, and confirmed. Uniting confirmed
  // instances is left to the bridges of steps 4 and 4b.
  LabelledMap map(config());
  const uint32_t known = knowBottomRow(&map);
  Box bottom_missed = kBottomRow;
  bottom_missed.labelled = false;
  for (int i = 3; i < 6; ++i) map.integrate(frameOf({tableBox(), bottom_missed, kUpperRows}, i));
  const uint32_t upper = otherBook(map, known);
  EXPECT_FALSE(map.registry().cannotLink(known, upper));
  ASSERT_TRUE(map.registry().instance(upper)->confirmed());
  EXPECT_EQ(seeUpperRowsWithBottomFrom(&map, -0.03, 6).merges, 0);
  EXPECT_EQ(rootsOfCategory(map.registry(), "book").size(), 2u);
}

}  // namespace
}  // namespace changemon
