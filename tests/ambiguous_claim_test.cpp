// Step 2x of the association (segment_association.cpp): a segment whose voxels lie nearly as
// much on a second confirmed instance, known to be another object (cannot-linked), as on the one
// it claims sits the frame out, so the claimed one does not take the other's voxels frame after
// frame.
#include <gtest/gtest.h>

#include <algorithm>
#include <utility>

#include "mapping/integration/labelled_map.h"
#include "tests/support/box_frames.h"
#include "tests/support/registry_queries.h"

namespace changemon {
namespace {

using test::Box;
using test::frontFrame;
using test::rootsOfCategory;
using test::tableBox;

// Two books touching side by side on the table, each 12 cm wide, seen from the front.
const Box kLeft{Eigen::Vector3d(0, -0.12, 0.7), Eigen::Vector3d(0.15, 0.0, 0.92), "book"};
const Box kRight{Eigen::Vector3d(0, 0.0, 0.7), Eigen::Vector3d(0.15, 0.12, 0.92), "book"};

// The book instance whose box lies left of y = 0 first, then the other.
std::pair<uint32_t, uint32_t> leftAndRight(const InstanceRegistry& reg) {
  const auto books = rootsOfCategory(reg, "book");
  EXPECT_EQ(books.size(), 2u);
  if (books.size() != 2) return {0, 0};
  Eigen::Vector3d lo, hi;
  const bool first_left = reg.bbox(books[0], &lo, &hi) && lo.y() + hi.y() < 0;
  return first_left ? std::make_pair(books[0], books[1]) : std::make_pair(books[1], books[0]);
}

// The label weights summed over an instance's footprint.
long weightOf(const LabelledMap& map, uint32_t id) {
  long sum = 0;
  for (const octomap::OcTreeKey& key : map.registry().instance(id)->footprint)
    if (const LabelledOcTreeNode* node = map.tree().search(key)) sum += node->labelWeight();
  return sum;
}

// One mask over both books: the segmenter did not tell them apart.
DecodedFrame oneMaskOverBoth(const DecodedFrame& f) { return test::oneSegmentFor(f, "book"); }

// The instance the map gave the frame's (first) book segment: 0 when it sat the frame out.
uint32_t instanceOfBookSegment(const LabelledMap& map, const DecodedFrame& f) {
  const int s = test::firstSegmentOf(f, "book");
  EXPECT_GE(s, 0) << "no book segment";
  return s < 0 ? 0 : map.lastSegmentInstances().at(size_t(s));
}

struct Outcome {
  size_t left_voxels_before = 0, right_voxels_before = 0;
  size_t left_voxels = 0, right_voxels = 0;
  long weight_before = 0, weight = 0;  // both books' label weights
  int sat_out = 0;                     // frames whose mask over both books got no instance
  int new_instances = 0;               // in those frames
};

// Eight frames with a mask per book (two confirmed instances, cannot-linked), then twelve with
// one mask over both: more frames than the label weight the first eight built up.
Outcome twoBooksThenOneMask(const MappingConfig& c) {
  LabelledMap map(c);
  int i = 0;
  for (; i < 8; ++i) map.integrate(frontFrame({tableBox(), kLeft, kRight}, i));
  const auto [left, right] = leftAndRight(map.registry());
  if (left == 0) return {};
  EXPECT_TRUE(map.registry().cannotLink(left, right));
  Outcome o;
  o.left_voxels_before = map.registry().instance(left)->footprint.size();
  o.right_voxels_before = map.registry().instance(right)->footprint.size();
  o.weight_before = weightOf(map, left) + weightOf(map, right);
  for (; i < 20; ++i) {
    const DecodedFrame f = oneMaskOverBoth(frontFrame({tableBox(), kLeft, kRight}, i));
    o.new_instances += map.integrate(f).new_instances;
    if (instanceOfBookSegment(map, f) == 0) ++o.sat_out;
  }
  EXPECT_EQ(rootsOfCategory(map.registry(), "book").size(), 2u) << "no union, no new book";
  o.left_voxels = map.registry().instance(left)->footprint.size();
  o.right_voxels = map.registry().instance(right)->footprint.size();
  o.weight = weightOf(map, left) + weightOf(map, right);
  return o;
}

TEST(AmbiguousClaim, AMaskOverTwoKnownObjectsSitsTheFrameOutAndRelabelsNothing) {
  const Outcome o = twoBooksThenOneMask(test::everyPixelConfig());
  ASSERT_GT(o.left_voxels_before, 20u);
  ASSERT_GT(o.right_voxels_before, 20u);
  EXPECT_EQ(o.sat_out, 12) << "each frame's mask over both books joined neither";
  EXPECT_EQ(o.new_instances, 0) << "nor started an instance";
  EXPECT_EQ(o.left_voxels, o.left_voxels_before);
  EXPECT_EQ(o.right_voxels, o.right_voxels_before);
  EXPECT_EQ(o.weight, o.weight_before) << "no vote for the class alone either";

  // Off: the mask joins one of the two every frame, and its votes hand it the other's voxels.
  MappingConfig off = test::everyPixelConfig();
  off.association_ambiguous_ratio = 0;
  const Outcome joined = twoBooksThenOneMask(off);
  EXPECT_EQ(joined.sat_out, 0);
  EXPECT_GT(std::max(joined.left_voxels, joined.right_voxels),
            std::max(joined.left_voxels_before, joined.right_voxels_before) + 20)
      << "one instance took over much of the other book";
  EXPECT_LT(std::min(joined.left_voxels, joined.right_voxels),
            std::min(joined.left_voxels_before, joined.right_voxels_before) / 2);
}

// A mask that holds one book and bleeds two centimetres onto the other is that book: most of
// its voxels lie on the one instance, and it joins it.
TEST(AmbiguousClaim, AMaskMostlyOnOneInstanceJoinsIt) {
  LabelledMap map(test::everyPixelConfig());
  for (int i = 0; i < 8; ++i) map.integrate(frontFrame({tableBox(), kLeft, kRight}, i));
  const auto [left, right] = leftAndRight(map.registry());
  ASSERT_NE(left, 0u);
  Box left_bled = kLeft, right_rest = kRight;
  left_bled.max.y() = 0.02;
  right_rest.min.y() = 0.02;
  const DecodedFrame f = frontFrame({tableBox(), left_bled, right_rest}, 8);
  map.integrate(f);
  int joined_left = 0, joined_right = 0;
  for (size_t s = 0; s < f.segments.size(); ++s) {
    if (f.segments[s].category != "book") continue;
    const uint32_t id = map.lastSegmentInstances().at(s);
    joined_left += id == left ? 1 : 0;
    joined_right += id == right ? 1 : 0;
  }
  EXPECT_EQ(joined_left, 1) << "the bled mask joined the left book";
  EXPECT_EQ(joined_right, 1) << "and the rest of the right book its own";
}

// A mask over two voxel columns of a book the map has no instance for, the left book's six and
// four of the right book's six: half of its voxels lie on the left book's instance and a third
// on the right one's. At association_ambiguous_ratio 0.7 that is not ambiguous and the mask
// joins the left book; at 0.5 it sits the frame out.
uint32_t instanceOfMaskOverThreeBooks(double ratio, uint32_t* left_id) {
  Box unknown{Eigen::Vector3d(0, -0.16, 0.7), Eigen::Vector3d(0.15, -0.12, 0.92), "book"};
  unknown.labelled = false;
  MappingConfig c = test::everyPixelConfig();
  c.association_ambiguous_ratio = ratio;
  LabelledMap map(c);
  for (int i = 0; i < 8; ++i) map.integrate(frontFrame({tableBox(), unknown, kLeft, kRight}, i));
  const auto [left, right] = leftAndRight(map.registry());
  EXPECT_TRUE(map.registry().cannotLink(left, right));
  *left_id = left;
  Box wide{Eigen::Vector3d(0, -0.16, 0.7), Eigen::Vector3d(0.15, 0.08, 0.92), "book"};
  Box right_rest = kRight;
  right_rest.min.y() = 0.08;
  right_rest.labelled = false;
  const DecodedFrame f = frontFrame({tableBox(), wide, right_rest}, 8);
  map.integrate(f);
  return instanceOfBookSegment(map, f);
}

TEST(AmbiguousClaim, AMaskWithFarLessOnTheOtherInstanceJoinsTheOneItHoldsMostOf) {
  uint32_t left = 0;
  EXPECT_EQ(instanceOfMaskOverThreeBooks(0.7, &left), left);
  ASSERT_NE(left, 0u);
  EXPECT_EQ(instanceOfMaskOverThreeBooks(0.5, &left), 0u) << "at 0.5 the claim is ambiguous";
}

// Only confirmed instances make a claim ambiguous: a tentative one may be a fragment of the
// object the segment shows (which step 6 unites), and a new object's mask must not sit out every
// frame before it is confirmed. Here the right book is seen in two frames (confirmation needs
// three) beside the confirmed left one; then one mask covers the right book and `left_share` of
// the left one's width, and joins whichever it claims (the left one at a share of 1, the right
// one at 5/6).
uint32_t joinedBesideATentativeInstance(double left_share, uint32_t* left_id, uint32_t* right_id) {
  MappingConfig c = test::everyPixelConfig();
  c.min_frames = 3;
  Box right_missed = kRight;
  right_missed.labelled = false;
  LabelledMap map(c);
  int i = 0;
  for (; i < 6; ++i) map.integrate(frontFrame({tableBox(), kLeft, right_missed}, i));
  for (; i < 8; ++i) map.integrate(frontFrame({tableBox(), kLeft, kRight}, i));
  const auto [left, right] = leftAndRight(map.registry());
  *left_id = left;
  *right_id = right;
  if (left == 0) return 0;
  EXPECT_TRUE(map.registry().cannotLink(left, right));
  EXPECT_TRUE(map.registry().instance(left)->confirmed());
  EXPECT_FALSE(map.registry().instance(right)->confirmed());
  Box left_in_mask = kLeft, left_rest = kLeft;
  left_in_mask.min.y() = left_rest.max.y() = kLeft.max.y() - left_share * 0.12;
  left_rest.labelled = false;
  const DecodedFrame f =
      oneMaskOverBoth(frontFrame({tableBox(), left_rest, left_in_mask, kRight}, i));
  map.integrate(f);
  return instanceOfBookSegment(map, f);
}

TEST(AmbiguousClaim, ATentativeInstanceDoesNotMakeAClaimAmbiguous) {
  uint32_t left = 0, right = 0;
  const uint32_t whole = joinedBesideATentativeInstance(1.0, &left, &right);
  ASSERT_NE(left, 0u);
  EXPECT_TRUE(whole == left || whole == right) << "joined " << whole;
  EXPECT_EQ(joinedBesideATentativeInstance(5.0 / 6.0, &left, &right), right)
      << "the claim on the tentative right book stands beside the confirmed left one";
}

// Two instances never seen in one frame (not cannot-linked) may be one object seen in two
// parts: a mask over both unites them (step 4), as before this rule.
TEST(AmbiguousClaim, AMaskOverTwoInstancesNeverSeenApartUnitesThem) {
  Box left_missed = kLeft, right_missed = kRight;
  left_missed.labelled = false;
  right_missed.labelled = false;
  LabelledMap map(test::everyPixelConfig());
  int i = 0;
  for (; i < 4; ++i) map.integrate(frontFrame({tableBox(), kLeft, right_missed}, i));
  for (; i < 8; ++i) map.integrate(frontFrame({tableBox(), left_missed, kRight}, i));
  const auto [left, right] = leftAndRight(map.registry());
  ASSERT_NE(left, 0u);
  ASSERT_FALSE(map.registry().cannotLink(left, right));
  const IntegrationResult r =
      map.integrate(oneMaskOverBoth(frontFrame({tableBox(), kLeft, kRight}, i)));
  EXPECT_EQ(r.merges, 1);
  EXPECT_EQ(rootsOfCategory(map.registry(), "book").size(), 1u);
}

}  // namespace
}  // namespace changemon
