// RayChangeMemory: a position is gone when this pass saw it gone along the rays an earlier pass
// saw it present on, and only then (not from another side, not where the earlier pass saw it
// gone too, not when this pass also saw it present along those rays).
#include "detection/decision/ray_change_memory.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace changemon {
namespace {

using Key = RayChangeMemory::Key;

// A unit direction `deg` degrees from +z, turned about y.
Eigen::Vector3f dirAt(double deg) {
  const double r = deg * 3.14159265358979323846 / 180.0;
  return Eigen::Vector3f(float(std::sin(r)), 0.0f, float(std::cos(r)));
}

// Positions 2 cm apart along x (one book's spine), in millimetre keys.
Key keyAt(int i) { return RayChangeMemory::keyOf(Eigen::Vector3f(0.02f * i, 0.0f, 1.5f)); }

// What reading `bytes` as a ray memory reports: its error message, empty when it loads.
std::string readError(const std::string& bytes) {
  std::istringstream in(bytes);
  try {
    RayChangeMemory::readFrom(in);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(RayChangeMemory, GoneAlongTheRaysAnEarlierPassSawItPresentOn) {
  RayChangeParams params;
  RayChangeMemory m;
  for (int frame = 0; frame < 5; ++frame)
    for (int i = 0; i < 6; ++i) m.record(keyAt(i), dirAt(0), true, 100 + frame, params);
  m.startPass();
  EXPECT_FALSE(m.gone(keyAt(0), params));
  // The same side, 10 degrees off: two frames see it gone.
  m.record(keyAt(0), dirAt(10), false, 1000, params);
  EXPECT_FALSE(m.gone(keyAt(0), params)) << "one frame is not enough";
  m.record(keyAt(0), dirAt(12), false, 1001, params);
  EXPECT_TRUE(m.gone(keyAt(0), params));
  EXPECT_EQ(m.firstGoneUtime({keyAt(0)}), 1000);
  EXPECT_EQ(m.minGoneFrames({keyAt(0)}), 2);
  EXPECT_EQ(m.lastPresentUtime({keyAt(0)}), 104);
}

TEST(RayChangeMemory, GoneOnlyFromASideTheEarlierPassNeverLookedFromIsNoChange) {
  // A cup's rim: seen present from the front before, seen through from 60 degrees aside now.
  RayChangeParams params;
  RayChangeMemory m;
  for (int frame = 0; frame < 5; ++frame) m.record(keyAt(0), dirAt(0), true, frame, params);
  m.startPass();
  for (int frame = 0; frame < 5; ++frame) m.record(keyAt(0), dirAt(60), false, 100 + frame, params);
  EXPECT_FALSE(m.gone(keyAt(0), params));
}

TEST(RayChangeMemory, AVoxelTheEarlierPassAlsoSawGoneAlongThoseRaysIsNoChange) {
  // Mask bleed beside an object: present and seen through from the same side in every pass.
  RayChangeParams params;
  RayChangeMemory m;
  m.record(keyAt(0), dirAt(0), true, 1, params);
  m.record(keyAt(0), dirAt(5), false, 2, params);
  m.startPass();
  for (int frame = 0; frame < 5; ++frame) m.record(keyAt(0), dirAt(3), false, 100 + frame, params);
  EXPECT_FALSE(m.gone(keyAt(0), params));
}

TEST(RayChangeMemory, SeenPresentAgainAlongThoseRaysCancelsTheGoneFrames) {
  RayChangeParams params;
  RayChangeMemory m;
  m.record(keyAt(0), dirAt(0), true, 1, params);
  m.startPass();
  m.record(keyAt(0), dirAt(0), false, 100, params);
  m.record(keyAt(0), dirAt(0), false, 101, params);
  ASSERT_TRUE(m.gone(keyAt(0), params));
  m.record(keyAt(0), dirAt(8), true, 102, params);  // a segmenter miss or a passer-by, over
  EXPECT_FALSE(m.gone(keyAt(0), params));
  // Present from far aside does not cancel what the same side saw gone.
  RayChangeMemory n;
  n.record(keyAt(0), dirAt(0), true, 1, params);
  n.startPass();
  n.record(keyAt(0), dirAt(0), false, 100, params);
  n.record(keyAt(0), dirAt(0), false, 101, params);
  n.record(keyAt(0), dirAt(70), true, 102, params);
  EXPECT_TRUE(n.gone(keyAt(0), params));
  // A new pass starts counting afresh.
  n.startPass();
  EXPECT_FALSE(n.gone(keyAt(0), params));
}

TEST(RayChangeMemory, ACoarsePresentNeitherCancelsNorBlocksTheGoneFramesButRaisesTheirCount) {
  // Living_room book 24: a far view (coarse) found the neighbour's side within its tolerance
  // where the removed book was, before nearer views saw through its place along the same rays.
  RayChangeParams params;
  params.gone_per_coarse_present = 4;
  const auto pass = [&](bool coarse) {
    RayChangeMemory m;
    m.record(keyAt(0), dirAt(0), true, 1, params);
    m.startPass();
    m.record(keyAt(0), dirAt(2), true, 100, params, coarse);
    for (int frame = 0; frame < 3; ++frame)
      m.record(keyAt(0), dirAt(4), false, 101 + frame, params);
    return m;
  };
  RayChangeMemory precise = pass(false);
  precise.record(keyAt(0), dirAt(4), false, 104, params);
  EXPECT_FALSE(precise.gone(keyAt(0), params)) << "a precise present along those rays blocks";
  RayChangeMemory coarse = pass(true);
  EXPECT_FALSE(coarse.gone(keyAt(0), params)) << "3 gone frames against one coarse present";
  coarse.record(keyAt(0), dirAt(4), false, 104, params);
  EXPECT_TRUE(coarse.gone(keyAt(0), params)) << "4 gone frames per coarse present";
  // Two coarse presents ask for 8; a part is made of such positions only.
  coarse.record(keyAt(0), dirAt(1), true, 105, params, true);
  EXPECT_FALSE(coarse.gone(keyAt(0), params));
  for (int frame = 0; frame < 4; ++frame)
    coarse.record(keyAt(0), dirAt(4), false, 106 + frame, params);
  EXPECT_TRUE(coarse.gone(keyAt(0), params));
  // Still a present of this pass: the part split off keeps it (presentNowKeys), and the next pass
  // compares with it as with any present.
  EXPECT_EQ(coarse.presentNowKeys(), std::vector<Key>{keyAt(0)});
  // Off (0 per coarse present): only min_gone_frames.
  RayChangeParams off = params;
  off.gone_per_coarse_present = 0;
  EXPECT_TRUE(pass(true).gone(keyAt(0), off));
}

TEST(RayChangeMemory, ASplitPartReturnsOnPresentsAlongItsGoneRaysNotOnCoarseOnes) {
  RayChangeParams params;
  RayChangeMemory m;
  m.record(keyAt(0), dirAt(0), true, 1, params);
  m.startPass();
  for (int frame = 0; frame < 2; ++frame) m.record(keyAt(0), dirAt(0), false, 100 + frame, params);
  RayChangeMemory part = m.extract({keyAt(0)});
  EXPECT_TRUE(m.presentNowKeys().empty() && !m.gone(keyAt(0), params)) << "moved to the part";
  EXPECT_EQ(part.backAlongGoneRays(1), 0);
  for (int frame = 0; frame < 3; ++frame)
    part.record(keyAt(0), dirAt(3), true, 200 + frame, params, true);
  EXPECT_EQ(part.backAlongGoneRays(1), 0) << "coarse presents say nothing of its return";
  part.record(keyAt(0), dirAt(3), true, 300, params);
  EXPECT_EQ(part.backAlongGoneRays(1), 1);
}

TEST(RayChangeMemory, AnEarlierPassesCoarsePresentIsAPresent) {
  RayChangeParams params;
  RayChangeMemory m;
  m.record(keyAt(0), dirAt(0), true, 7, params, true);
  m.startPass();
  EXPECT_EQ(m.lastPresentUtime({keyAt(0)}), 7);
  m.record(keyAt(0), dirAt(3), false, 100, params);
  m.record(keyAt(0), dirAt(3), false, 101, params);
  EXPECT_TRUE(m.gone(keyAt(0), params)) << "gone along the rays it was seen present on";
}

TEST(RayChangeMemory, APositionTheEarlierPassesOftenSawGoneIsMarkedAsSuch) {
  // Mask bleed onto the shelf under a book: the earlier pass saw the position gone in 4 of its 16
  // frames, from any side; a position of the book itself, in 3 of 16 (a few missed masks).
  RayChangeParams params;
  RayChangeMemory m;
  for (int frame = 0; frame < 16; ++frame) {
    m.record(keyAt(0), dirAt(frame < 4 ? 70 : 0), frame >= 4, frame, params);
    m.record(keyAt(1), dirAt(0), frame >= 3, frame, params);
  }
  // This pass's own frames do not count until it is over.
  EXPECT_FALSE(m.mostlyGoneBefore(keyAt(0), 4, 0.25));
  m.startPass();
  EXPECT_TRUE(m.mostlyGoneBefore(keyAt(0), 4, 0.25));
  EXPECT_FALSE(m.mostlyGoneBefore(keyAt(0), 5, 0.25)) << "at least 5 frames gone: 4 are not";
  EXPECT_FALSE(m.mostlyGoneBefore(keyAt(0), 4, 0.3)) << "4 of 16 is under 0.3";
  EXPECT_FALSE(m.mostlyGoneBefore(keyAt(1), 3, 0.25)) << "3 of 16 is under a quarter";
  EXPECT_FALSE(m.mostlyGoneBefore(keyAt(2), 1, 0.0)) << "never seen";
  // Passes add up: 4 more present frames make the bleed position 4 of 20.
  for (int frame = 0; frame < 4; ++frame) m.record(keyAt(0), dirAt(0), true, 100 + frame, params);
  m.startPass();
  EXPECT_FALSE(m.mostlyGoneBefore(keyAt(0), 4, 0.25));
  EXPECT_TRUE(m.mostlyGoneBefore(keyAt(0), 4, 0.2));
  // The counts go with a snapshot.
  std::stringstream s;
  m.writeTo(s);
  RayChangeMemory back = RayChangeMemory::readFrom(s);
  EXPECT_TRUE(back.mostlyGoneBefore(keyAt(0), 4, 0.2));
  // An object seen back after a REMOVED: its absence then is forgotten.
  back.forgetEarlierFrames();
  EXPECT_FALSE(back.mostlyGoneBefore(keyAt(0), 1, 0.0));
}

TEST(RayChangeMemory, AVersion1MemoryLoadsWithNoFrameCounts) {
  RayChangeParams params;
  RayChangeMemory m;
  for (int frame = 0; frame < 8; ++frame) m.record(keyAt(0), dirAt(0), false, frame, params);
  m.record(keyAt(0), dirAt(0), true, 9, params);
  m.startPass();
  ASSERT_TRUE(m.mostlyGoneBefore(keyAt(0), 4, 0.5));
  std::stringstream s;
  m.writeTo(s);
  // Version 1 is version 3 without the four 16-bit counts and the coarse presents (two words and
  // a count) at the end of each position.
  std::string v1 = s.str().substr(0, s.str().size() - 8 - 18);
  v1[4] = 1;
  std::istringstream in(v1);
  RayChangeMemory back = RayChangeMemory::readFrom(in);
  EXPECT_FALSE(back.mostlyGoneBefore(keyAt(0), 1, 0.0));
  EXPECT_EQ(back.lastPresentUtime({keyAt(0)}), 9) << "the rest of the position as written";
}

TEST(RayChangeMemory, AVersion2MemoryLoadsWithNoCoarsePresents) {
  RayChangeParams params;
  RayChangeMemory m;
  m.record(keyAt(0), dirAt(0), true, 1, params);
  m.startPass();
  m.record(keyAt(0), dirAt(0), true, 50, params, true);
  for (int frame = 0; frame < 2; ++frame) m.record(keyAt(0), dirAt(0), false, 60 + frame, params);
  ASSERT_FALSE(m.gone(keyAt(0), params)) << "2 gone frames against a coarse present";
  std::stringstream s;
  m.writeTo(s);
  RayChangeMemory same = RayChangeMemory::readFrom(s);
  EXPECT_FALSE(same.gone(keyAt(0), params)) << "version 3 keeps the coarse present";
  EXPECT_EQ(same.presentNowKeys(), std::vector<Key>{keyAt(0)}) << "and its direction";
  // Version 2: the coarse presents (two words and a count) cut from the end of the position.
  std::string v2 = s.str().substr(0, s.str().size() - 18);
  v2[4] = 2;
  std::istringstream in(v2);
  RayChangeMemory back = RayChangeMemory::readFrom(in);
  EXPECT_TRUE(back.gone(keyAt(0), params)) << "no coarse presents before version 3";
  // More coarse presents than presents: named.
  std::string bad = s.str();
  bad[bad.size() - 2] = char(9);
  EXPECT_NE(readError(bad).find("more coarse presents than presents"), std::string::npos)
      << readError(bad);
  // A coarse direction beyond the 96 cells (the top byte of its second word, before the count).
  std::string bad_cell = s.str();
  bad_cell[bad_cell.size() - 3] = char(0x80);
  EXPECT_NE(readError(bad_cell).find("beyond the 96"), std::string::npos) << readError(bad_cell);
}

TEST(RayChangeMemory, APartIsTheLargestLinkedSetOfGonePositionsOfTheMinimumSize) {
  RayChangeParams params;  // 5 positions, linked within 3 cm
  const auto memoryWithGone = [&](const std::vector<Key>& gone, const std::vector<Key>& present) {
    RayChangeMemory m;
    for (const Key& k : gone) m.record(k, dirAt(0), true, 1, params);
    for (const Key& k : present) m.record(k, dirAt(0), true, 1, params);
    m.startPass();
    for (int frame = 0; frame < 2; ++frame)
      for (const Key& k : gone) m.record(k, dirAt(0), false, 100 + frame, params);
    for (const Key& k : present) m.record(k, dirAt(0), true, 100, params);
    return m;
  };
  const RayChangeMemory four = memoryWithGone({keyAt(0), keyAt(1), keyAt(2), keyAt(3)}, {});
  EXPECT_TRUE(four.gonePart(params).empty());
  // Five, but 4 cm apart: not one part.
  const RayChangeMemory scattered =
      memoryWithGone({keyAt(0), keyAt(2), keyAt(4), keyAt(6), keyAt(8)}, {});
  EXPECT_TRUE(scattered.gonePart(params).empty());
  // A row of six gone beside a row of present positions, and a stray gone one.
  const RayChangeMemory row =
      memoryWithGone({keyAt(0), keyAt(1), keyAt(2), keyAt(3), keyAt(4), keyAt(5), keyAt(20)},
                     {keyAt(10), keyAt(11), keyAt(12)});
  const std::vector<Key> part = row.gonePart(params);
  ASSERT_EQ(part.size(), 6u);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(part[size_t(i)], keyAt(i));
  const std::vector<Key> present = row.presentNowKeys();
  ASSERT_EQ(present.size(), 3u);
  EXPECT_EQ(present[0], keyAt(10));
  // Eight positions 5 mm apart in two voxels (x 5-35 mm, both at y 5 mm and 15 mm): a sliver.
  std::vector<Key> sliver;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 2; ++j)
      sliver.push_back(
          RayChangeMemory::keyOf(Eigen::Vector3f(0.005f + 0.01f * i, 0.005f + 0.01f * j, 1.505f)));
  std::sort(sliver.begin(), sliver.end());
  EXPECT_TRUE(memoryWithGone(sliver, {}).gonePart(params).empty()) << "in 2 voxels";
  RayChangeParams two = params;
  two.min_part_voxels = 2;
  EXPECT_EQ(memoryWithGone(sliver, {}).gonePart(two).size(), 8u);
  // One more column of positions reaches a third voxel.
  for (int j = 0; j < 2; ++j)
    sliver.push_back(RayChangeMemory::keyOf(Eigen::Vector3f(0.045f, 0.005f + 0.01f * j, 1.505f)));
  std::sort(sliver.begin(), sliver.end());
  EXPECT_EQ(memoryWithGone(sliver, {}).gonePart(params).size(), 10u);
  // The same ten beside positions seen present that share the first voxel with them (the seam
  // with the rest of the instance, which keeps that voxel): two voxels of its own, a sliver.
  const std::vector<Key> seam = {RayChangeMemory::keyOf(Eigen::Vector3f(0.002f, 0.002f, 1.505f)),
                                 RayChangeMemory::keyOf(Eigen::Vector3f(0.002f, 0.008f, 1.505f))};
  EXPECT_TRUE(memoryWithGone(sliver, seam).gonePart(params).empty()) << "2 voxels of its own";
  // Present positions in a voxel of their own leave the part its three.
  const std::vector<Key> apart = {RayChangeMemory::keyOf(Eigen::Vector3f(-0.008f, 0.005f, 1.505f)),
                                  RayChangeMemory::keyOf(Eigen::Vector3f(-0.008f, 0.015f, 1.505f))};
  EXPECT_EQ(memoryWithGone(sliver, apart).gonePart(params).size(), 10u);
}

TEST(RayChangeMemory, DirectionCellsCoverTheSphereAndTheNearTableFollowsTheAngle) {
  for (int cell = 0; cell < kDirectionCells; ++cell)
    EXPECT_EQ(directionCell(directionCellCentre(cell)), cell);
  EXPECT_NE(directionCell(dirAt(0)), directionCell(dirAt(180)));
  RayChangeParams params;
  const int front = directionCell(dirAt(0));
  const auto isNear = [&](int a, int b) {
    return (params.near(a)[size_t(b / 64)] >> (b % 64)) & 1u;
  };
  EXPECT_TRUE(isNear(front, front));
  EXPECT_FALSE(isNear(front, directionCell(dirAt(90))));
  params.setMaxAngle(90);
  EXPECT_TRUE(isNear(front, directionCell(dirAt(80))));
}

TEST(RayChangeMemory, RoundTripAndBadDataIsNamed) {
  RayChangeParams params;
  RayChangeMemory m;
  for (int i = 0; i < 6; ++i) m.record(keyAt(i), dirAt(0), true, 5, params);
  m.startPass();
  for (int i = 0; i < 6; ++i) m.record(keyAt(i), dirAt(0), false, 50, params);
  std::stringstream s;
  m.writeTo(s);
  const std::string bytes = s.str();
  std::istringstream in(bytes);
  RayChangeMemory back = RayChangeMemory::readFrom(in);
  std::ostringstream again;
  back.writeTo(again);
  EXPECT_EQ(again.str(), bytes);
  back.record(keyAt(0), dirAt(0), false, 51, params);
  EXPECT_TRUE(back.gone(keyAt(0), params));
  // Header (8 bytes) and count (8), then the first position: key (12), five direction sets of
  // two words (80), then its first gone cell byte.
  std::string bad = bytes;
  bad[8 + 8 + 12 + 80] = char(200);
  EXPECT_NE(readError(bad).find("direction cell 200"), std::string::npos) << readError(bad);
  // A direction set with a bit beyond the 96 cells (the top word of the first set).
  std::string bad_set = bytes;
  bad_set[8 + 8 + 12 + 15] = char(0x80);
  EXPECT_NE(readError(bad_set).find("beyond the 96"), std::string::npos) << readError(bad_set);
  // Positions out of key order (the first two keys' x swapped: keyAt(1) before keyAt(0)).
  const size_t record = (bytes.size() - 16) / 6;
  std::string unordered = bytes;
  std::copy(bytes.begin() + 16 + record, bytes.begin() + 16 + 2 * record, unordered.begin() + 16);
  std::copy(bytes.begin() + 16, bytes.begin() + 16 + record, unordered.begin() + 16 + record);
  EXPECT_NE(readError(unordered).find("out of order"), std::string::npos) << readError(unordered);
  // Cut short: named, not read past the end.
  EXPECT_NE(readError(bytes.substr(0, bytes.size() - 3)), "");
}

}  // namespace
}  // namespace changemon
