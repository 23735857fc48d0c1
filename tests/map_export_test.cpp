// The map export writers: PLY header and vertex data (ASCII and binary), the instance palette,
// and the top-down PNG's size, colours, boxes and scale bar.
#include <gtest/gtest.h>

#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>

#include "mapping/io/atomic_file.h"
#include "mapping/io/map_export.h"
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
