// linkedComponents: positions linked within a distance, transitively, in a deterministic order.
#include "detection/core/linked_components.h"

#include <gtest/gtest.h>

namespace changemon {
namespace {

TEST(LinkedComponents, LinksTransitivelyAndKeepsTheOrderOfFirstPositions) {
  // A chain of three 3 cm apart (the ends 6 cm apart), a pair 1 m off, and a lone position.
  const std::vector<Eigen::Vector3f> p = {{1.0f, 0.0f, 0.0f},  {0.0f, 0.0f, 0.0f},
                                          {0.06f, 0.0f, 0.0f}, {1.02f, 0.0f, 0.0f},
                                          {0.03f, 0.0f, 0.0f}, {0.0f, 2.0f, 0.0f}};
  const auto c = linkedComponents(p, 0.035);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[0], (std::vector<size_t>{0, 3}));
  EXPECT_EQ(c[1], (std::vector<size_t>{1, 2, 4}));
  EXPECT_EQ(c[2], (std::vector<size_t>{5}));
  // Shorter than the chain's links: each position alone.
  EXPECT_EQ(linkedComponents(p, 0.01).size(), 6u);
  EXPECT_TRUE(linkedComponents({}, 1.0).empty());
}

}  // namespace
}  // namespace changemon
