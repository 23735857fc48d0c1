// ground_truth.json: round trip of every field, and errors that name the file and the field.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "mapping/simulation/ground_truth.h"

namespace changemon {
namespace {

GroundTruth sampleGroundTruth() {
  GroundTruth gt;
  gt.scene = "office-seed7";
  gt.preset = "office";
  gt.seed = 18446744073709551615ull;  // largest seed: survives the int64 JSON form
  gt.sessions = {{"t0", 1000000, 33333, 300}, {"t1", 90000000, 16667, 250}};
  GroundTruthObject book;
  book.gt_id = 3;
  book.category = "book";
  book.monitored = true;
  book.bbox_min = {0.1, -0.25, 0.7};
  book.bbox_max = {0.125, 0.05, 0.95};
  book.present_in = {"t0", "t1"};
  book.change = "no_change";
  book.visible_fraction = {{"t0", 0.75}, {"t1", 0.05}};
  book.first_observed_utime = {{"t0", 1033333}, {"t1", 90500000}};
  book.first_observed_frame = {{"t0", 1}, {"t1", 30}};
  GroundTruthObject cup = book;
  cup.gt_id = 4;
  cup.category = "cup";
  cup.present_in = {"t0", "t1"};
  cup.change = "moved";
  cup.moved_to_min = Eigen::Vector3d(1, 2, 0.75);
  cup.moved_to_max = Eigen::Vector3d(1.0625, 2.0625, 0.875);
  cup.moved_in = "t1";
  cup.moved_to_visible_fraction = {{"t0", 0.375}, {"t1", 0.625}};
  cup.moved_to_first_observed_utime = {{"t1", 90250000}};
  cup.moved_to_first_observed_frame = {{"t1", 15}};
  GroundTruthObject wall;
  wall.gt_id = 9;
  wall.category = "wall";
  wall.monitored = false;
  wall.is_thing = false;
  wall.bbox_max = {4, 0.1, 2.5};
  wall.present_in = {"t0"};
  wall.change = "removed";
  gt.objects = {book, cup, wall};
  return gt;
}

std::string writeTemp(const std::string& name, const std::string& text) {
  std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

std::string errorOf(const std::string& json) {
  try {
    loadGroundTruth(writeTemp("gt.json", json));
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(GroundTruth, RoundTripsEveryField) {
  const GroundTruth gt = sampleGroundTruth();
  const std::string path = ::testing::TempDir() + "roundtrip_gt.json";
  saveGroundTruth(gt, path);
  const GroundTruth back = loadGroundTruth(path);
  EXPECT_EQ(back.scene, gt.scene);
  EXPECT_EQ(back.preset, gt.preset);
  EXPECT_EQ(back.seed, gt.seed);
  ASSERT_EQ(back.sessions.size(), 2u);
  EXPECT_EQ(back.sessions[1].session_id, "t1");
  EXPECT_EQ(back.sessions[1].first_utime, 90000000);
  EXPECT_EQ(back.sessions[1].frame_period_us, 16667);
  EXPECT_EQ(back.sessions[1].frame_count, 250);
  ASSERT_EQ(back.objects.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    const auto& a = gt.objects[i];
    const auto& b = back.objects[i];
    EXPECT_EQ(b.gt_id, a.gt_id);
    EXPECT_EQ(b.category, a.category);
    EXPECT_EQ(b.monitored, a.monitored);
    EXPECT_EQ(b.is_thing, a.is_thing);
    EXPECT_EQ(b.bbox_min, a.bbox_min);
    EXPECT_EQ(b.bbox_max, a.bbox_max);
    EXPECT_EQ(b.present_in, a.present_in);
    EXPECT_EQ(b.change, a.change);
    EXPECT_EQ(b.moved_to_min.has_value(), a.moved_to_min.has_value());
    if (a.moved_to_min) {
      EXPECT_EQ(*b.moved_to_min, *a.moved_to_min);
      EXPECT_EQ(*b.moved_to_max, *a.moved_to_max);
    }
    EXPECT_EQ(b.moved_in, a.moved_in);
    EXPECT_EQ(b.visible_fraction, a.visible_fraction);
    EXPECT_EQ(b.first_observed_utime, a.first_observed_utime);
    EXPECT_EQ(b.first_observed_frame, a.first_observed_frame);
    EXPECT_EQ(b.moved_to_visible_fraction, a.moved_to_visible_fraction);
    EXPECT_EQ(b.moved_to_first_observed_utime, a.moved_to_first_observed_utime);
    EXPECT_EQ(b.moved_to_first_observed_frame, a.moved_to_first_observed_frame);
  }
  EXPECT_EQ(back.objects[1].moved_to_visible_fraction.at("t1"), 0.625);
  // Writing is deterministic: the same ground truth gives the same bytes.
  EXPECT_EQ(groundTruthToJson(back), groundTruthToJson(gt));
  // moved_to appears only for the moved object.
  const std::string text = groundTruthToJson(gt);
  EXPECT_EQ(text.find("moved_to"), text.rfind("moved_to"));
}

TEST(GroundTruth, ErrorsNameFileAndField) {
  std::string text = groundTruthToJson(sampleGroundTruth());
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    size_t at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return t.replace(at, from.size(), to);
  };
  // The third object's bbox_min ("objects[2]") with two numbers.
  std::string bad_box = text;
  size_t wall = bad_box.find("\"wall\"");
  size_t box = bad_box.find("\"bbox_min\"", wall);
  size_t end = bad_box.find(']', box);
  bad_box.replace(box, end - box + 1, "\"bbox_min\": [0, 0]");
  std::string e = errorOf(bad_box);
  EXPECT_NE(e.find("gt.json: objects[2].bbox_min: expected 3 numbers"), std::string::npos) << e;

  e = errorOf(replaced("\"scene\": \"office-seed7\",", ""));
  EXPECT_NE(e.find("gt.json: scene: missing"), std::string::npos) << e;
  e = errorOf(replaced("\"change\": \"no_change\"", "\"change\": \"gone\""));
  EXPECT_NE(e.find("objects[0].change: expected no_change"), std::string::npos) << e;
  e = errorOf(replaced("\"gt_id\": 3", "\"gt_id\": \"3\""));
  EXPECT_NE(e.find("objects[0].gt_id: expected a 32-bit integer"), std::string::npos) << e;
  e = errorOf(replaced("\"t1\": 0.05", "\"t7\": 0.05"));
  EXPECT_NE(e.find("objects[0].visible_fraction.t7: unknown session"), std::string::npos) << e;
  e = errorOf(replaced("\"t1\": 0.05", "\"t1\": 1.5"));
  EXPECT_NE(e.find("objects[0].visible_fraction.t1: expected a fraction"), std::string::npos) << e;
  e = errorOf(replaced("\"frame_count\": 250", "\"frame_count\": 2.5"));
  EXPECT_NE(e.find("sessions[1].frame_count: expected a 32-bit integer"), std::string::npos) << e;
  e = errorOf(replaced("\"moved_to\"", "\"moved_away\""));
  EXPECT_NE(e.find("objects[1].moved_to: missing (change is moved)"), std::string::npos) << e;
  e = errorOf(replaced("\"t1\": 0.625", "\"t1\": -0.5"));
  EXPECT_NE(e.find("objects[1].moved_to.visible_fraction.t1: expected a fraction"),
            std::string::npos)
      << e;
  e = errorOf(replaced("\"t1\": 15", "\"t1\": \"x\""));
  EXPECT_NE(e.find("objects[1].moved_to.first_observed_frame.t1: expected a 32-bit integer"),
            std::string::npos)
      << e;
  e = errorOf(replaced("\"moved_in\": \"t1\"", "\"moved_in\": \"t9\""));
  EXPECT_NE(e.find("objects[1].moved_in: 't9' is not in present_in"), std::string::npos) << e;
  e = errorOf("{\"scene\": \"x\", \"sessions\": [");
  EXPECT_NE(e.find("gt.json:1: not valid JSON"), std::string::npos) << e;
  e = errorOf("[1, 2]");
  EXPECT_NE(e.find("gt.json: document: expected an object"), std::string::npos) << e;
  try {
    saveGroundTruth(sampleGroundTruth(), ::testing::TempDir() + "no-such-dir/gt.json");
    ADD_FAILURE() << "no error for an unwritable path";
  } catch (const std::runtime_error& err) {
    EXPECT_NE(std::string(err.what()).find("no-such-dir/gt.json"), std::string::npos) << err.what();
  }
  try {
    loadGroundTruth(::testing::TempDir() + "does-not-exist.json");
    ADD_FAILURE() << "no error for a missing file";
  } catch (const std::runtime_error& err) {
    EXPECT_NE(std::string(err.what()).find("does-not-exist.json: cannot open"), std::string::npos);
  }
}

}  // namespace
}  // namespace changemon
