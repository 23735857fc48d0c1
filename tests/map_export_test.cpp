// The map export: PLY header and vertex data (ASCII and binary), the instance palette, the
// top-down PNG's size, colours, boxes and scale bar; the map as state sections; and
// `changemon export` from a saved state directory.
#include <gtest/gtest.h>

#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>

#include "mapping/io/atomic_file.h"
#include "mapping/io/json_reader.h"
#include "mapping/io/map_export.h"
#include "mapping/io/map_export_content.h"
#include "mapping/io/map_state.h"
#include "tests/support/test_util.h"

namespace changemon {
namespace {

std::vector<ExportPoint> threePoints() {
  return {{{0.5f, -1.25f, 2.0f}, {255, 0, 0}},
          {{1e-3f, 0.0f, 3.5f}, {0, 128, 0}},
          {{-7.0f, 8.0f, 0.125f}, kStuffGrey}};
}

TEST(MapExportPly, AsciiHeaderAndVertices) {
  test::TempDir dir;
  writePly(dir / "m.ply", threePoints(), PlyEncoding::kAscii);
  std::istringstream in(readFileBytes(dir / "m.ply"));
  std::string line;
  std::vector<std::string> header;
  while (std::getline(in, line) && line != "end_header") header.push_back(line);
  ASSERT_EQ(line, "end_header");
  EXPECT_EQ(header[0], "ply");
  EXPECT_EQ(header[1], "format ascii 1.0");
  EXPECT_NE(std::find(header.begin(), header.end(), "element vertex 3"), header.end());
  EXPECT_NE(std::find(header.begin(), header.end(), "property uchar red"), header.end());
  std::vector<std::array<double, 6>> rows;
  std::array<double, 6> r;
  while (in >> r[0] >> r[1] >> r[2] >> r[3] >> r[4] >> r[5]) rows.push_back(r);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_DOUBLE_EQ(rows[0][1], -1.25);
  EXPECT_FLOAT_EQ(static_cast<float>(rows[1][0]), 1e-3f);
  EXPECT_EQ(rows[1][4], 128);
  EXPECT_EQ(rows[2][3], kStuffGrey[0]);
}

TEST(MapExportPly, BinaryLittleEndianHasFifteenBytesPerVertex) {
  std::string ply = encodePly(threePoints(), PlyEncoding::kBinaryLittleEndian);
  const std::string end = "end_header\n";
  size_t body = ply.find(end);
  ASSERT_NE(body, std::string::npos);
  EXPECT_NE(ply.find("format binary_little_endian 1.0\n"), std::string::npos);
  EXPECT_NE(ply.find("element vertex 3\n"), std::string::npos);
  body += end.size();
  ASSERT_EQ(ply.size() - body, 3u * 15);
  float y;
  std::memcpy(&y, ply.data() + body + 4, 4);  // first vertex, y (this machine is little-endian)
  EXPECT_EQ(y, -1.25f);
  EXPECT_EQ(static_cast<uint8_t>(ply[body + 15 + 13]), 128);  // second vertex, green
}

TEST(MapExportPly, EmptyCloudIsAValidFile) {
  std::string ply = encodePly({}, PlyEncoding::kAscii);
  EXPECT_NE(ply.find("element vertex 0\n"), std::string::npos);
  EXPECT_EQ(ply.substr(ply.size() - 11), "end_header\n");
}

TEST(MapExportPly, UnwritablePathNamesIt) {
  test::TempDir dir;
  EXPECT_THROW(writePly(dir / "missing/m.ply", threePoints(), PlyEncoding::kAscii), FileError);
}

TEST(MapExportColors, PaletteIsFixedDistinctAndNeverStuffGrey) {
  EXPECT_EQ(instanceColor(0), kStuffGrey);
  EXPECT_EQ(instanceColor(-3), kStuffGrey);
  std::set<Rgb> seen;
  for (int64_t id = 1; id <= 60; ++id) {
    EXPECT_NE(instanceColor(id), kStuffGrey);
    EXPECT_EQ(instanceColor(id), instanceColor(id));
    seen.insert(instanceColor(id));
  }
  EXPECT_GE(seen.size(), 15u);
  EXPECT_NE(changeStateColor(1), changeStateColor(2));
  EXPECT_NE(changeStateColor(2), changeStateColor(3));
}

cv::Vec3b bgrOf(const Rgb& c) { return cv::Vec3b(c[2], c[1], c[0]); }

// Binary-exact geometry (multiples of 1/128 m) so the expected image size is exact:
// x 0..2 m, y 0..1 m, z (up) 0..0.5 m, voxel 1/32 m, 1/128 m per pixel, 40 px margin.
TEST(MapExportTopDown, SizeColoursBoxAndScaleBar) {
  test::TempDir dir;
  const Rgb red{230, 20, 20}, blue{20, 20, 230};
  std::vector<ExportPoint> pts;
  for (float x = 0; x <= 2.0f; x += 0.03125f) pts.push_back({{x, 0.0f, 0.0f}, kStuffGrey});
  pts.push_back({{0.0f, 1.0f, 0.0f}, kStuffGrey});
  pts.push_back({{1.0f, 0.5f, 0.5f}, kStuffGrey});  // a table top ...
  pts.push_back({{1.0f, 0.5f, 0.25f}, red});        // ... over an object below it
  pts.push_back({{0.5f, 0.75f, 0.0f}, blue});
  std::vector<ExportBox> boxes = {{7, "7 book", {1.5, 0.25, 0.0}, {1.75, 0.5, 0.1}, blue}};
  TopDownOptions opt;
  opt.up_axis = -1;  // z has the least extent
  opt.voxel_size = 0.03125;
  opt.metres_per_pixel = 1.0 / 128;
  opt.margin_pixels = 40;
  TopDownInfo info = writeTopDownPng(dir / "top.png", pts, boxes, opt);
  EXPECT_EQ(info.up_axis, 2);
  EXPECT_EQ(info.width, 260 + 80);               // (2 + 1/32) m * 128 px/m + margins
  EXPECT_EQ(info.height, 132 + 80);              // (1 + 1/32) m * 128 px/m + margins
  EXPECT_DOUBLE_EQ(info.scale_bar_metres, 0.5);  // the nice length under a quarter of 2 m

  cv::Mat img = cv::imread(dir / "top.png", cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, info.width);
  EXPECT_EQ(img.rows, info.height);
  // Pixel of world (x, y): column 40 + (x + 1/64) * 128, row 40 + 131 - (y + 1/64) * 128.
  auto at = [&](double x, double y) {
    int c = 40 + static_cast<int>((x + 1.0 / 64) * 128);
    int r = 40 + 131 - static_cast<int>((y + 1.0 / 64) * 128);
    return img.at<cv::Vec3b>(r, c);
  };
  EXPECT_EQ(at(1.0, 0.5), bgrOf(red));  // the instance wins over the higher stuff
  EXPECT_EQ(at(0.5, 0.75), bgrOf(blue));
  cv::Vec3b floor = at(1.25, 0.0);
  EXPECT_EQ(floor[0], floor[1]);                      // stuff is grey ...
  EXPECT_LT(floor[0], 255);                           // ... not background
  EXPECT_EQ(at(1.5, 0.9), cv::Vec3b(255, 255, 255));  // nothing there
  // The box's bottom edge (y = 0.25) runs in the box colour.
  int box_row = 40 + 131 - static_cast<int>((0.25 + 1.0 / 64) * 128);
  int box_col = 40 + static_cast<int>((1.625 + 1.0 / 64) * 128);
  EXPECT_EQ(img.at<cv::Vec3b>(box_row, box_col), bgrOf(blue));
  // The scale bar: black from the left margin, 64 px (0.5 m) long, in the bottom margin.
  int bar_row = info.height - 20;
  EXPECT_EQ(img.at<cv::Vec3b>(bar_row, 40 + 32), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(img.at<cv::Vec3b>(bar_row, 40 + 63), cv::Vec3b(0, 0, 0));
}

TEST(MapExportTopDown, UpAxisAutoAndExplicit) {
  test::TempDir dir;
  std::vector<ExportPoint> pts = {{{0, 0, 0}, kStuffGrey}, {{4, 0.5f, 3}, kStuffGrey}};
  EXPECT_EQ(writeTopDownPng(dir / "a.png", pts, {}, TopDownOptions{}).up_axis, 1);
  TopDownOptions z;
  z.up_axis = 2;
  TopDownInfo info = writeTopDownPng(dir / "b.png", pts, {}, z);
  EXPECT_EQ(info.up_axis, 2);
  EXPECT_GT(info.width, info.height);  // x (4 m) across, y (0.5 m) up the image
}

TEST(MapExportTopDown, LargeMapsAreScaledDownToTheLimit) {
  test::TempDir dir;
  std::vector<ExportPoint> pts = {{{0, 0, 0}, kStuffGrey}, {{100, 50, 1}, kStuffGrey}};
  TopDownOptions opt;
  opt.max_pixels = 1000;
  TopDownInfo info = writeTopDownPng(dir / "big.png", pts, {}, opt);
  EXPECT_LE(info.width, 1000 + 2 * opt.margin_pixels);
  EXPECT_GT(info.metres_per_pixel, 0.09);
  cv::Mat img = cv::imread(dir / "big.png");
  EXPECT_EQ(img.cols, info.width);
}

TEST(MapExportTopDown, EmptyMapStillGivesAnImage) {
  test::TempDir dir;
  TopDownInfo info = writeTopDownPng(dir / "e.png", {}, {}, TopDownOptions{});
  EXPECT_GT(info.width, 0);
  EXPECT_FALSE(cv::imread(dir / "e.png").empty());
}

}  // namespace
}  // namespace changemon

// ---------------------------------------------------------------------------------------------
// From a saved state to the files: a small map (a floor of stuff, a confirmed book, a tentative
// cup) through MapState, StateStore and `changemon export`.

#include "mapping/io/json_reader.h"
#include "mapping/io/map_export_content.h"
#include "mapping/io/map_state.h"

namespace changemon {
namespace {

struct SmallMap {
  std::unique_ptr<LabelledOcTree> tree = std::make_unique<LabelledOcTree>(0.05);
  std::unique_ptr<InstanceRegistry> registry;
  uint32_t book = 0, cup = 0;
  size_t occupied = 0;

  SmallMap() {
    RegistryParams params;
    params.n_discard = 10;
    params.min_frames = 2;
    registry = std::make_unique<InstanceRegistry>(0.05, params);
    const uint16_t floor_class = registry->categoryId("floor", false);
    const uint16_t book_class = registry->categoryId("book", true);
    const uint16_t cup_class = registry->categoryId("cup", true);
    book = registry->createInstance(book_class, 1000, "t1");
    cup = registry->createInstance(cup_class, 1000, "t1");
    auto put = [&](double x, double y, double z, uint16_t cls, uint32_t inst) {
      octomap::OcTreeKey key = tree->coordToKey(x, y, z);
      LabelledOcTreeNode* n = tree->updateNode(key, true);
      n->setLabel(cls, inst, 4);
      if (inst) registry->assignVoxel(key, inst);
      ++occupied;
    };
    for (int i = 0; i < 20; ++i)
      for (int j = 0; j < 20; ++j) put(0.025 + 0.05 * i, 0.025 + 0.05 * j, 0.025, floor_class, 0);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 2; ++j)
        for (int k = 0; k < 4; ++k)
          put(0.325 + 0.05 * i, 0.525 + 0.05 * j, 0.075 + 0.05 * k, book_class, book);
    put(0.825, 0.125, 0.075, cup_class, cup);
    registry->recordObservation(book, 1, 50, 50, 2000, "t1");
    registry->recordObservation(book, 2, 50, 50, 3000, "t1");
    registry->recordObservation(cup, 2, 3, 3, 3000, "t1");
  }
};

TEST(MapState, RoundTripsTreeAndRegistryThroughASnapshot) {
  SmallMap m;
  StateMeta meta;
  meta.next_instance_id = 3;
  StateSnapshot snap = mapStateSnapshot(*m.tree, *m.registry, meta, {{"view_history", "vh"}});
  EXPECT_TRUE(snap.sections.count(kTreeSection));
  EXPECT_TRUE(snap.sections.count(kRegistrySection));
  MapState back = restoreMapState(StateStore::decode(StateStore::encode(snap)));
  EXPECT_EQ(back.tree->getNumLeafNodes(), m.tree->getNumLeafNodes());
  EXPECT_EQ(back.registry->confirmedCount(), 1u);
  EXPECT_EQ(back.registry->info(m.book).voxel_count, 24);
  EXPECT_EQ(back.extra_sections.at("view_history"), "vh");
  EXPECT_EQ(back.meta.next_instance_id, 3);

  StateSnapshot broken = snap;
  broken.sections.erase(kRegistrySection);
  try {
    restoreMapState(broken);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("registry"), std::string::npos);
  }
  broken = snap;
  broken.sections[kTreeSection] = "not an octree";
  try {
    restoreMapState(broken);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("section 'tree'"), std::string::npos) << e.what();
  }
}

TEST(MapState, RoundTripsAWholeLabelledMap) {
  MappingConfig config;
  config.resolution = 0.05;
  LabelledMap map(config);
  const uint16_t cls = map.registry().categoryId("book", true);
  const uint32_t id = map.registry().createInstance(cls, 5, "t1");
  octomap::OcTreeKey key = map.tree().coordToKey(0.1, 0.2, 0.3);
  map.tree().updateNode(key, true)->setLabel(cls, id, 3);
  map.registry().assignVoxel(key, id);
  StateMeta meta;
  meta.last_event_seq = 9;
  StateSnapshot snap = labelledMapSnapshot(map, meta);
  EXPECT_EQ(snap.meta.next_instance_id, 2);  // from the registry, not the caller
  EXPECT_TRUE(snap.sections.count("view_history"));

  std::unique_ptr<LabelledMap> back = restoreLabelledMap(config, snap);
  EXPECT_EQ(back->registry().instanceAt(key), id);
  const LabelledOcTreeNode* node = back->tree().search(key);
  ASSERT_NE(node, nullptr);
  EXPECT_EQ(node->instance(), id);
  EXPECT_EQ(back->registry().createInstance(cls, 6, "t1"), 2u);  // ids continue

  MappingConfig other = config;
  other.resolution = 0.02;
  try {
    restoreLabelledMap(other, snap);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("resolution"), std::string::npos) << e.what();
  }
  snap.sections["view_history"] = "junk";
  EXPECT_THROW(restoreLabelledMap(config, snap), std::runtime_error);
}

TEST(MapExportContent, ColoursByInstanceAndStateAndListsConfirmedOnly) {
  SmallMap m;
  ExportContent c = collectExportContent(*m.tree, *m.registry, ExportColoring::kInstance, false);
  EXPECT_EQ(c.points.size(), m.occupied);
  size_t book_coloured = 0, grey = 0;
  for (const auto& p : c.points) {
    book_coloured += p.rgb == instanceColor(m.book);
    grey += p.rgb == kStuffGrey;
  }
  EXPECT_EQ(book_coloured, 24u);
  EXPECT_EQ(grey, 400u + 1u);  // floor and the tentative cup
  ASSERT_EQ(c.instances.size(), 1u);
  EXPECT_EQ(c.instances[0].id, m.book);
  ASSERT_EQ(c.boxes.size(), 1u);
  EXPECT_NEAR(c.boxes[0].bbox_min[0], 0.30, 1e-9);
  EXPECT_NEAR(c.boxes[0].bbox_max[2], 0.25, 1e-9);

  m.registry->setState(m.book, InstanceState::kRemoved);
  ExportContent s = collectExportContent(*m.tree, *m.registry, ExportColoring::kChangeState, true);
  size_t red = 0;
  for (const auto& p : s.points) red += p.rgb == changeStateColor(2);
  EXPECT_EQ(red, 24u);
  EXPECT_EQ(s.instances.size(), 2u);  // with the tentative cup
}

TEST(ExportCommand, WritesPlyJsonAndPngAndFallsBackPastADamagedGeneration) {
  test::TempDir dir;
  SmallMap m;
  StateStore store(dir / "state");
  ASSERT_TRUE(store.save(mapStateSnapshot(*m.tree, *m.registry, StateMeta{})).ok);
  ASSERT_TRUE(store.save(mapStateSnapshot(*m.tree, *m.registry, StateMeta{})).ok);

  const std::string cmd = std::string(CHANGEMON_BIN) + " export --state " + dir / "state" +
                          " --out " + dir / "out" + " --ply ascii --up z";
  test::CommandResult r = test::runCommand(cmd);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("state-2.chm"), std::string::npos) << r.output;

  // map.ply: one vertex per occupied voxel.
  std::istringstream ply(readFileBytes(dir / "out/map.ply"));
  std::string line;
  size_t declared = 0, rows = 0;
  bool in_body = false;
  while (std::getline(ply, line)) {
    if (in_body) {
      rows += !line.empty();
    } else if (line.rfind("element vertex ", 0) == 0) {
      declared = std::stoul(line.substr(15));
    } else if (line == "end_header") {
      in_body = true;
    }
  }
  EXPECT_EQ(declared, m.occupied);
  EXPECT_EQ(rows, m.occupied);

  // instances.json: instance_t's field names, exactly.
  YAML::Node list = loadJsonFile(dir / "out/instances.json");
  ASSERT_TRUE(list.IsSequence());
  ASSERT_EQ(list.size(), 1u);
  std::set<std::string> keys;
  for (const auto& kv : list[0]) keys.insert(kv.first.as<std::string>());
  EXPECT_EQ(keys,
            (std::set<std::string>{"id", "category", "state", "bbox_min", "bbox_max", "voxel_count",
                                   "points_seen", "frames_seen", "first_seen_utime",
                                   "last_seen_utime", "first_session", "last_session"}));
  EXPECT_EQ(list[0]["id"].as<int64_t>(), m.book);
  EXPECT_EQ(list[0]["category"].as<std::string>(), "book");
  EXPECT_EQ(list[0]["voxel_count"].as<int>(), 24);

  // topdown.png: 1 m x 1 m of floor at 1 cm per pixel plus 40 px margins.
  cv::Mat png = cv::imread(dir / "out/topdown.png");
  ASSERT_FALSE(png.empty());
  EXPECT_NEAR(png.cols, 180, 1);
  EXPECT_NEAR(png.rows, 180, 1);

  // Damage the newest generation: the export reports it and uses generation 1.
  std::string bytes = readFileBytes(store.pathFor(2));
  bytes[bytes.size() / 2] ^= 1;
  writeFileAtomic(store.pathFor(2), bytes);
  r = test::runCommand(cmd);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("skipped " + store.pathFor(2) + ": payload checksum mismatch"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("generation 1"), std::string::npos) << r.output;
}

TEST(ExportCommand, MissingStateAndBadOptionsAreErrors) {
  test::TempDir dir;
  test::CommandResult r = test::runCommand(std::string(CHANGEMON_BIN) + " export --state " +
                                           dir / "none" + " --out " + dir / "out");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("no valid state snapshot in " + dir / "none"), std::string::npos)
      << r.output;
  r = test::runCommand(std::string(CHANGEMON_BIN) + " export --state " + dir.path() +
                       " --color rainbow");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--color"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace changemon
