#include <gtest/gtest.h>

#include <set>
#include <sstream>

#include "mapping/integration/labelled_map.h"
#include "mapping/io/json_reader.h"
#include "tests/support/box_frames.h"
#include "tests/support/registry_queries.h"

namespace changemon {
namespace {

using test::Box;
using test::everyPixelConfig;
using test::frontFrame;
using test::frontView;
using test::renderBoxes;
using test::rootsOfCategory;
using test::tableBox;

// Share of an instance's voxels whose centres lie inside the box grown by one voxel.
double purity(const InstanceRegistry& reg, uint32_t id, const Box& b) {
  const InstanceRecord* r = reg.instance(id);
  if (!r || r->footprint.empty()) return 0;
  int inside = 0;
  const double g = reg.resolution();
  for (const auto& k : r->footprint) {
    const Eigen::Vector3d c = reg.voxelCenter(k);
    if ((c.array() >= b.min.array() - g).all() && (c.array() <= b.max.array() + g).all()) ++inside;
  }
  return double(inside) / double(r->footprint.size());
}

TEST(LabelledMap, TouchingSameClassBooksInOneFrameStayTwoInstances) {
  // Two books standing side by side (touching along y = 0) on the table.
  const Box a{Eigen::Vector3d(0, -0.15, 0.7), Eigen::Vector3d(0.15, 0.0, 0.92), "book"};
  const Box b{Eigen::Vector3d(0, 0.0, 0.7), Eigen::Vector3d(0.15, 0.15, 0.92), "book"};
  LabelledMap map(everyPixelConfig());
  for (int i = 0; i < 10; ++i)
    map.integrate(renderBoxes({tableBox(), a, b}, frontView(i), i, 1000 * i, "t0", 128, 96, 106.0,
                              100 * i + 1));
  const auto books = rootsOfCategory(map.registry(), "book");
  ASSERT_EQ(books.size(), 2u);
  EXPECT_TRUE(map.registry().cannotLink(books[0], books[1]));
  // Each instance sits on one book.
  const double pa0 = purity(map.registry(), books[0], a), pb0 = purity(map.registry(), books[0], b);
  const double pa1 = purity(map.registry(), books[1], a), pb1 = purity(map.registry(), books[1], b);
  EXPECT_GT(std::max(pa0 + pb1, pb0 + pa1), 1.8);
  // The table is stored (stuff: class, no instance).
  EXPECT_GE(map.registry().findCategory("table"), 1);
  EXPECT_TRUE(rootsOfCategory(map.registry(), "table").empty());
}

// A book put next to a known one on the shelf, in frames where the segmenter misses the known
// one (so no cannot-link can keep them apart): its voxels lie beside the known book's, across
// the camera ray, never along it, so it must become its own instance.
size_t booksAfterNeighbourArrives(const MappingConfig& config, uint32_t* known, Box* newcomer) {
  const Box a{Eigen::Vector3d(0, -0.04, 0.7), Eigen::Vector3d(0.15, 0.0, 0.92), "book"};
  const Box b{Eigen::Vector3d(0, 0.0, 0.7), Eigen::Vector3d(0.15, 0.04, 0.92), "book"};
  Box a_missed = a;
  a_missed.labelled = false;
  LabelledMap map(config);
  for (int i = 0; i < 5; ++i)
    map.integrate(
        renderBoxes({tableBox(), a}, frontView(i), i, 1000 * i, "t0", 128, 96, 106.0, 100 * i + 1));
  const auto before = rootsOfCategory(map.registry(), "book");
  EXPECT_EQ(before.size(), 1u);
  *known = before.empty() ? 0 : before[0];
  for (int i = 5; i < 10; ++i)
    map.integrate(renderBoxes({tableBox(), a_missed, b}, frontView(i), i, 1000 * i, "t0", 128, 96,
                              106.0, 100 * i + 1));
  *newcomer = b;
  size_t with_voxels = 0;
  for (uint32_t id : rootsOfCategory(map.registry(), "book"))
    if (purity(map.registry(), id, b) > 0.8) ++with_voxels;
  return with_voxels;
}

TEST(LabelledMap, NewBookBesideAKnownOneIsANewInstanceEvenWhenTheKnownOneIsMissed) {
  uint32_t known = 0;
  Box b;
  // An instance lying mostly on the newcomer, distinct from the known book's.
  EXPECT_EQ(booksAfterNeighbourArrives(everyPixelConfig(), &known, &b), 1u);
  // Contrast: accepting any voxel beside an instance (the cube neighbourhood as the main test)
  // lets the newcomer join the known book.
  MappingConfig loose = everyPixelConfig();
  loose.association_fallback_overlap = 0.2;
  EXPECT_EQ(booksAfterNeighbourArrives(loose, &known, &b), 0u);
}

TEST(LabelledMap, StaleTentativeInstancesAreForgottenConfirmedOnesStay) {
  const Box book{Eigen::Vector3d(0, -0.15, 0.7), Eigen::Vector3d(0.15, 0.0, 0.92), "book"};
  const Box cup{Eigen::Vector3d(0.05, 0.1, 0.7), Eigen::Vector3d(0.13, 0.18, 0.8), "cup"};
  MappingConfig c = everyPixelConfig();
  c.min_frames = 3;
  c.tentative_max_idle_frames = 10;
  LabelledMap map(c);
  // The cup is seen in two frames only (stays tentative), the book in every frame.
  for (int i = 0; i < 70; ++i) {
    std::vector<Box> boxes = {tableBox(), book};
    if (i < 2) boxes.push_back(cup);
    map.integrate(frontFrame(boxes, i));
    if (i == 30) {
      ASSERT_EQ(rootsOfCategory(map.registry(), "cup").size(), 1u);
    }
  }
  // Frame 64 discarded it (seen last at frame 2, idle 62 > 10); its voxels are free again.
  EXPECT_TRUE(rootsOfCategory(map.registry(), "cup").empty());
  const auto books = rootsOfCategory(map.registry(), "book");
  ASSERT_EQ(books.size(), 1u);
  EXPECT_TRUE(map.registry().instance(books[0])->confirmed());
  size_t owned = 0;
  for (const auto& [id, r] : map.registry().records()) owned += r.footprint.size();
  EXPECT_EQ(map.registry().footprintVoxels(), owned);
}

TEST(LabelledMap, SameObjectWithFreshSegmentIdsEachFrameIsOneInstance) {
  const Box cup{Eigen::Vector3d(0, -0.05, 0.7), Eigen::Vector3d(0.1, 0.05, 0.82), "cup"};
  LabelledMap map(everyPixelConfig());
  for (int i = 0; i < 8; ++i) {
    const auto r = map.integrate(
        renderBoxes({tableBox(), cup}, frontView(i), i, 1000 * i, "t0", 128, 96, 106.0, 7 * i + 3));
    EXPECT_EQ(r.segments_associated, 1);
    EXPECT_EQ(r.new_instances, i == 0 ? 1 : 0);
  }
  const auto cups = rootsOfCategory(map.registry(), "cup");
  ASSERT_EQ(cups.size(), 1u);
  const InstanceRecord* rec = map.registry().instance(cups[0]);
  EXPECT_EQ(rec->frames_seen, 8);
  EXPECT_GT(purity(map.registry(), cups[0], cup), 0.95);
  EXPECT_EQ(rec->first_seen_utime, 0);
  EXPECT_EQ(rec->last_seen_utime, 7000);
  EXPECT_GT(rec->sample.points().size(), 100u);
}

TEST(LabelledMap, BridgingSegmentUnionsTwoInstancesKeepingTheOldestId) {
  // A keyboard seen first as two separate pieces (its ends), then whole.
  const Box left{Eigen::Vector3d(0, -0.25, 0.7), Eigen::Vector3d(0.15, -0.1, 0.73), "keyboard"};
  const Box right{Eigen::Vector3d(0, 0.1, 0.7), Eigen::Vector3d(0.15, 0.25, 0.73), "keyboard"};
  const Box whole{Eigen::Vector3d(0, -0.25, 0.7), Eigen::Vector3d(0.15, 0.25, 0.73), "keyboard"};
  LabelledMap map(everyPixelConfig());
  int64_t t = 0;
  for (int i = 0; i < 3; ++i, ++t)
    map.integrate(renderBoxes({tableBox(), left}, frontView(i), t, t * 1000, "t0", 128, 96, 106.0));
  for (int i = 0; i < 3; ++i, ++t)
    map.integrate(
        renderBoxes({tableBox(), right}, frontView(i), t, t * 1000, "t0", 128, 96, 106.0));
  auto kb = rootsOfCategory(map.registry(), "keyboard");
  ASSERT_EQ(kb.size(), 2u);
  const uint32_t older = std::min(kb[0], kb[1]), newer = std::max(kb[0], kb[1]);
  const auto r = map.integrate(
      renderBoxes({tableBox(), whole}, frontView(0), t, t * 1000, "t0", 128, 96, 106.0));
  EXPECT_EQ(r.merges, 1);
  kb = rootsOfCategory(map.registry(), "keyboard");
  ASSERT_EQ(kb.size(), 1u);
  EXPECT_EQ(kb[0], older);
  EXPECT_EQ(map.registry().root(newer), older);
  ASSERT_EQ(map.registry().unionFind().history().size(), 1u);
  EXPECT_EQ(map.registry().unionFind().history()[0].absorbed, newer);
  EXPECT_EQ(map.registry().unionFind().history()[0].utime, t * 1000);
  EXPECT_GT(purity(map.registry(), older, whole), 0.95);
  EXPECT_EQ(map.registry().instance(older)->frames_seen, 7);
}

TEST(LabelledMap, APartWithAnInstanceOfItsOwnJoinsWhenItsVisibleSurfaceLiesInTheWhole) {
  // A long keyboard: first only its left end is seen (an instance of its own), then only the
  // rest, then the whole. The end is 8 of 60 cm, too small a share of the whole keyboard's
  // segment to bridge by voxels (association_bridge_overlap), but all of what the camera sees
  // of it lies in that segment.
  const Box end{Eigen::Vector3d(0, -0.3, 0.7), Eigen::Vector3d(0.15, -0.22, 0.73), "keyboard"};
  const Box rest{Eigen::Vector3d(0, -0.2, 0.7), Eigen::Vector3d(0.15, 0.3, 0.73), "keyboard"};
  const Box whole{Eigen::Vector3d(0, -0.3, 0.7), Eigen::Vector3d(0.15, 0.3, 0.73), "keyboard"};
  const auto keyboards = [&](double view_bridge_share, int* merges) {
    MappingConfig c = everyPixelConfig();
    c.association_view_bridge_share = view_bridge_share;
    LabelledMap map(c);
    int64_t t = 0;
    for (int i = 0; i < 3; ++i, ++t)
      map.integrate(
          renderBoxes({tableBox(), end}, frontView(i), t, t * 1000, "t0", 128, 96, 106.0));
    for (int i = 0; i < 3; ++i, ++t)
      map.integrate(
          renderBoxes({tableBox(), rest}, frontView(i), t, t * 1000, "t0", 128, 96, 106.0));
    const auto before = rootsOfCategory(map.registry(), "keyboard");
    EXPECT_EQ(before.size(), 2u);
    *merges = 0;
    for (int i = 0; i < 2; ++i, ++t)
      *merges += map.integrate(renderBoxes({tableBox(), whole}, frontView(i), t, t * 1000, "t0",
                                           128, 96, 106.0))
                     .merges;
    std::vector<uint32_t> after = rootsOfCategory(map.registry(), "keyboard");
    if (after.size() == 1u) {
      EXPECT_GT(purity(map.registry(), after[0], whole), 0.95);
      EXPECT_EQ(after[0], before[0]);  // the oldest id stays
    }
    return after.size();
  };
  int merges = 0;
  EXPECT_EQ(keyboards(0.0, &merges), 2u);  // off: the voxel bridge alone leaves two
  EXPECT_EQ(merges, 0);
  EXPECT_EQ(keyboards(MappingConfig().association_view_bridge_share, &merges), 1u);
  EXPECT_EQ(merges, 1);
}

TEST(LabelledMap, TentativeUntilNDiscardAndMinFrames) {
  const Box laptop{Eigen::Vector3d(0, -0.15, 0.7), Eigen::Vector3d(0.2, 0.15, 0.72), "laptop"};
  MappingConfig c = everyPixelConfig();
  c.n_sample = 5000;
  c.min_frames = 3;
  c.n_discard = 400;  // the laptop gets ~250 of the 5000 samples per frame: two frames suffice
  LabelledMap map(c);
  std::vector<InstanceState> states;
  for (int i = 0; i < 4; ++i) {
    map.integrate(
        renderBoxes({tableBox(), laptop}, frontView(i, 0.0), i, 1000 * i, "t0", 128, 96, 106.0));
    const auto ids = rootsOfCategory(map.registry(), "laptop");
    ASSERT_EQ(ids.size(), 1u);
    states.push_back(map.registry().instance(ids[0])->state);
  }
  EXPECT_EQ(states[0], InstanceState::kTentative);  // too few points and frames
  EXPECT_EQ(states[1], InstanceState::kTentative);  // enough points, too few frames
  EXPECT_EQ(states[2], InstanceState::kPresent);
  // With a high n_discard the frames alone do not confirm it.
  c.n_discard = 100000;
  LabelledMap strict(c);
  for (int i = 0; i < 4; ++i)
    strict.integrate(
        renderBoxes({tableBox(), laptop}, frontView(i, 0.0), i, 1000 * i, "t0", 128, 96, 106.0));
  EXPECT_EQ(strict.registry().confirmedCount(), 0u);
  EXPECT_EQ(strict.registry().infos(true).size(), 0u);
  EXPECT_EQ(strict.registry().infos(false).size(), 1u);
}

TEST(LabelledMap, NDiscardScalesWithPixelsUsedAtNSampleZero) {
  // The laptop covers a fixed share of the frame, so its sample-equivalent points per frame
  // are the same whether every pixel is used or 5000 are drawn.
  const Box laptop{Eigen::Vector3d(0, -0.15, 0.7), Eigen::Vector3d(0.2, 0.15, 0.72), "laptop"};
  MappingConfig full = everyPixelConfig(), sampled = everyPixelConfig();
  full.n_sample = 0;
  sampled.n_sample = 5000;
  LabelledMap a(full), b(sampled);
  const DecodedFrame f =
      renderBoxes({tableBox(), laptop}, frontView(0), 1, 1000, "t0", 128, 96, 106.0);
  a.integrate(f);
  b.integrate(f);
  const auto* ra = a.registry().instance(1);
  const auto* rb = b.registry().instance(1);
  ASSERT_NE(ra, nullptr);
  ASSERT_NE(rb, nullptr);
  EXPECT_GT(ra->points_seen, 0);
  EXPECT_NEAR(ra->equivalent_points, rb->equivalent_points, 0.1 * rb->equivalent_points);
}

TEST(LabelledMap, NSampleIsDeterministicPerFrame) {
  const Box cup{Eigen::Vector3d(0, -0.05, 0.7), Eigen::Vector3d(0.1, 0.05, 0.82), "cup"};
  MappingConfig c = everyPixelConfig();
  c.n_sample = 500;
  auto run = [&](int64_t seq_offset) {
    LabelledMap map(c);
    for (int i = 0; i < 5; ++i)
      map.integrate(renderBoxes({tableBox(), cup}, frontView(i), i + seq_offset, 1000 * i, "t0",
                                128, 96, 106.0));
    std::stringstream tree, reg;
    map.tree().write(tree);
    map.registry().writeTo(reg);
    return std::make_pair(tree.str(), reg.str());
  };
  const auto first = run(0), again = run(0), other = run(100);
  EXPECT_EQ(first.first, again.first);
  EXPECT_EQ(first.second, again.second);
  EXPECT_NE(first.first, other.first);  // another seq draws other pixels
}

TEST(LabelledMap, OneMislabelledFrameDoesNotStealVoxels) {
  const Box cup{Eigen::Vector3d(0, -0.05, 0.7), Eigen::Vector3d(0.1, 0.05, 0.82), "cup"};
  Box wrong = cup;
  wrong.category = "bottle";
  LabelledMap map(everyPixelConfig());
  for (int i = 0; i < 5; ++i)
    map.integrate(renderBoxes({tableBox(), cup}, frontView(i), i, 1000 * i, "t0", 128, 96, 106.0));
  const uint32_t id = rootsOfCategory(map.registry(), "cup").at(0);
  // Voxels voted cup at least twice must survive one contrary vote; voxels seen once may not.
  std::vector<octomap::OcTreeKey> strong;
  for (const auto& k : map.registry().instance(id)->footprint)
    if (map.tree().search(k)->labelWeight() >= 2) strong.push_back(k);
  const size_t before = map.registry().instance(id)->footprint.size();
  ASSERT_GT(strong.size(), before / 2);
  map.integrate(renderBoxes({tableBox(), wrong}, frontView(5), 5, 5000, "t0", 128, 96, 106.0));
  for (const auto& k : strong) {
    EXPECT_EQ(map.registry().instanceAt(k), id);
    EXPECT_EQ(map.registry().category(map.tree().search(k)->classId()).name, "cup");
  }
  EXPECT_GE(map.registry().instance(id)->footprint.size(), strong.size());
}

TEST(LabelledMap, RegistryAndTreeRoundTripContinueIds) {
  const Box cup{Eigen::Vector3d(0, -0.05, 0.7), Eigen::Vector3d(0.1, 0.05, 0.82), "cup"};
  const Box book{Eigen::Vector3d(0, 0.2, 0.7), Eigen::Vector3d(0.15, 0.22, 0.92), "book"};
  MappingConfig c = everyPixelConfig();
  LabelledMap map(c);
  for (int i = 0; i < 4; ++i)
    map.integrate(
        renderBoxes({tableBox(), cup, book}, frontView(i, 0.1), i, 1000 * i, "t0", 128, 96, 106.0));
  std::stringstream tree, reg, views;
  ASSERT_TRUE(map.tree().write(tree));
  map.registry().writeTo(reg);
  map.viewHistory().writeTo(views);
  LabelledMap back(c, readLabelledOcTree(tree), InstanceRegistry::readFrom(reg),
                   ViewHistory::readFrom(views, LabelledMap::viewHistoryParams(c)));
  const auto a = map.registry().infos(false), b = back.registry().infos(false);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(instancesToJson({a[i]}), instancesToJson({b[i]}));
  }
  EXPECT_EQ(back.registry().unionFind().nextId(), map.registry().unionFind().nextId());
  EXPECT_EQ(back.viewHistory().size(), map.viewHistory().size());
  // A new object after the restart gets the next id, and the old ones keep associating.
  const Box bottle{Eigen::Vector3d(0, -0.3, 0.7), Eigen::Vector3d(0.06, -0.24, 0.9), "bottle"};
  const auto r = back.integrate(renderBoxes({tableBox(), cup, book, bottle}, frontView(5, 0.0), 5,
                                            5000, "t1", 128, 96, 106.0));
  EXPECT_EQ(r.new_instances, 1);
  EXPECT_EQ(rootsOfCategory(back.registry(), "bottle").at(0), map.registry().unionFind().nextId());
  EXPECT_EQ(rootsOfCategory(back.registry(), "cup").size(), 1u);
  EXPECT_EQ(back.registry().instance(rootsOfCategory(back.registry(), "cup")[0])->last_session,
            "t1");
}

TEST(LabelledMap, InstancesJsonHasInstanceTFieldNames) {
  InstanceInfo info;
  info.id = 4;
  info.category = "cup";
  info.state = InstanceState::kPresent;
  const std::string json = instancesToJson({info});
  for (const char* key :
       {"\"id\"", "\"category\"", "\"state\"", "\"bbox_min\"", "\"bbox_max\"", "\"voxel_count\"",
        "\"points_seen\"", "\"frames_seen\"", "\"first_seen_utime\"", "\"last_seen_utime\"",
        "\"first_session\"", "\"last_session\""})
    EXPECT_NE(json.find(key), std::string::npos) << key;
  EXPECT_NE(json.find("\"present\""), std::string::npos);
}

// An instance's JSON object reads back field for field, and a broken one names its field.
TEST(LabelledMap, InstanceJsonReadsBackAndNamesABrokenField) {
  InstanceInfo a;
  a.id = 7;
  a.category = "book";
  a.state = InstanceState::kUnverified;
  a.bbox_min = {0.1, -0.2, 0.7};
  a.bbox_max = {0.13, 0.05, 0.95};
  a.voxel_count = 41;
  a.points_seen = 1234;
  a.frames_seen = 9;
  a.first_seen_utime = 1700000000000000;
  a.last_seen_utime = 1700000009000000;
  a.first_session = "t0";
  a.last_session = "t1";
  const YAML::Node list = parseJson(instancesToJson({a}));
  ASSERT_TRUE(list.IsSequence());
  EXPECT_EQ(instancesToJson({instanceFromJson(list[0])}), instancesToJson({a}));

  auto errorOf = [](const std::string& text) {
    try {
      instanceFromJson(parseJson(text));
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string head = "{\"id\": 3, \"category\": \"cup\", ";
  EXPECT_EQ(errorOf(head + "\"state\": \"present\", \"bbox_min\": [0, 0, 0], "
                           "\"bbox_max\": [1, 1]}"),
            "'bbox_max' is not a list of 3 numbers");
  EXPECT_EQ(errorOf(head + "\"state\": \"gone\"}"), "unknown state 'gone'");
  EXPECT_EQ(errorOf("{\"category\": \"cup\"}"), "missing 'id'");
  EXPECT_NE(errorOf("{\"id\": \"seven\", \"category\": \"cup\"}").find("wrong type"),
            std::string::npos);
}

}  // namespace
}  // namespace changemon
