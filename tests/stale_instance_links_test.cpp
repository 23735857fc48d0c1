// A discarded tentative instance leaves no cannot-link behind (InstanceRegistry::
// discardStaleTentative, InstanceUnionFind::dropCannotLinks): over weeks a map sheds thousands of
// fragments, each cannot-linked with the instances of its frames, and links to them would grow
// the sets and the saved state with the frames. A state saved before that (links to discarded
// instances) is cleaned when loaded.
#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "mapping/instances/instance_registry.h"

namespace changemon {
namespace {

constexpr double kRes = 0.02;

octomap::OcTreeKey keyAt(int i) { return octomap::OcTreeKey(uint16_t(32768 + i), 32768, 32768); }

// Three book instances with a voxel each, cannot-linked pairwise (seen in one frame); `kept`
// and `other` were seen again at frame 100, `stale` only at frame 0.
struct ThreeBooks {
  InstanceRegistry reg{kRes};
  uint32_t kept = 0, other = 0, stale = 0;
  ThreeBooks() {
    const uint16_t cls = reg.categoryId("book", true);
    kept = reg.createInstance(cls, 0, "t0");
    other = reg.createInstance(cls, 0, "t0");
    stale = reg.createInstance(cls, 0, "t0");
    const uint32_t ids[] = {kept, other, stale};
    for (int i = 0; i < 3; ++i) {
      reg.assignVoxel(keyAt(i), ids[i]);
      reg.recordObservation(ids[i], 0, 1, 1.0, 0, "t0");
    }
    reg.addCannotLink(kept, other);
    reg.addCannotLink(kept, stale);
    reg.addCannotLink(other, stale);
    reg.recordObservation(kept, 100, 1, 1.0, 0, "t0");
    reg.recordObservation(other, 100, 1, 1.0, 0, "t0");
  }
};

TEST(StaleInstanceLinks, ADiscardedInstanceLeavesNoCannotLink) {
  ThreeBooks books;
  InstanceRegistry& reg = books.reg;
  ASSERT_EQ(reg.discardStaleTentative(100, 50), 1u);
  ASSERT_EQ(reg.instance(books.stale), nullptr);
  const auto& uf = reg.unionFind();
  EXPECT_EQ(uf.cannotSet(books.kept), std::vector<uint32_t>({books.other}));
  EXPECT_EQ(uf.cannotSet(books.other), std::vector<uint32_t>({books.kept}));
  EXPECT_TRUE(uf.cannotSet(books.stale).empty());
  // The two that remain are still distinct objects.
  EXPECT_TRUE(reg.cannotLink(books.kept, books.other));
  EXPECT_EQ(reg.merge(books.kept, books.other, 1), 0u);
}

TEST(StaleInstanceLinks, AStateWithLinksToDiscardedInstancesIsCleanedOnLoad) {
  // The state as it was saved before discards dropped links: the registry's records after
  // the discard, with the union-find section from before it.
  ThreeBooks books;
  std::stringstream before_uf;
  books.reg.unionFind().writeTo(before_uf);
  ASSERT_EQ(books.reg.discardStaleTentative(100, 50), 1u);
  std::stringstream after, after_uf;
  books.reg.writeTo(after);
  books.reg.unionFind().writeTo(after_uf);
  std::string old_state = after.str();
  const size_t at = old_state.find(after_uf.str());
  ASSERT_NE(at, std::string::npos);
  old_state.replace(at, after_uf.str().size(), before_uf.str());
  ASSERT_NE(old_state, after.str());

  std::stringstream in(old_state);
  InstanceRegistry back = InstanceRegistry::readFrom(in);
  const auto& uf = back.unionFind();
  EXPECT_EQ(uf.cannotSet(books.kept), std::vector<uint32_t>({books.other}));
  EXPECT_TRUE(uf.cannotSet(books.stale).empty());
  EXPECT_TRUE(back.cannotLink(books.kept, books.other));
  // Saved again, it is the state a fresh discard writes.
  std::stringstream again;
  back.writeTo(again);
  EXPECT_EQ(again.str(), after.str());
}

}  // namespace
}  // namespace changemon
