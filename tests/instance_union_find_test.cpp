#include "mapping/instances/instance_union_find.h"

#include <gtest/gtest.h>

#include <sstream>

namespace changemon {
namespace {

TEST(InstanceUnionFind, IdsAscendFromOneAndOldestRootIsKept) {
  InstanceUnionFind uf;
  const uint32_t a = uf.makeSet(), b = uf.makeSet(), c = uf.makeSet();
  EXPECT_EQ(a, 1u);
  EXPECT_EQ(b, 2u);
  EXPECT_EQ(c, 3u);
  EXPECT_EQ(uf.unite(c, b, 10), b);  // b older than c
  EXPECT_EQ(uf.unite(c, a, 20), a);  // a older than the group {b, c}
  EXPECT_EQ(uf.find(b), a);
  EXPECT_EQ(uf.find(c), a);
  EXPECT_EQ(uf.nextId(), 4u);
  ASSERT_EQ(uf.history().size(), 2u);
  EXPECT_EQ(uf.history()[0].absorbed, c);
  EXPECT_EQ(uf.history()[0].root, b);
  EXPECT_EQ(uf.history()[0].utime, 10);
  EXPECT_EQ(uf.history()[1].absorbed, b);
  EXPECT_EQ(uf.history()[1].root, a);
  EXPECT_EQ(uf.unite(b, c, 30), a);  // same group: nothing new recorded
  EXPECT_EQ(uf.history().size(), 2u);
}

TEST(InstanceUnionFind, MergeRefusedAcrossCannotLink) {
  InstanceUnionFind uf;
  const uint32_t a = uf.makeSet(), b = uf.makeSet();
  EXPECT_TRUE(uf.addCannotLink(a, b));
  EXPECT_TRUE(uf.cannotLink(b, a));
  EXPECT_EQ(uf.unite(a, b, 1), 0u);
  EXPECT_NE(uf.find(a), uf.find(b));
  EXPECT_TRUE(uf.history().empty());
}

TEST(InstanceUnionFind, TransitiveCannotLinkThroughMergedGroup) {
  // a-b cannot; b~c merged; then a~c must be refused (c's group contains b).
  InstanceUnionFind uf;
  const uint32_t a = uf.makeSet(), b = uf.makeSet(), c = uf.makeSet();
  ASSERT_TRUE(uf.addCannotLink(a, b));
  ASSERT_EQ(uf.unite(b, c, 5), b);
  EXPECT_TRUE(uf.cannotLink(a, c));
  EXPECT_EQ(uf.unite(a, c, 6), 0u);
  EXPECT_EQ(uf.find(a), a);
}

TEST(InstanceUnionFind, CannotSetsFollowMergesAndStayOverRoots) {
  // x cannot-linked to c; c is absorbed into b (b older): x's set must now name b, and the
  // merged group's set must name x, so the other direction is refused too.
  InstanceUnionFind uf;
  const uint32_t b = uf.makeSet(), c = uf.makeSet(), x = uf.makeSet(), d = uf.makeSet();
  ASSERT_TRUE(uf.addCannotLink(x, c));
  ASSERT_EQ(uf.unite(c, b, 1), b);
  EXPECT_EQ(uf.cannotSet(x), std::vector<uint32_t>({b}));
  EXPECT_EQ(uf.cannotSet(b), std::vector<uint32_t>({x}));
  EXPECT_EQ(uf.cannotSet(c), std::vector<uint32_t>({x}));  // c resolves to b
  // x merges with d (x older): b's set must re-point to x and the link still holds.
  ASSERT_EQ(uf.unite(d, x, 2), x);
  EXPECT_EQ(uf.cannotSet(b), std::vector<uint32_t>({x}));
  EXPECT_EQ(uf.unite(d, c, 3), 0u);
  // A group cannot be cannot-linked to itself.
  EXPECT_FALSE(uf.addCannotLink(b, c));
}

TEST(InstanceUnionFind, DroppedGroupLeavesEveryCannotSet) {
  // a is gone (a discarded tentative instance): no set names it any more, and the links
  // between the others stay.
  InstanceUnionFind uf;
  const uint32_t a = uf.makeSet(), b = uf.makeSet(), c = uf.makeSet();
  ASSERT_TRUE(uf.addCannotLink(a, b));
  ASSERT_TRUE(uf.addCannotLink(a, c));
  ASSERT_TRUE(uf.addCannotLink(b, c));
  EXPECT_EQ(uf.dropCannotLinks(a), 2u);
  EXPECT_TRUE(uf.cannotSet(a).empty());
  EXPECT_EQ(uf.cannotSet(b), std::vector<uint32_t>({c}));
  EXPECT_EQ(uf.cannotSet(c), std::vector<uint32_t>({b}));
  EXPECT_FALSE(uf.cannotLink(b, a));
  EXPECT_EQ(uf.unite(b, c, 1), 0u);
  EXPECT_EQ(uf.dropCannotLinks(a), 0u);  // nothing left to drop
}

TEST(InstanceUnionFind, DroppingAMergedGroupByAnyMemberDropsTheRootsLinks) {
  // x is cannot-linked with c; c is absorbed into b. Dropping c's group (through c, no longer
  // a root) must take x's link to b with it, and a set emptied that way is gone from the
  // saved form too.
  InstanceUnionFind uf;
  const uint32_t b = uf.makeSet(), c = uf.makeSet(), x = uf.makeSet();
  ASSERT_TRUE(uf.addCannotLink(x, c));
  ASSERT_EQ(uf.unite(c, b, 1), b);
  EXPECT_EQ(uf.dropCannotLinks(c), 1u);
  EXPECT_TRUE(uf.cannotSet(x).empty());
  EXPECT_TRUE(uf.cannotSet(b).empty());
  std::stringstream dropped, fresh;
  uf.writeTo(dropped);
  InstanceUnionFind never_linked;
  for (int i = 0; i < 3; ++i) never_linked.makeSet();
  ASSERT_EQ(never_linked.unite(c, b, 1), b);
  never_linked.writeTo(fresh);
  EXPECT_EQ(dropped.str(), fresh.str());
}

TEST(InstanceUnionFind, RoundTripKeepsGroupsLinksHistoryAndNextId) {
  InstanceUnionFind uf;
  for (int i = 0; i < 6; ++i) uf.makeSet();
  uf.addCannotLink(1, 2);
  uf.unite(3, 2, 100);
  uf.unite(5, 4, 200);
  uf.addCannotLink(4, 6);
  std::stringstream ss;
  uf.writeTo(ss);
  InstanceUnionFind back = InstanceUnionFind::readFrom(ss);
  EXPECT_EQ(back.nextId(), 7u);
  EXPECT_EQ(back.makeSet(), 7u);  // ids are never reused after a restart
  EXPECT_EQ(back.find(3), 2u);
  EXPECT_EQ(back.find(5), 4u);
  EXPECT_TRUE(back.cannotLink(1, 3));
  EXPECT_TRUE(back.cannotLink(6, 5));
  EXPECT_EQ(back.unite(1, 3, 300), 0u);
  ASSERT_EQ(back.history().size(), 2u);
  EXPECT_EQ(back.history()[1].absorbed, 5u);
  EXPECT_EQ(back.history()[1].utime, 200);
}

TEST(InstanceUnionFind, CorruptDataIsReportedNotCrashing) {
  InstanceUnionFind uf;
  uf.makeSet();
  uf.makeSet();
  uf.addCannotLink(1, 2);
  std::stringstream ss;
  uf.writeTo(ss);
  const std::string bytes = ss.str();
  std::stringstream truncated(bytes.substr(0, bytes.size() - 3));
  EXPECT_THROW(InstanceUnionFind::readFrom(truncated), std::runtime_error);
  std::string bad = bytes;
  bad[0] = 'X';
  std::stringstream bad_magic(bad);
  EXPECT_THROW(InstanceUnionFind::readFrom(bad_magic), std::runtime_error);
}

}  // namespace
}  // namespace changemon
