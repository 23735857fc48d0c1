#include "mapping/core/view_history.h"

#include <gtest/gtest.h>

#include <sstream>

#include "mapping/io/binary_stream.h"
#include "tests/support/box_frames.h"

namespace changemon {
namespace {

using test::Box;
using test::lookAt;
using test::renderBoxes;

// A wall 2 m in front of a camera at the origin looking along +x.
DecodedFrame wallFrame(int64_t seq, int64_t utime, const std::string& session = "t0",
                       const Eigen::Vector3d& eye = Eigen::Vector3d(0, 0, 1)) {
  const std::vector<Box> boxes = {{Eigen::Vector3d(eye.x() + 2.0, -5, -5),
                                   Eigen::Vector3d(eye.x() + 2.1, 5, 5), "wall", false}};
  return renderBoxes(boxes, lookAt(eye, eye + Eigen::Vector3d(1, 0, 0)), seq, utime, session);
}

TEST(ViewHistory, SortsPointsIntoEmptyOccupiedOccludedUnobserved) {
  ViewHistory h;
  h.addKeyframe(wallFrame(1, 1000));
  ASSERT_EQ(h.size(), 1u);
  const auto empty = h.query(Eigen::Vector3d(1.0, 0.1, 1.0));
  EXPECT_EQ(empty.empty, 1);
  const auto occupied = h.query(Eigen::Vector3d(2.0, 0.0, 1.2));
  EXPECT_EQ(occupied.occupied, 1);
  const auto occluded = h.query(Eigen::Vector3d(3.0, 0.0, 1.0));
  EXPECT_EQ(occluded.occluded, 1);
  const auto outside = h.query(Eigen::Vector3d(1.0, 3.0, 1.0));  // far outside the view cone
  EXPECT_EQ(outside.unobserved, 1);
  const auto behind = h.query(Eigen::Vector3d(-1.0, 0.0, 1.0));
  EXPECT_EQ(behind.unobserved, 1);
  // Just in front of the surface, within the margin: not "seen empty".
  const auto near_surface = h.query(Eigen::Vector3d(1.98, 0.0, 1.0));
  EXPECT_EQ(near_surface.empty, 0);
}

TEST(ViewHistory, InvalidOrLowConfidenceDepthIsNotObserved) {
  DecodedFrame f = wallFrame(1, 1000);
  std::fill(f.confidence.begin(), f.confidence.end(), kConfidenceLow);
  ViewHistory h;
  h.addKeyframe(f);
  EXPECT_EQ(h.query(Eigen::Vector3d(1.0, 0.0, 1.0)).unobserved, 1);
  DecodedFrame g = wallFrame(2, 2000);
  std::fill(g.depth_m.begin(), g.depth_m.end(), 0.f);
  h.addKeyframe(g);
  EXPECT_EQ(h.query(Eigen::Vector3d(1.0, 0.0, 1.0)).unobserved, 2);
}

TEST(ViewHistory, MinPoolingIsConservativeAtDepthEdges) {
  // A thin pole 1 m away in front of the wall: cells that contain the pole's edge have a
  // minimum depth of 1 m, so a point at 1.5 m just beside the pole is not claimed "empty".
  const Eigen::Vector3d eye(0, 0, 1);
  const std::vector<Box> boxes = {
      {Eigen::Vector3d(2.0, -5, -5), Eigen::Vector3d(2.1, 5, 5), "wall", false},
      {Eigen::Vector3d(1.0, -0.01, -5), Eigen::Vector3d(1.02, 0.01, 5), "pole", false}};
  ViewHistory h;
  h.addKeyframe(renderBoxes(boxes, lookAt(eye, eye + Eigen::Vector3d(1, 0, 0)), 1, 1));
  const auto beside = h.query(Eigen::Vector3d(1.5, 0.02, 1.0));
  EXPECT_EQ(beside.empty, 0);
  const auto far_side = h.query(Eigen::Vector3d(1.5, 0.4, 1.0));
  EXPECT_EQ(far_side.empty, 1);
}

TEST(ViewHistory, FiltersByTimeAndSession) {
  ViewHistory h;
  h.addKeyframe(wallFrame(1, 1000, "t0"));
  h.addKeyframe(wallFrame(2, 2000, "t1"));
  const Eigen::Vector3d p(1.0, 0.0, 1.0);
  EXPECT_EQ(h.query(p).empty, 2);
  ViewQuery before;
  before.max_utime = 1500;
  EXPECT_EQ(h.query(p, before).empty, 1);
  ViewQuery only_t1;
  only_t1.only_session = "t1";
  EXPECT_EQ(h.query(p, only_t1).empty, 1);
  ViewQuery not_t1;
  not_t1.exclude_session = "t1";
  EXPECT_EQ(h.query(p, not_t1).empty, 1);
  ViewQuery unknown;
  unknown.only_session = "t9";
  EXPECT_EQ(h.query(p, unknown).empty, 0);
}

TEST(ViewHistory, KeyframesWhenMovedTurnedOrAfterInterval) {
  ViewHistoryParams params;
  params.max_interval_frames = 5;
  ViewHistory h(params);
  EXPECT_TRUE(h.observe(wallFrame(1, 1)));
  for (int i = 2; i <= 5; ++i) EXPECT_FALSE(h.observe(wallFrame(i, i)));
  EXPECT_TRUE(h.observe(wallFrame(6, 6)));  // fifth frame since the last keyframe
  EXPECT_TRUE(h.observe(wallFrame(7, 7, "t0", Eigen::Vector3d(0, 0.3, 1))));  // moved 30 cm
  EXPECT_FALSE(h.observe(wallFrame(8, 8, "t0", Eigen::Vector3d(0, 0.35, 1))));
  EXPECT_TRUE(h.observe(wallFrame(9, 9, "t1", Eigen::Vector3d(0, 0.35, 1))));  // new session
  EXPECT_EQ(h.size(), 4u);
}

// A rig's frame walking along +y, 2 cm a frame: alone, it makes a keyframe every 8 frames.
DecodedFrame rigFrame(const std::string& rig, const std::string& session, int step, double y0) {
  DecodedFrame f = wallFrame(step, 1000 * step, session, Eigen::Vector3d(0, y0 + 0.02 * step, 1));
  f.rig_id = rig;
  return f;
}

// Which of the frames `h` took as keyframes, one character a frame.
std::string keyframesTaken(ViewHistory& h, const std::vector<DecodedFrame>& frames) {
  std::string taken;
  for (const auto& f : frames) taken += h.observe(f) ? 'K' : '.';
  return taken;
}

TEST(ViewHistory, EachRigIsComparedWithItsOwnLastKeyframe) {
  // Rig a walks 40 frames in one session; rig b walks 40 at another place and starts a new
  // session at its 25th frame. On one bus, b's frames lie between a's.
  std::vector<DecodedFrame> a, b, both;
  for (int i = 1; i <= 40; ++i) {
    a.push_back(rigFrame("a", "a1", i, 0.0));
    b.push_back(rigFrame("b", i < 25 ? "b1" : "b2", i, 3.0));
  }
  ViewHistory alone_a, alone_b;
  const std::string taken_a = keyframesTaken(alone_a, a), taken_b = keyframesTaken(alone_b, b);
  ASSERT_EQ(taken_a, "K.......K.......K.......K.......K.......");
  ASSERT_EQ(taken_b.substr(24, 1), "K");  // its new session
  std::string expected;
  for (size_t i = 0; i < a.size(); ++i) {
    both.push_back(b[i]);
    both.push_back(a[i]);
    expected += std::string(1, taken_b[i]) + taken_a[i];
  }
  // The same keyframes as each rig alone: one rig's frame is no "session change" or "move" of
  // the other's.
  ViewHistory h;
  const std::string taken = keyframesTaken(h, both);
  EXPECT_EQ(taken, expected);
  EXPECT_EQ(h.size(), alone_a.size() + alone_b.size());
  // A save and restore between any two frames changes no decision.
  for (size_t cut : {size_t(1), size_t(25), size_t(50)}) {
    ViewHistory first;
    const std::vector<DecodedFrame> head(both.begin(), both.begin() + long(cut)),
        tail(both.begin() + long(cut), both.end());
    const std::string before = keyframesTaken(first, head);
    std::stringstream ss;
    first.writeTo(ss);
    ViewHistory back = ViewHistory::readFrom(ss);
    EXPECT_EQ(before + keyframesTaken(back, tail), expected) << "restored after " << cut;
  }
}

// The bytes of `h`, which one rig `rig` fed and no version 3 history was loaded into, as
// version 3 wrote them: one last keyframe for the bus, before the evictions.
std::string asVersion3(const ViewHistory& h, const std::string& rig, const std::string& session) {
  std::stringstream ss;
  h.writeTo(ss);
  std::string bytes = ss.str();
  bytes[4] = 3;
  const size_t last_size = 128 + (4 + session.size()) + 4;  // pose, session, frames since
  const size_t tail_size = 8 + 4 + (4 + rig.size()) + last_size + 1;
  const std::string tail = bytes.substr(bytes.size() - tail_size);
  const std::string evictions = tail.substr(0, 8);
  const std::string last = tail.substr(8 + 4 + 4 + rig.size(), last_size);
  return bytes.substr(0, bytes.size() - tail_size) + std::string(1, '\1') + last + evictions;
}

TEST(ViewHistory, AVersion3HistorysLastKeyframeGoesToTheFirstRigAndBadRigsAreNamed) {
  std::vector<DecodedFrame> frames;
  for (int i = 1; i <= 30; ++i) frames.push_back(rigFrame("a", "a1", i, 0.0));
  ViewHistory whole;
  const std::string expected = keyframesTaken(whole, frames);
  ViewHistory first;
  const std::string before =
      keyframesTaken(first, std::vector<DecodedFrame>(frames.begin(), frames.begin() + 12));
  const std::vector<DecodedFrame> rest(frames.begin() + 12, frames.end());
  // Loaded from version 3, and also saved again (version 4) before any frame came.
  std::stringstream v3(asVersion3(first, "a", "a1"));
  ViewHistory old = ViewHistory::readFrom(v3);
  std::stringstream again;
  old.writeTo(again);
  ViewHistory resaved = ViewHistory::readFrom(again);
  EXPECT_EQ(before + keyframesTaken(old, rest), expected);
  EXPECT_EQ(before + keyframesTaken(resaved, rest), expected);
  EXPECT_EQ(old.size(), whole.size());

  // Bad rig tables are named: an implausible count, a rig listed twice, a bad unnamed flag.
  ViewHistory two;
  two.observe(rigFrame("a", "a1", 1, 0.0));
  std::stringstream ss;
  two.writeTo(ss);
  const std::string bytes = ss.str();
  const size_t entry = (4 + 1) + 128 + (4 + 2) + 4;  // rig "a", pose, session "a1", frames
  const size_t count_at = bytes.size() - 1 - entry - 4;
  auto rejection = [](const std::string& b) {
    std::stringstream in(b);
    try {
      ViewHistory::readFrom(in);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  std::string many = bytes;
  many[count_at + 1] = 0x20;  // 8193 rigs
  EXPECT_NE(rejection(many).find("rig count: implausible 8193"), std::string::npos)
      << rejection(many);
  std::string twice = bytes.substr(0, count_at) + std::string("\2\0\0\0", 4) +
                      bytes.substr(count_at + 4, entry) + bytes.substr(count_at + 4);
  EXPECT_NE(rejection(twice).find("rig 'a': listed twice"), std::string::npos) << rejection(twice);
  // The flag of a version 3 history's last keyframe that no rig took is 0 or 1.
  std::string flag = bytes;
  ASSERT_EQ(flag.back(), 0);
  flag.back() = 2;
  EXPECT_NE(rejection(flag).find("unnamed rig: bad flag"), std::string::npos) << rejection(flag);
}

TEST(ViewHistory, EvictionKeepsOtherPlacesAndOlderSessions) {
  ViewHistoryParams params;
  params.capacity = 10;
  ViewHistory h(params);
  int64_t t = 0;
  auto add = [&](const std::string& session, const Eigen::Vector3d& eye) {
    ++t;
    h.addKeyframe(wallFrame(t, 100 * t, session, eye));
  };
  const Eigen::Vector3d place_a(0, 0, 1), place_b(0, 3, 1);
  for (int i = 0; i < 3; ++i) add("t0", place_a);
  for (int i = 0; i < 2; ++i) add("t0", place_b);
  for (int i = 0; i < 30; ++i) add("t1", place_a);
  EXPECT_EQ(h.size(), 10u);
  EXPECT_EQ(h.evictions(), 25);
  int a_t0 = 0, b = 0;
  for (const auto& k : h.keyframes()) {
    if (k.position.y() > 1.0) ++b;
    if (k.position.y() < 1.0 && h.sessionName(k.session) == "t0") ++a_t0;
  }
  EXPECT_EQ(b, 2);
  EXPECT_EQ(a_t0, 3);
  EXPECT_GT(h.bytes(), 10u * 2u * 16u * 12u * 2u);
}

TEST(ViewHistory, CellsKeepTheClassTheirPixelsAgreeOnThingsApartFromStuff) {
  // Left half of the image a "table" (stuff) at 2 m, right half a "cup" (a thing) at 2 m.
  const Eigen::Vector3d eye(0, 0, 1);
  const std::vector<Box> boxes = {
      {Eigen::Vector3d(2.0, 0.0, -5), Eigen::Vector3d(2.1, 5, 5), "table", false},
      {Eigen::Vector3d(2.0, -5, -5), Eigen::Vector3d(2.1, 0.0, 5), "cup", true}};
  ViewHistory h;
  h.addKeyframe(renderBoxes(boxes, lookAt(eye, eye + Eigen::Vector3d(1, 0, 0)), 1, 1000, "t0"));
  ViewQuery as_cup, as_table;
  as_cup.category = "cup";
  as_table.category = "table";
  const Eigen::Vector3d on_table(2.0, 0.4, 1.0), on_cup(2.0, -0.4, 1.0);
  const auto t = h.query(on_table, as_cup);
  EXPECT_EQ(t.occupied, 1);
  EXPECT_EQ(t.other_class, 1);  // the table was there, not a cup
  EXPECT_EQ(t.own_class, 0);
  EXPECT_EQ(h.query(on_table, as_table).own_class, 1);
  // A thing's surface is counted apart from stuff: the cup's, or another thing's.
  const auto c = h.query(on_cup, as_table);
  EXPECT_EQ(c.occupied, 1);
  EXPECT_EQ(c.own_class + c.other_class, 0);
  EXPECT_EQ(c.other_thing, 1);
  EXPECT_EQ(h.query(on_cup, as_cup).own_thing, 1);
  EXPECT_EQ(h.query(on_cup, as_cup).other_thing + t.own_thing + t.other_thing, 0);
  ViewQuery as_phone;  // a category the keyframes never saw: the table is another class
  as_phone.category = "cell phone";
  EXPECT_EQ(h.query(on_table, as_phone).other_class, 1);
  // Without a category, occupied cells are not split by class.
  const auto plain = h.query(on_table);
  EXPECT_EQ(plain.occupied, 1);
  EXPECT_EQ(plain.other_class + plain.own_class, 0);
  // The class codes survive a round trip.
  std::stringstream ss;
  h.writeTo(ss);
  ViewHistory back = ViewHistory::readFrom(ss);
  EXPECT_EQ(back.query(on_table, as_cup).other_class, 1);
  EXPECT_EQ(back.query(on_table, as_table).own_class, 1);
  EXPECT_EQ(back.query(on_cup, as_cup).own_thing, 1);
  EXPECT_EQ(back.query(on_cup, as_table).other_thing, 1);
}

// Version 3 bytes (asVersion3) as version 2 wrote them: no kind byte after each class name.
std::string asVersion2(std::string bytes, const std::vector<std::string>& sessions,
                       const std::vector<std::string>& classes) {
  bytes[4] = 2;  // the version, little-endian after the 4-byte tag
  size_t at = 8 + 4;
  for (const auto& s : sessions) at += 4 + s.size();
  at += 4;
  for (const auto& c : classes) {
    at += 4 + c.size();
    bytes.erase(at, 1);
  }
  return bytes;
}

TEST(ViewHistory, AVersion2HistoryLoadsWithItsClassesAsStuffAndABadKindIsNamed) {
  const Eigen::Vector3d eye(0, 0, 1);
  const std::vector<Box> boxes = {
      {Eigen::Vector3d(2.0, 0.0, -5), Eigen::Vector3d(2.1, 5, 5), "table", false}};
  ViewHistory h;
  h.addKeyframe(renderBoxes(boxes, lookAt(eye, eye + Eigen::Vector3d(1, 0, 0)), 1, 1000, "t0"));
  ASSERT_EQ(h.className(1), "table");
  std::stringstream v2(asVersion2(asVersion3(h, "rig", "t0"), {"t0"}, {"table"}));
  ViewHistory back = ViewHistory::readFrom(v2);
  ViewQuery as_cup;
  as_cup.category = "cup";
  const Eigen::Vector3d on_table(2.0, 0.4, 1.0);
  EXPECT_EQ(back.query(on_table, as_cup).other_class, 1);
  EXPECT_EQ(back.query(on_table, as_cup).other_thing, 0);
  // A kind byte other than stuff (0) or thing (1) is named.
  std::stringstream ss;
  h.writeTo(ss);
  std::string bytes = ss.str();
  // Tag and version, session count, "t0", class count, "table": then its kind byte.
  const size_t kind_at = 8 + 4 + (4 + 2) + 4 + (4 + 5);
  ASSERT_EQ(bytes[kind_at], 0);
  bytes[kind_at] = 7;
  std::stringstream bad(bytes);
  try {
    ViewHistory::readFrom(bad);
    FAIL() << "accepted class kind 7";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("class kind"), std::string::npos) << e.what();
  }
}

TEST(ViewHistory, UnlabelledFramesAndMixedCellsHaveNoClass) {
  DecodedFrame f = wallFrame(1, 1000);
  // Alternate pixels between two stuff classes: every 4x4 cell mixes them.
  ASSERT_FALSE(f.segments.at(0).is_thing);
  f.segments.push_back(f.segments.at(0));
  f.segments.back().category = "door";
  for (size_t i = 0; i < f.segment_index.size(); i += 2) f.segment_index[i] = 1;
  ViewHistory mixed;
  mixed.addKeyframe(f);
  ViewQuery q;
  q.category = "wall";
  const Eigen::Vector3d on_wall(2.0, 0.0, 1.2);
  const auto m = mixed.query(on_wall, q);
  EXPECT_EQ(m.occupied, 1);
  EXPECT_EQ(m.own_class + m.other_class, 0);
  ViewHistory whole;  // the same wall, every pixel labelled wall
  whole.addKeyframe(wallFrame(1, 1000));
  EXPECT_EQ(whole.query(on_wall, q).own_class, 1);
  DecodedFrame unlabelled = wallFrame(2, 2000);
  unlabelled.segment_index.clear();
  ViewHistory depth_only;
  depth_only.addKeyframe(unlabelled);
  const auto d = depth_only.query(on_wall, q);
  EXPECT_EQ(d.occupied, 1);
  EXPECT_EQ(d.own_class + d.other_class, 0);
}

TEST(ViewHistory, AClassTableBeyondItsLimitIsRejectedByName) {
  std::stringstream ss;
  const char tag[4] = {'C', 'M', 'V', 'H'};
  binio::putHeader(ss, tag, 2);
  binio::put<uint32_t>(ss, 0);    // sessions
  binio::put<uint32_t>(ss, 255);  // classes: one more than the codes can name
  try {
    ViewHistory::readFrom(ss);
    FAIL() << "accepted 255 classes";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("class count"), std::string::npos) << e.what();
  }
}

TEST(ViewHistory, RoundTripAndCorruptionIsReported) {
  ViewHistory h;
  h.addKeyframe(wallFrame(1, 1000, "t0"));
  h.addKeyframe(wallFrame(2, 2000, "t1", Eigen::Vector3d(0, 1, 1)));
  std::stringstream ss;
  h.writeTo(ss);
  ViewHistory back = ViewHistory::readFrom(ss);
  ASSERT_EQ(back.size(), 2u);
  const Eigen::Vector3d p(1.0, 0.5, 1.0);
  const auto a = h.query(p), b = back.query(p);
  EXPECT_EQ(a.empty, b.empty);
  EXPECT_EQ(a.unobserved, b.unobserved);
  EXPECT_EQ(back.sessionName(back.keyframes()[1].session), "t1");
  const std::string bytes = ss.str();
  std::stringstream cut(bytes.substr(0, bytes.size() / 2));
  EXPECT_THROW(ViewHistory::readFrom(cut), std::runtime_error);
}

}  // namespace
}  // namespace changemon
