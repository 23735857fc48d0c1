#include "mapping/core/box_grid_index.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>

namespace changemon {
namespace {

Eigen::AlignedBox3d box(double x0, double y0, double z0, double x1, double y1, double z1) {
  return Eigen::AlignedBox3d(Eigen::Vector3d(x0, y0, z0), Eigen::Vector3d(x1, y1, z1));
}

// What the index must answer: every box meeting the region, ascending ids.
std::vector<int64_t> scan(const std::map<int64_t, Eigen::AlignedBox3d>& boxes,
                          const Eigen::AlignedBox3d& region) {
  std::vector<int64_t> ids;
  for (const auto& [id, b] : boxes)
    if (b.intersects(region)) ids.push_back(id);
  return ids;
}

TEST(BoxGridIndex, AnswersExactlyWhatAScanOfAllBoxesWould) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(-20, 20), size(0.01, 0.6), big(0.5, 30);
  BoxGridIndex index(1.0);
  std::map<int64_t, Eigen::AlignedBox3d> boxes;
  auto randomBox = [&](bool large) {
    const Eigen::Vector3d lo(pos(rng), pos(rng), pos(rng));
    const double s = large ? big(rng) : size(rng);
    return Eigen::AlignedBox3d(lo, lo + Eigen::Vector3d(s, 0.7 * s, 0.4 * s));
  };
  for (int64_t id = 1; id <= 600; ++id) {
    boxes[id] = randomBox(id % 50 == 0);  // a few span many cells (the short list)
    index.set(id, boxes[id]);
  }
  // Moves, shrinks to nothing (removal), erasures.
  for (int64_t id = 1; id <= 600; id += 7) {
    boxes[id] = randomBox(id % 3 == 0);
    index.set(id, boxes[id]);
  }
  for (int64_t id = 5; id <= 600; id += 11) {
    boxes.erase(id);
    index.erase(id);
  }
  index.set(4, Eigen::AlignedBox3d());  // an empty box removes
  boxes.erase(4);
  EXPECT_EQ(index.size(), boxes.size());

  std::vector<int64_t> got;
  int nonempty = 0;
  for (int q = 0; q < 300; ++q) {
    // Small regions (the cell path) and regions larger than the whole set (the scan path).
    const Eigen::AlignedBox3d region = randomBox(q % 4 == 0);
    index.query(region, &got);
    ASSERT_EQ(got, scan(boxes, region)) << "query " << q;
    nonempty += !got.empty();
  }
  EXPECT_GT(nonempty, 50);  // the comparison was not between empty answers
  index.query(box(-100, -100, -100, 100, 100, 100), &got);
  EXPECT_EQ(got.size(), boxes.size());
  index.query(Eigen::AlignedBox3d(), &got);
  EXPECT_TRUE(got.empty());
}

TEST(BoxGridIndex, TouchingFacesMeetAndCellBordersLoseNothing) {
  BoxGridIndex index(1.0);
  index.set(1, box(0.2, 0.2, 0.2, 1.0, 0.4, 0.4));  // ends on a cell border
  index.set(2, box(1.0, 0.2, 0.2, 1.3, 0.4, 0.4));  // starts there
  index.set(3, box(-0.4, -0.4, -0.4, -0.1, -0.1, -0.1));
  std::vector<int64_t> got;
  index.query(box(1.0, 0.3, 0.3, 1.0, 0.3, 0.3), &got);  // a point on the shared face
  EXPECT_EQ(got, (std::vector<int64_t>{1, 2}));
  index.query(box(-0.05, -0.05, -0.05, 0.1, 0.1, 0.1), &got);  // between them: neither
  EXPECT_TRUE(got.empty());
  index.query(box(-1, -1, -1, 0, 0, 0), &got);
  EXPECT_EQ(got, (std::vector<int64_t>{3}));
  // Far outside any sane room (and beyond the clamped cell range): still found.
  index.set(4, box(5e9, 5e9, 5e9, 5e9 + 1, 5e9 + 1, 5e9 + 1));
  index.query(box(5e9, 5e9, 5e9, 5e9 + 0.5, 5e9 + 0.5, 5e9 + 0.5), &got);
  EXPECT_EQ(got, (std::vector<int64_t>{4}));
  EXPECT_THROW(BoxGridIndex(0.0), std::invalid_argument);
}

}  // namespace
}  // namespace changemon
