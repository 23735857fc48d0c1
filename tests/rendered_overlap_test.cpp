// Association by rendered overlap (mapping/integration/rendered_overlap.h): an instance's
// footprint projected into a frame, counted per segment where the frame's depth agrees, and
// the association step that uses it for segments whose sparse samples missed the instance.
#include "mapping/integration/rendered_overlap.h"

#include <gtest/gtest.h>

#include "mapping/integration/labelled_map.h"
#include "tests/support/box_frames.h"

namespace changemon {
namespace {

using test::Box;
using test::everyPixelConfig;
using test::lookAt;
using test::renderBoxes;
using test::tableBox;

Box wall() { return {Eigen::Vector3d(0.6, -2, 0), Eigen::Vector3d(0.62, 2, 2), "wall", false}; }
const Box kBook{Eigen::Vector3d(0, -0.1, 0.7), Eigen::Vector3d(0.15, 0.1, 0.95), "book"};

Eigen::Isometry3d frontView(int i) {
  const Eigen::Vector3d eye(-0.8, 0.04 * std::sin(i * 1.3), 1.0 + 0.03 * std::cos(i * 0.7));
  return lookAt(eye, Eigen::Vector3d(0, 0, 0.8));
}

DecodedFrame frame(const std::vector<Box>& boxes, int i) {
  return renderBoxes(boxes, frontView(i), i, 1000 * i, "t0", 128, 96, 106.0, 100 * i + 1);
}

uint32_t onlyBook(const InstanceRegistry& reg) {
  uint32_t found = 0;
  for (const auto& [id, r] : reg.records())
    if (reg.category(r.class_id).name == "book") {
      EXPECT_EQ(found, 0u) << "more than one book instance";
      found = id;
    }
  return found;
}

std::vector<uint8_t> wantBooks(const InstanceRegistry& reg) {
  std::vector<uint8_t> wanted(reg.categoryCount(), 0);
  wanted[size_t(reg.findCategory("book"))] = 1;
  return wanted;
}

TEST(RenderedOverlap, VisibleFootprintFallsInTheSegmentShowingIt) {
  LabelledMap map(everyPixelConfig());
  for (int i = 0; i < 3; ++i) map.integrate(frame({tableBox(), wall(), kBook}, i));
  const uint32_t book = onlyBook(map.registry());
  ASSERT_NE(book, 0u);
  const DecodedFrame f = frame({tableBox(), wall(), kBook}, 3);
  // The book's segment index in this frame: the one labelling the image centre.
  const int16_t seg = f.segment_index[size_t(48) * 128 + 64];
  ASSERT_GE(seg, 0);
  ASSERT_EQ(f.segments[size_t(seg)].category, "book");
  std::vector<RenderedOverlap> out;
  renderedOverlaps(f, map.registry(), wantBooks(map.registry()), RenderedOverlapParams{}, &out);
  ASSERT_FALSE(out.empty());
  int hits_in_book = 0, visible = 0;
  for (const auto& r : out) {
    EXPECT_EQ(r.root, book);
    visible = r.visible;
    if (r.segment == seg) hits_in_book = r.hits;
  }
  // Most of the footprint is the face the camera sees (its voxel layer behind it is hidden).
  EXPECT_GT(visible, 40);
  EXPECT_GE(hits_in_book, int(0.9 * visible));
  // Classes not asked for are not rendered.
  std::vector<uint8_t> none(map.registry().categoryCount(), 0);
  renderedOverlaps(f, map.registry(), none, RenderedOverlapParams{}, &out);
  EXPECT_TRUE(out.empty());
}

TEST(RenderedOverlap, OccludedOrAbsentFootprintIsNotVisible) {
  LabelledMap map(everyPixelConfig());
  for (int i = 0; i < 3; ++i) map.integrate(frame({tableBox(), wall(), kBook}, i));
  ASSERT_NE(onlyBook(map.registry()), 0u);
  std::vector<RenderedOverlap> out;
  // A board right in front of the book hides it: its voxels lie behind the measured depth.
  const Box board{Eigen::Vector3d(-0.3, -0.5, 0.5), Eigen::Vector3d(-0.28, 0.5, 1.3), "board",
                  false};
  renderedOverlaps(frame({tableBox(), wall(), kBook, board}, 3), map.registry(),
                   wantBooks(map.registry()), RenderedOverlapParams{}, &out);
  EXPECT_TRUE(out.empty());
  // The book is gone: the camera sees the wall behind where it stood. Only its bottom voxel
  // layer, which holds the table top too, is still seen.
  renderedOverlaps(frame({tableBox(), wall(), kBook}, 3), map.registry(), wantBooks(map.registry()),
                   RenderedOverlapParams{}, &out);
  ASSERT_FALSE(out.empty());
  const int present = out[0].visible;
  renderedOverlaps(frame({tableBox(), wall()}, 3), map.registry(), wantBooks(map.registry()),
                   RenderedOverlapParams{}, &out);
  const int gone = out.empty() ? 0 : out[0].visible;
  EXPECT_LT(gone, present / 10) << present;
  // What is still seen there is the table's surface (its segment), no book's.
  const DecodedFrame no_book = frame({tableBox(), wall()}, 3);
  for (const auto& r : out) EXPECT_EQ(no_book.segments[size_t(r.segment)].category, "table");
  // Looking away: culled by its box, nothing projected.
  DecodedFrame away =
      renderBoxes({tableBox(), wall(), kBook},
                  lookAt(Eigen::Vector3d(-0.8, 0, 1.0), Eigen::Vector3d(-2, 0, 1.0)), 3, 3000, "t0",
                  128, 96, 106.0, 301);
  renderedOverlaps(away, map.registry(), wantBooks(map.registry()), RenderedOverlapParams{}, &out);
  EXPECT_TRUE(out.empty());
}

// The candidates LabelledMap hands over (the roots whose box meets the view's bounds) give the
// same overlaps as rendering every record; a root far away is never among them.
TEST(RenderedOverlap, CandidatesNearTheViewGiveTheSameOverlapsAsAllRecords) {
  LabelledMap map(everyPixelConfig());
  for (int i = 0; i < 3; ++i) map.integrate(frame({tableBox(), wall(), kBook}, i));
  InstanceRegistry& reg = map.registry();
  const uint32_t book = onlyBook(reg);
  ASSERT_NE(book, 0u);
  // A book instance 40 m away (another room of a long-running map).
  const uint32_t far = reg.createInstance(uint16_t(reg.findCategory("book")), 0, "t0");
  octomap::OcTreeKey key;
  ASSERT_TRUE(reg.keyOf(Eigen::Vector3d(40, 0, 1), &key));
  reg.assignVoxel(key, far);
  const DecodedFrame f = frame({tableBox(), wall(), kBook}, 3);
  std::vector<uint32_t> candidates;
  reg.rootsNear(renderedOverlapRegion(f, RenderedOverlapParams{}), &candidates);
  EXPECT_EQ(std::find(candidates.begin(), candidates.end(), far), candidates.end());
  EXPECT_NE(std::find(candidates.begin(), candidates.end(), book), candidates.end());
  std::vector<RenderedOverlap> all, near;
  renderedOverlaps(f, reg, wantBooks(reg), RenderedOverlapParams{}, &all);
  renderedOverlaps(f, reg, wantBooks(reg), RenderedOverlapParams{}, &near, &candidates);
  ASSERT_FALSE(all.empty());
  ASSERT_EQ(near.size(), all.size());
  for (size_t i = 0; i < all.size(); ++i) {
    EXPECT_EQ(near[i].root, all[i].root);
    EXPECT_EQ(near[i].segment, all[i].segment);
    EXPECT_EQ(near[i].hits, all[i].hits);
    EXPECT_EQ(near[i].visible, all[i].visible);
  }
}

// Sparse samples (a few dozen pixels per frame, as n_sample 5000 gives a small object across
// the room): each frame's samples fall in other voxels of the book's face than the footprint
// holds, so the voxel test alone misses the book and starts a new instance most frames.
// Rendering the footprint into the frame finds it in the book's full mask.
TEST(RenderedOverlap, SparselySampledBookIsFoundAgainEveryFrame) {
  MappingConfig c = everyPixelConfig();
  c.n_sample = 100;
  LabelledMap map(c);
  int created = 0, associated = 0;
  for (int i = 0; i < 12; ++i) {
    const IntegrationResult r = map.integrate(frame({tableBox(), wall(), kBook}, i));
    created += r.new_instances;
    associated += r.segments_associated;
  }
  ASSERT_GE(associated, 10);  // the book had enough samples in (almost) every frame
  EXPECT_EQ(created, 1) << associated;
  const uint32_t book = onlyBook(map.registry());
  ASSERT_NE(book, 0u);
  EXPECT_GE(map.registry().instance(book)->frames_seen, 10);
}

// A book beside a known one, seen alone while the segmenter misses the known one: the known
// book's visible voxels fall in the known book's unlabelled pixels, not in the newcomer's
// segment, so rendering does not hand the newcomer the known instance.
TEST(RenderedOverlap, NewBookBesideAMissedKnownOneGetsItsOwnInstance) {
  const Box a{Eigen::Vector3d(0, -0.06, 0.7), Eigen::Vector3d(0.15, 0.0, 0.92), "book"};
  const Box b{Eigen::Vector3d(0, 0.0, 0.7), Eigen::Vector3d(0.15, 0.06, 0.92), "book"};
  Box a_missed = a;
  a_missed.labelled = false;
  MappingConfig c = everyPixelConfig();
  c.n_sample = 200;
  LabelledMap map(c);
  for (int i = 0; i < 5; ++i) map.integrate(frame({tableBox(), wall(), a}, i));
  const uint32_t known = onlyBook(map.registry());
  ASSERT_NE(known, 0u);
  for (int i = 5; i < 10; ++i) map.integrate(frame({tableBox(), wall(), a_missed, b}, i));
  std::vector<uint32_t> books;
  for (const auto& [id, r] : map.registry().records())
    if (map.registry().category(r.class_id).name == "book") books.push_back(id);
  ASSERT_GE(books.size(), 2u);
  EXPECT_EQ(books[0], known);
  // The known book's instance did not grow onto the newcomer: its box stays on book a.
  Eigen::Vector3d lo, hi;
  ASSERT_TRUE(map.registry().bbox(known, &lo, &hi));
  EXPECT_LE(hi.y(), 0.0 + 0.02 + 1e-9);
}

// Book a's instance is built from frames where a's mask also covers a strip of book b beside it
// (b is not segmented: a_with_strip is a and the strip); then the frames show b segmented and a
// missed. What those frames did: the instances they created, and how far (y) the known
// instance reaches.
struct StripOutcome {
  int created = 0;
  double known_max_y = 0;
};
StripOutcome missedBookBesideItsStrip(const MappingConfig& config, const Box& a_with_strip,
                                      const Box& b) {
  Box a_missed = a_with_strip;
  a_missed.max.y() = b.min.y();
  a_missed.labelled = false;
  LabelledMap map(config);
  for (int i = 0; i < 5; ++i) map.integrate(frame({tableBox(), wall(), a_with_strip}, i));
  const uint32_t known = onlyBook(map.registry());
  EXPECT_NE(known, 0u);
  StripOutcome out;
  for (int i = 5; i < 10; ++i)
    out.created += map.integrate(frame({tableBox(), wall(), a_missed, b}, i)).new_instances;
  Eigen::Vector3d lo, hi;
  EXPECT_TRUE(map.registry().bbox(known, &lo, &hi));
  out.known_max_y = hi.y();
  return out;
}

// The strip is 2 cm: over a third of b's voxels lie on a's instance along the camera rays, but
// of what the camera sees of that instance only the strip (about a tenth: a is 30 cm wide)
// falls in b's segment, so b must not join it.
TEST(RenderedOverlap, SegmentMeetingOnlyAStripOfAVisibleInstanceDoesNotJoinIt) {
  const Box a_with_strip{Eigen::Vector3d(0, -0.3, 0.7), Eigen::Vector3d(0.15, 0.02, 0.92), "book"};
  const Box b{Eigen::Vector3d(0, 0.0, 0.7), Eigen::Vector3d(0.15, 0.05, 0.92), "book"};
  const StripOutcome out = missedBookBesideItsStrip(everyPixelConfig(), a_with_strip, b);
  EXPECT_EQ(out.created, 1);  // b is a new instance in its first frame, then found again
  EXPECT_LE(out.known_max_y, 0.02 + 0.02 + 1e-9);  // the known instance did not grow over b
}

// The rendered match (step 2c) needs almost all of an instance's view in the segment. Book a
// is 3 cm and its strip of b 6 cm; b is 24 cm: a quarter of b's voxels lie on a's instance (too
// few for a match by voxels), and two thirds of what the camera sees of the instance fall in b's
// segment. That is b's strip, not a found again: with mapping.association_rendered_share at
// its default b gets an instance of its own, and at 0.5 b takes a's (which then covers both).
TEST(RenderedOverlap, SegmentHoldingMostButNotAlmostAllOfAnInstanceViewDoesNotTakeIt) {
  const Box a_with_strip{Eigen::Vector3d(0, -0.03, 0.7), Eigen::Vector3d(0.15, 0.06, 0.92), "book"};
  const Box b{Eigen::Vector3d(0, 0.0, 0.7), Eigen::Vector3d(0.15, 0.24, 0.92), "book"};
  MappingConfig c = everyPixelConfig();
  const StripOutcome strict = missedBookBesideItsStrip(c, a_with_strip, b);
  EXPECT_EQ(strict.created, 1) << "b is a new instance in its first frame, then found again";
  EXPECT_LE(strict.known_max_y, 0.06 + 0.02 + 1e-9) << "the known instance did not grow over b";
  c.association_rendered_share = 0.5;
  const StripOutcome lenient = missedBookBesideItsStrip(c, a_with_strip, b);
  EXPECT_EQ(lenient.created, 0) << "at 0.5, b takes the known instance";
  EXPECT_GT(lenient.known_max_y, 0.2) << "which then spreads over b";
}

// The matches by view (steps 2c and 4b) take only instances near the segment's own points. Here
// a small book 40 cm in front of a known one (and beside it in the image) is segmented, and the
// known book's pixels carry its depth but low confidence (mixed pixels, as at a depth edge) and
// the near book's segment label: the near segment holds all of the known instance's view while
// none of its points are within d_merge of it. It must get an instance of its own.
TEST(RenderedOverlap, SegmentWhosePointsAreFarFromAnInstanceDoesNotTakeItByItsView) {
  const Box near_book{Eigen::Vector3d(-0.45, 0.18, 0.7), Eigen::Vector3d(-0.4, 0.26, 0.85), "book"};
  LabelledMap map(everyPixelConfig());
  for (int i = 0; i < 5; ++i) map.integrate(frame({tableBox(), wall(), kBook}, i));
  const uint32_t known = onlyBook(map.registry());
  ASSERT_NE(known, 0u);
  int created = 0;
  for (int i = 5; i < 10; ++i) {
    DecodedFrame f = frame({tableBox(), wall(), kBook, near_book}, i);
    int near_segment = -1, far_segment = -1;
    for (size_t p = 0; p < f.depth_m.size(); ++p) {
      const int16_t s = f.segment_index[p];
      if (s < 0 || f.segments[size_t(s)].category != "book") continue;
      (f.depth_m[p] < 0.6f ? near_segment : far_segment) = s;
    }
    ASSERT_GE(near_segment, 0) << "the near book is in view";
    ASSERT_GE(far_segment, 0) << "the known book is in view";
    for (size_t p = 0; p < f.depth_m.size(); ++p)
      if (f.segment_index[p] == far_segment) {
        f.segment_index[p] = int16_t(near_segment);
        f.confidence[p] = kConfidenceLow;
      }
    created += map.integrate(f).new_instances;
  }
  EXPECT_EQ(created, 1) << "the near book is a new instance in its first frame, then found again";
  Eigen::Vector3d lo, hi;
  ASSERT_TRUE(map.registry().bbox(known, &lo, &hi));
  EXPECT_GE(lo.x(), kBook.min.x() - 0.02 - 1e-9) << "the known instance did not take the near book";
}

}  // namespace
}  // namespace changemon
