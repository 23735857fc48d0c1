// The association audit (LabelledMap::setAssociationAudit, AssociationAudit): each monitored
// segment's outcome, judged by outside names of the objects, with the map left as it is.
#include <gtest/gtest.h>

#include "mapping/integration/labelled_map.h"
#include "tests/support/box_frames.h"
#include "tests/support/registry_queries.h"

namespace changemon {
namespace {

using test::Box;
using test::everyPixelConfig;
using test::frontFrame;
using test::rootsOfCategory;
using test::tableBox;

// Names by where most of the voxels lie: object 1 left of y = split_y, object 2 right of it.
AssociationOracle namesBySide(double split_y) {
  return [split_y](const DecodedFrame&, size_t, const std::vector<Eigen::Vector3d>& centres) {
    int left = 0;
    for (const Eigen::Vector3d& c : centres) left += c.y() < split_y ? 1 : 0;
    return int64_t(2 * left >= int(centres.size()) ? 1 : 2);
  };
}

int64_t total(const AssociationAudit& a) {
  return a.unnamed + a.joined_own + a.joined_other_own_in_view + a.joined_other_none_in_view +
         a.sat_out + a.new_none_in_view + a.new_own_taken_by_same + a.new_own_taken_by_other +
         a.new_own_vetoed + a.new_own_unmatched;
}

TEST(AssociationAudit, AnObjectSeenAgainJoinsItsOwnInstanceAfterStartingIt) {
  const Box cup{Eigen::Vector3d(0, -0.05, 0.7), Eigen::Vector3d(0.1, 0.05, 0.82), "cup"};
  LabelledMap map(everyPixelConfig());
  map.setAssociationAudit(namesBySide(1.0));
  for (int i = 0; i < 3; ++i) map.integrate(frontFrame({tableBox(), cup}, i));
  const AssociationAudit& a = map.associationAudit();
  EXPECT_EQ(a.new_none_in_view, 1);
  EXPECT_EQ(a.joined_own, 2);
  EXPECT_EQ(total(a), 3);  // the table is stuff: not a monitored segment
}

TEST(AssociationAudit, ASegmentTheNamesDoNotKnowIsUnnamed) {
  const Box cup{Eigen::Vector3d(0, -0.05, 0.7), Eigen::Vector3d(0.1, 0.05, 0.82), "cup"};
  LabelledMap map(everyPixelConfig());
  map.setAssociationAudit(
      [](const DecodedFrame&, size_t, const std::vector<Eigen::Vector3d>&) { return int64_t(-1); });
  for (int i = 0; i < 2; ++i) map.integrate(frontFrame({tableBox(), cup}, i));
  EXPECT_EQ(map.associationAudit().unnamed, 2);
  EXPECT_EQ(total(map.associationAudit()), 2);
}

TEST(AssociationAudit, TwoBooksFirstSeenAsOneMaskPutTheSmallerOnTheLargersInstance) {
  // A merged mask over two books makes one instance, named after the larger book (1). Shown
  // apart, the larger book's segment and the smaller one's both end on that instance (one
  // claims it, the other joins it as a piece): the smaller book joined another object's
  // instance, and none of its own was in view.
  const Box both{Eigen::Vector3d(0, -0.1, 0.7), Eigen::Vector3d(0.05, 0.1, 0.95), "book"};
  const Box larger{Eigen::Vector3d(0, -0.1, 0.7), Eigen::Vector3d(0.05, 0.05, 0.95), "book"};
  const Box smaller{Eigen::Vector3d(0, 0.05, 0.7), Eigen::Vector3d(0.05, 0.1, 0.95), "book"};
  LabelledMap map(everyPixelConfig());
  map.setAssociationAudit(namesBySide(0.05));
  for (int i = 0; i < 3; ++i) map.integrate(frontFrame({tableBox(), both}, i));
  const IntegrationResult r = map.integrate(frontFrame({tableBox(), larger, smaller}, 3));
  EXPECT_EQ(r.new_instances, 0);
  const AssociationAudit& a = map.associationAudit();
  EXPECT_EQ(a.new_none_in_view, 1);
  EXPECT_EQ(a.joined_own, 3);
  EXPECT_EQ(a.joined_other_none_in_view, 1);
  EXPECT_EQ(total(a), 5);
}

TEST(AssociationAudit, AMaskOverTwoKnownBooksSatTheFrameOut) {
  // Two touching books, seen apart (two instances, cannot-linked), then one mask over both: its
  // claim on either is ambiguous (segment_association.cpp, step 2x), so it neither joined nor
  // started an instance.
  const Box left{Eigen::Vector3d(0, -0.12, 0.7), Eigen::Vector3d(0.15, 0.0, 0.92), "book"};
  const Box right{Eigen::Vector3d(0, 0.0, 0.7), Eigen::Vector3d(0.15, 0.12, 0.92), "book"};
  LabelledMap map(everyPixelConfig());
  map.setAssociationAudit(namesBySide(0.0));
  for (int i = 0; i < 3; ++i) map.integrate(frontFrame({tableBox(), left, right}, i));
  const IntegrationResult r =
      map.integrate(test::oneSegmentFor(frontFrame({tableBox(), left, right}, 3), "book"));
  EXPECT_EQ(r.new_instances, 0);
  const AssociationAudit& a = map.associationAudit();
  EXPECT_EQ(a.new_none_in_view, 2);
  EXPECT_EQ(a.joined_own, 4);
  EXPECT_EQ(a.sat_out, 1);
  EXPECT_EQ(total(a), 7);
}

TEST(AssociationAudit, APieceOfASplitMaskBeyondTheKnownPartStartsAnInstanceTakenBySame) {
  // A keyboard's left end is known; then a split mask shows the left end and, as a second
  // segment, its right end, which overlaps nothing known. Both are named one object: the right
  // end starts an instance while the same object's other segment took its object's instance.
  // The map is what it is without the audit.
  const Box left{Eigen::Vector3d(0, -0.25, 0.7), Eigen::Vector3d(0.15, -0.1, 0.73), "keyboard"};
  const Box right{Eigen::Vector3d(0, 0.1, 0.7), Eigen::Vector3d(0.15, 0.25, 0.73), "keyboard"};
  const AssociationOracle one_keyboard =
      [](const DecodedFrame&, size_t, const std::vector<Eigen::Vector3d>&) { return int64_t(7); };
  LabelledMap audited(everyPixelConfig()), plain(everyPixelConfig());
  audited.setAssociationAudit(one_keyboard);
  for (LabelledMap* map : {&audited, &plain}) {
    for (int i = 0; i < 3; ++i) map->integrate(frontFrame({tableBox(), left}, i));
    map->integrate(frontFrame({tableBox(), left, right}, 3));
  }
  const AssociationAudit& a = audited.associationAudit();
  EXPECT_EQ(a.new_none_in_view, 1);
  EXPECT_EQ(a.joined_own, 3);
  EXPECT_EQ(a.new_own_taken_by_same, 1);
  EXPECT_EQ(total(a), 5);
  EXPECT_EQ(plain.associationAudit().joined_own, 0);  // no names, nothing counted
  const auto kb = rootsOfCategory(audited.registry(), "keyboard");
  EXPECT_EQ(kb, rootsOfCategory(plain.registry(), "keyboard"));
  ASSERT_EQ(kb.size(), 2u);
  for (uint32_t id : kb) {
    EXPECT_EQ(audited.registry().instance(id)->footprint.size(),
              plain.registry().instance(id)->footprint.size());
    EXPECT_EQ(audited.registry().instance(id)->frames_seen,
              plain.registry().instance(id)->frames_seen);
  }
  EXPECT_TRUE(audited.registry().cannotLink(kb[0], kb[1]));
}

TEST(AssociationAudit, AnObjectsNewPartBesideItsInstanceInViewIsUnmatched) {
  // The keyboard's left end is known. Then the segmenter labels the left end as table (stuff,
  // not associated) and the right end as keyboard: the instance is in view (its visible voxels
  // are on labelled pixels, rendered_overlap.h), no segment took it, and the right end's
  // voxels meet none of it, so the right end starts an instance of its own.
  const Box left{Eigen::Vector3d(0, -0.25, 0.7), Eigen::Vector3d(0.15, -0.1, 0.73), "keyboard"};
  const Box missed{left.min, left.max, "table", false};
  const Box right{Eigen::Vector3d(0, 0.1, 0.7), Eigen::Vector3d(0.15, 0.25, 0.73), "keyboard"};
  LabelledMap map(everyPixelConfig());
  map.setAssociationAudit(
      [](const DecodedFrame&, size_t, const std::vector<Eigen::Vector3d>&) { return int64_t(7); });
  for (int i = 0; i < 3; ++i) map.integrate(frontFrame({tableBox(), left}, i));
  EXPECT_EQ(map.integrate(frontFrame({tableBox(), missed, right}, 3)).new_instances, 1);
  const AssociationAudit& a = map.associationAudit();
  EXPECT_EQ(a.new_none_in_view, 1);
  EXPECT_EQ(a.joined_own, 2);
  EXPECT_EQ(a.new_own_unmatched, 1);
  EXPECT_EQ(total(a), 4);
}

TEST(AssociationAudit, ASegmentBleedingOntoAKnownObjectTakesItsInstanceFromTheOwnersSegment) {
  // Two keyboards end to end, A (y < 0) and B (y > 0). A's right end and B's far end are known,
  // one instance each. Then B's mask bleeds over A's right end and takes A's instance: B's
  // segment joined another object's instance while its own (held by B's far end, which takes
  // its instance) was in view, and A's segment starts an instance while a segment of another
  // object took A's.
  const auto keyboard = [](double y0, double y1) {
    return Box{Eigen::Vector3d(0, y0, 0.7), Eigen::Vector3d(0.15, y1, 0.73), "keyboard"};
  };
  LabelledMap map(everyPixelConfig());
  map.setAssociationAudit(namesBySide(0.0));
  for (int i = 0; i < 3; ++i)
    map.integrate(frontFrame({tableBox(), keyboard(-0.1, 0.0), keyboard(0.1, 0.2)}, i));
  const AssociationAudit before = map.associationAudit();
  EXPECT_EQ(before.new_none_in_view, 2);
  EXPECT_EQ(before.joined_own, 4);
  map.integrate(
      frontFrame({tableBox(), keyboard(-0.3, -0.1), keyboard(-0.08, 0.1), keyboard(0.1, 0.2)}, 3));
  const AssociationAudit& a = map.associationAudit();
  EXPECT_EQ(a.joined_own, 5);
  EXPECT_EQ(a.joined_other_own_in_view, 1);
  EXPECT_EQ(a.new_own_taken_by_other, 1);
  EXPECT_EQ(total(a), 9);
}

TEST(AssociationAudit, AVoteTheRenderedVetoRefusesIsCountedAsVetoed) {
  // A long keyboard is known. Then the segmenter leaves most of it unlabelled and labels only a
  // mask over its right end and as far again beyond: half of that segment's voxels are on the
  // instance (a vote, too little for a piece of a split mask), but the camera sees almost all
  // of the instance outside it, so the veto refuses the vote and the segment starts an instance.
  const Box known{Eigen::Vector3d(0, -0.45, 0.7), Eigen::Vector3d(0.15, 0.06, 0.73), "keyboard"};
  Box unlabelled{Eigen::Vector3d(0, -0.45, 0.7), Eigen::Vector3d(0.15, 0.0, 0.73), "keyboard"};
  unlabelled.labelled = false;
  const Box end{Eigen::Vector3d(0, 0.0, 0.7), Eigen::Vector3d(0.15, 0.12, 0.73), "keyboard"};
  LabelledMap map(everyPixelConfig());
  map.setAssociationAudit(
      [](const DecodedFrame&, size_t, const std::vector<Eigen::Vector3d>&) { return int64_t(7); });
  for (int i = 0; i < 3; ++i) map.integrate(frontFrame({tableBox(), known}, i));
  EXPECT_EQ(map.integrate(frontFrame({tableBox(), unlabelled, end}, 3)).new_instances, 1);
  const AssociationAudit& a = map.associationAudit();
  EXPECT_EQ(a.new_none_in_view, 1);
  EXPECT_EQ(a.joined_own, 2);
  EXPECT_EQ(a.new_own_vetoed, 1);
  EXPECT_EQ(total(a), 4);
}

}  // namespace
}  // namespace changemon
