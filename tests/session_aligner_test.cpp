#include "mapping/registration/session_aligner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <random>
#include <sstream>

#include "detection/detection_loop.h"
#include "mapping/integration/labelled_map.h"
#include "mapping/io/map_state.h"
#include "tests/support/box_frames.h"

namespace changemon {
namespace {

using test::Box;
using test::lookAt;
using test::renderBoxes;

// A corner of a room: floor, two walls, a table with things on it (enough planes in three
// directions to pin down all six degrees of freedom).
std::vector<Box> room() {
  return {{Eigen::Vector3d(-2, -2, -0.1), Eigen::Vector3d(2, 2, 0), "floor", false},
          {Eigen::Vector3d(1.0, -2, 0), Eigen::Vector3d(1.1, 2, 2.5), "wall", false},
          {Eigen::Vector3d(-2, 1.0, 0), Eigen::Vector3d(1.0, 1.1, 2.5), "wall", false},
          {Eigen::Vector3d(0.0, -0.6, 0), Eigen::Vector3d(0.8, 0.6, 0.7), "table", false},
          {Eigen::Vector3d(0.1, -0.3, 0.7), Eigen::Vector3d(0.3, -0.1, 0.9), "book"},
          {Eigen::Vector3d(0.4, 0.1, 0.7), Eigen::Vector3d(0.5, 0.2, 0.82), "cup"},
          {Eigen::Vector3d(0.2, 0.3, 0.7), Eigen::Vector3d(0.45, 0.5, 0.72), "laptop"}};
}

Eigen::Isometry3d view(int i) {
  const double a = 0.35 * std::sin(0.4 * i);
  const Eigen::Vector3d eye(-1.2 + 0.1 * std::cos(0.3 * i), 0.8 * a, 1.5);
  return lookAt(eye, Eigen::Vector3d(0.6, 0.3 * a, 0.6));
}

// The pass's relocalisation error, applied in the world frame as the simulator does.
Eigen::Isometry3d passError() {
  Eigen::Isometry3d e = Eigen::Isometry3d::Identity();
  e.linear() = Eigen::AngleAxisd(0.5 * M_PI / 180, Eigen::Vector3d(0.3, -0.5, 1).normalized())
                   .toRotationMatrix();
  e.translation() = Eigen::Vector3d(0.012, -0.008, 0.006);
  return e;
}

MappingConfig config() {
  MappingConfig c;
  c.n_sample = 0;
  c.min_range = 0.1;
  return c;
}

DecodedFrame frameOf(int i, const std::string& session, const Eigen::Isometry3d& error) {
  DecodedFrame f =
      renderBoxes(room(), view(i), i, 100000 * i, session, 128, 96, 106.0, 100 * i + 1);
  f.world_T_camera = error * f.world_T_camera;
  return f;
}

void mapFirstPass(LabelledMap* map) {
  for (int i = 0; i < 30; ++i) {
    DecodedFrame f = frameOf(i, "t0", Eigen::Isometry3d::Identity());
    const AlignmentStep step = map->alignToMap(&f);
    EXPECT_FALSE(step.aligned) << "the first pass is the reference";
    map->integrate(f);
  }
}

// The first pass, then 10 frames of the second: its session is still being aligned.
void mapFirstPassAndTenOfTheNext(LabelledMap* map) {
  mapFirstPass(map);
  for (int i = 0; i < 10; ++i) {
    DecodedFrame f = frameOf(i, "t1", passError());
    map->alignToMap(&f);
    map->integrate(f);
  }
}

double rotationDeg(const Eigen::Isometry3d& t) {
  return Eigen::AngleAxisd(t.linear()).angle() * 180 / M_PI;
}

// An alignment section that readState must refuse, with an error naming `why`.
void rejects(const std::string& broken, const std::string& why) {
  std::istringstream is(broken, std::ios::binary);
  try {
    SessionAligner::readState(is);
    ADD_FAILURE() << "accepted a section that should fail with: " << why;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
  }
}

// The size of a section's last part, each rig's session (version 7).
size_t rigSessionsSize(const std::string& section) {
  std::istringstream is(section, std::ios::binary);
  size_t size = 4;
  for (const auto& [rig, key] : SessionAligner::readState(is).rig_sessions)
    size += 4 + rig.size() + 4 + key.size();
  return size;
}

// A section as an older version wrote it, from one of this version with one session being
// aligned: without each session's solved flag and unsettled frame count (version 5), with the
// session being aligned as the only one, without a count or its rig (version 6), and without
// each rig's session (version 7), under `version`.
// `rigs_size` is the size of its rig sessions part (rigSessionsSize; 0: cut off already).
std::string asVersion(const std::string& v6, uint32_t version, size_t rigs_size = SIZE_MAX) {
  std::string out = v6.substr(0, 8);
  std::memcpy(&out[0], &version, sizeof version);
  uint32_t count = 0;
  std::memcpy(&count, &v6[4], sizeof count);
  size_t at = 8;
  for (uint32_t i = 0; i < count; ++i) {
    uint32_t key_len = 0;
    std::memcpy(&key_len, &v6[at], sizeof key_len);
    const size_t head = 4 + key_len + 8 + 1;  // key, frames, converged
    out += v6.substr(at, head);
    at += head;
    if (version >= 5) out += v6.substr(at, 1 + 8);  // solved, unsettled until: dropped before 5
    at += 1 + 8;
    out += v6.substr(at, 12 * sizeof(double));
    at += 12 * sizeof(double);
  }
  uint32_t aligning = 0;
  std::memcpy(&aligning, &v6[at], sizeof aligning);
  EXPECT_EQ(aligning, 1u) << "asVersion takes one session being aligned";
  at += 4;
  uint32_t key_len = 0, rig_len = 0;
  std::memcpy(&key_len, &v6[at], sizeof key_len);
  out += v6.substr(at, 4 + key_len);  // its key
  at += 4 + key_len;
  std::memcpy(&rig_len, &v6[at], sizeof rig_len);
  at += 4 + rig_len;  // its rig: dropped
  // Each rig's session (version 7), at the end: dropped.
  if (rigs_size == SIZE_MAX) rigs_size = rigSessionsSize(v6);
  return out + v6.substr(at, v6.size() - at - rigs_size);
}

TEST(SessionAligner, CorrectsALaterPassToTheMap) {
  LabelledMap map(config());
  mapFirstPass(&map);
  const Eigen::Isometry3d error = passError();
  Eigen::Isometry3d residual = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 22; ++i) {
    DecodedFrame f = frameOf(i + 3, "t1", error);
    const Eigen::Isometry3d truth = renderBoxes(room(), view(i + 3), 0, 0).world_T_camera;
    const AlignmentStep step = map.alignToMap(&f);
    if (i == 0) {
      EXPECT_TRUE(step.aligned);
    }
    residual = f.world_T_camera * truth.inverse();
    map.integrate(f);
  }
  // Before: 1.6 cm and 0.5 deg off; after: under 5 mm and 0.15 deg on a 2 cm grid.
  EXPECT_GT((error.translation()).norm(), 0.015);
  EXPECT_LT(residual.translation().norm(), 0.005);
  EXPECT_LT(rotationDeg(residual), 0.15);
  const Eigen::Isometry3d c = map.aligner().correction("rig", "t1");
  EXPECT_LT((c * error).translation().norm(), 0.005);
  // By default the correction keeps following the pass (a solve every 10 frames).
  EXPECT_FALSE(map.aligner().corrections().at("rig/t1").converged);
}

TEST(SessionAligner, WithoutPeriodicSolvesTheCorrectionIsFixedAfterTheFirstFrames) {
  MappingConfig fixed = config();
  fixed.registration_every_frames = 0;
  LabelledMap map(fixed);
  mapFirstPass(&map);
  Eigen::Isometry3d after_first;
  for (int i = 0; i < 30; ++i) {
    DecodedFrame f = frameOf(i + 3, "t1", passError());
    const AlignmentStep step = map.alignToMap(&f);
    EXPECT_EQ(step.aligned, i < 20) << "frame " << i;
    if (i == 19) after_first = map.aligner().correction("rig", "t1");
    map.integrate(f);
  }
  EXPECT_TRUE(map.aligner().corrections().at("rig/t1").converged);
  EXPECT_TRUE(map.aligner().correction("rig", "t1").isApprox(after_first));
}

// A long room seen end to end, its world origin 4 m away (a rig's origin is wherever tracking
// started), so a small rotation error moves the far end by centimetres.
std::vector<Box> longRoom() {
  std::vector<Box> boxes = {
      {Eigen::Vector3d(0, 0, -0.1), Eigen::Vector3d(9, 3, 0), "floor", false},
      {Eigen::Vector3d(0, 3, 0), Eigen::Vector3d(9, 3.1, 2.5), "wall", false},
      {Eigen::Vector3d(-0.1, 0, 0), Eigen::Vector3d(0, 3, 2.5), "wall", false},
      {Eigen::Vector3d(9, 0, 0), Eigen::Vector3d(9.1, 3, 2.5), "wall", false}};
  for (int k = 0; k < 5; ++k) {  // a table with a box and a cup every 2 m along the wall
    const double x = 0.6 + 2.0 * k;
    boxes.push_back(
        {Eigen::Vector3d(x, 2.0, 0), Eigen::Vector3d(x + 0.9, 2.8, 0.7), "table", false});
    boxes.push_back({Eigen::Vector3d(x + 0.1, 2.2, 0.7),
                     Eigen::Vector3d(x + 0.36, 2.5, 1.0 + 0.04 * k), "box"});
    boxes.push_back({Eigen::Vector3d(x + 0.6, 2.1 + 0.1 * k, 0.7),
                     Eigen::Vector3d(x + 0.7, 2.2 + 0.1 * k, 0.82), "cup"});
  }
  return boxes;
}

Eigen::Isometry3d towards(double x) {  // at x along the room, looking at the tables
  return lookAt(Eigen::Vector3d(x - 0.6, 0.4, 1.5), Eigen::Vector3d(x + 0.4, 2.6, 0.5));
}

// The map's world frame: its origin 4 m from the room, and every face of the room on a voxel
// centre (at 2 cm), so the map's surfaces are where the boxes are and the residual left is the
// aligner's, not half a voxel of quantisation.
Eigen::Isometry3d originShift() {
  Eigen::Isometry3d o = Eigen::Isometry3d::Identity();
  o.translation() = Eigen::Vector3d(-3.99, -3.99, 0.01);
  return o;
}

Eigen::Vector3d seenAt(double x) {  // the point 1.5 m in front of the camera, in the map
  return originShift() * towards(x) * Eigen::Vector3d(0, 0, 1.5);
}

DecodedFrame longRoomFrame(double x, int seq, const std::string& session,
                           const Eigen::Isometry3d& error) {
  DecodedFrame f = renderBoxes(longRoom(), towards(x), seq, 100000 * seq, session, 128, 96, 106.0,
                               100 * seq + 1);
  std::mt19937_64 rng{uint64_t(seq)};  // depth noise like a phone's: 1 % of the depth
  std::normal_distribution<double> unit(0.0, 1.0);
  for (float& d : f.depth_m)
    if (d > 0) d = float(d * (1.0 + 0.01 * unit(rng)));
  f.world_T_camera = error * originShift() * f.world_T_camera;
  return f;
}

// The first frames of the pass see only the room's first table; the rest walk to the far end.
// Every solve fits the points of all the pass's frames so far, so the correction gets better
// as the pass covers more of the room, instead of following whichever frame was solved last.
TEST(SessionAligner, ThePassIsSolvedOverAllItsFramesNotTheFirstOnesAlone) {
  LabelledMap map(config());
  for (int i = 0; i <= 45; ++i) {
    DecodedFrame f = longRoomFrame(0.2 * i, i, "t0", Eigen::Isometry3d::Identity());
    map.alignToMap(&f);
    map.integrate(f);
  }
  Eigen::Isometry3d error = Eigen::Isometry3d::Identity();
  error.linear() = Eigen::AngleAxisd(0.6 * M_PI / 180, Eigen::Vector3d(0.2, 0.3, 1).normalized())
                       .toRotationMatrix();
  error.translation() = Eigen::Vector3d(0.01, -0.006, 0.004);
  std::vector<double> far_errors;
  for (int i = 0; i < 70; ++i) {
    const double x = i < 20 ? 0.5 + 0.01 * i : 0.5 + 0.16 * (i - 20);  // 0.5 .. 8.3 m
    DecodedFrame f = longRoomFrame(x, 100 + i, "t1", error);
    map.alignToMap(&f);
    const Eigen::Isometry3d truth = originShift() * towards(x);
    const Eigen::Vector3d seen = seenAt(x);
    if (x > 6.5) far_errors.push_back((f.world_T_camera * truth.inverse() * seen - seen).norm());
    map.integrate(f);
  }
  ASSERT_FALSE(far_errors.empty());
  EXPECT_GT((error * seenAt(8.0) - seenAt(8.0)).norm(), 0.04) << "uncorrected, the far end is off";
  for (double e : far_errors) EXPECT_LT(e, 0.008);  // under half a voxel
  // The correction itself converges to the pass's error as the pass covers the room: 0.04 deg
  // and 2.5 mm left here. Solved over each frame's own points (the aligner before), it wanders:
  // 0.22 deg and 4.9 mm at the end, because one frame with 1 % depth noise pins a rotation down
  // only roughly.
  const Eigen::Isometry3d left = map.aligner().correction("rig", "t1") * error;
  EXPECT_LT(rotationDeg(left), 0.08);
  EXPECT_LT(left.translation().norm(), 0.004);
}

TEST(SessionAligner, OffMeansThePoseIsLeftAlone) {
  MappingConfig off = config();
  off.registration_points = 0;
  LabelledMap map(off);
  mapFirstPass(&map);
  DecodedFrame f = frameOf(5, "t1", passError());
  const Eigen::Isometry3d before = f.world_T_camera;
  EXPECT_FALSE(map.alignToMap(&f).aligned);
  EXPECT_TRUE(f.world_T_camera.isApprox(before));
}

TEST(SessionAligner, CorrectionsSurviveASnapshotAndCorruptOnesAreNamed) {
  LabelledMap map(config());
  mapFirstPassAndTenOfTheNext(&map);
  const Eigen::Isometry3d c = map.aligner().correction("rig", "t1");
  ASSERT_GT(c.translation().norm(), 0.01);
  auto restored = restoreLabelledMap(config(), labelledMapSnapshot(map, StateMeta{}));
  EXPECT_TRUE(restored->aligner().correction("rig", "t1").isApprox(c));
  ASSERT_EQ(restored->aligner().corrections().count("rig/t1"), 1u);
  EXPECT_EQ(restored->aligner().corrections().at("rig/t1").frames, 10);

  std::ostringstream os(std::ios::binary);
  map.aligner().writeTo(os);
  std::string bytes = os.str();
  std::istringstream truncated(bytes.substr(0, bytes.size() - 5), std::ios::binary);
  try {
    SessionAligner::readState(truncated);
    FAIL() << "a truncated section must not load";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("alignment"), std::string::npos) << e.what();
  }
  // Layout: version, count, then per session key (u32 length + bytes), frames (i64), converged
  // (u8), solved (u8), unsettled until (i64), 3x4 pose doubles; then the reference's key and
  // points (the session still aligns).
  const size_t key_len = std::string("rig/t1").size();
  const size_t unsettled_at = 4 + 4 + 4 + key_len + 8 + 1 + 1;
  const size_t pose_at = unsettled_at + 8;
  const size_t reference_key_at = pose_at + 12 * sizeof(double) + 4;
  ASSERT_EQ(bytes.substr(reference_key_at, key_len), "rig/t1");
  std::string stretched = bytes;
  const double two = 2.0;
  std::memcpy(&stretched[pose_at], &two, sizeof two);
  rejects(stretched, "is not a rigid transform");
  std::string orphan = bytes;
  orphan[reference_key_at + key_len - 1] = 'X';
  rejects(orphan, "unknown session");
  std::string before_time = bytes;
  const int64_t minus_one = -1;
  std::memcpy(&before_time[unsettled_at], &minus_one, sizeof minus_one);
  rejects(before_time, "is unsettled until frame -1 of");
  // Whether the pass has settled survives the snapshot too.
  const SessionCorrection& a = map.aligner().corrections().at("rig/t1");
  const SessionCorrection& b = restored->aligner().corrections().at("rig/t1");
  EXPECT_TRUE(a.solved);
  EXPECT_EQ(b.solved, a.solved);
  EXPECT_GE(a.unsettled_until, 3);
  EXPECT_EQ(b.unsettled_until, a.unsettled_until);
  // A version-4 section (before the settling was kept) loads with its sessions settled.
  std::istringstream v4(asVersion(bytes, 4), std::ios::binary);
  const SessionAligner::State old = SessionAligner::readState(v4);
  EXPECT_TRUE(old.sessions.at("rig/t1").solved);
  EXPECT_EQ(old.sessions.at("rig/t1").unsettled_until, 0);
  EXPECT_TRUE(old.sessions.at("rig/t1").pose.isApprox(c));
}

// The first solves of a later pass move its correction by centimetres; until they stop, the
// pass is unsettled (the detector takes no evidence from it). The first pass, a pass without
// error and an aligner with settling off are settled throughout.
TEST(SessionAligner, ALaterPassIsUnsettledUntilItsCorrectionStopsMoving) {
  const auto later_pass = [](const MappingConfig& c, const Eigen::Isometry3d& error) {
    LabelledMap map(c);
    for (int i = 0; i < 30; ++i) {
      DecodedFrame f = frameOf(i, "t0", Eigen::Isometry3d::Identity());
      map.alignToMap(&f);
      EXPECT_TRUE(map.aligner().settled(f)) << "first pass, frame " << i;
      map.integrate(f);
    }
    std::vector<bool> settled;
    for (int i = 0; i < 22; ++i) {
      DecodedFrame f = frameOf(i + 3, "t1", error);
      map.alignToMap(&f);
      settled.push_back(map.aligner().settled(f));
      map.integrate(f);
    }
    return settled;
  };
  const std::vector<bool> off_by_error = later_pass(config(), passError());
  const auto first_settled = std::find(off_by_error.begin(), off_by_error.end(), true);
  ASSERT_NE(first_settled, off_by_error.end()) << "never settled";
  // Unsettled for the first solve's frame and the two after it, at least; settled for good
  // once the solves stop moving it (each of the first 20 frames solves again).
  EXPECT_GE(first_settled - off_by_error.begin(), 3);
  EXPECT_LE(first_settled - off_by_error.begin(), 10);
  EXPECT_EQ(std::count(first_settled, off_by_error.end(), false), 0);

  const std::vector<bool> exact = later_pass(config(), Eigen::Isometry3d::Identity());
  EXPECT_EQ(std::count(exact.begin(), exact.end(), false), 0) << "a pass without error";

  MappingConfig off = config();
  off.registration_settle_step = 0;
  const std::vector<bool> never = later_pass(off, passError());
  EXPECT_EQ(std::count(never.begin(), never.end(), false), 0) << "settling off";
}

// The session's points the solves fit stay bounded (thinned evenly) in a long pass, and a
// snapshot carries them exactly: a restart's next solves give the same correction.
TEST(SessionAligner, TheSessionsPointsStayBoundedAndARestartContinuesExactly) {
  LabelledMap map(config());
  mapFirstPass(&map);
  std::unique_ptr<LabelledMap> restored;
  for (int i = 0; i < 60; ++i) {
    if (i == 25) restored = restoreLabelledMap(config(), labelledMapSnapshot(map, StateMeta{}));
    DecodedFrame f = frameOf(i % 30, "t1", passError());
    DecodedFrame g = f;
    map.alignToMap(&f);
    map.integrate(f);
    if (restored) {
      restored->alignToMap(&g);
      EXPECT_EQ(g.world_T_camera.matrix(), f.world_T_camera.matrix()) << "frame " << i;
      restored->integrate(g);
    }
  }
  std::ostringstream os(std::ios::binary);
  map.aligner().writeTo(os);
  std::istringstream is(os.str(), std::ios::binary);
  const SessionAligner::State state = SessionAligner::readState(is);
  const size_t cap = SessionAlignerParams().max_session_points;
  // About 1300 points a frame over 60 frames: thinned three times, to between half and all of
  // the cap.
  ASSERT_EQ(state.aligning.size(), 1u);
  EXPECT_LE(state.aligning[0].session_points.size(), cap);
  EXPECT_GT(state.aligning[0].session_points.size(), cap / 2);
  EXPECT_GE(state.aligning[0].session_stride, 4);
}

// In a pass of hours the kept points stay bounded and the thinning stride stops growing once a
// frame gives a single point, so the snapshot stays readable however long the pass is.
TEST(SessionAligner, AVeryLongPassKeepsAReadableBoundedState) {
  LabelledMap map(config());
  mapFirstPass(&map);
  SessionAlignerParams params = LabelledMap::alignerParams(config());
  params.max_session_points = 200;  // a long pass in a few hundred frames
  SessionAligner aligner(params);
  // It saw the first pass start (over an empty map), so the second is a later pass.
  DecodedFrame first = frameOf(0, "t0", Eigen::Isometry3d::Identity());
  aligner.align(&first, LabelledMap(config()).tree());
  for (int i = 0; i < 300; ++i) {
    DecodedFrame f = frameOf(i % 30, "t1", passError());
    aligner.align(&f, map.tree());
  }
  std::ostringstream os(std::ios::binary);
  aligner.writeTo(os);
  std::istringstream is(os.str(), std::ios::binary);
  const SessionAligner::State state = SessionAligner::readState(is);
  ASSERT_EQ(state.aligning.size(), 1u);
  EXPECT_LE(state.aligning[0].session_points.size(), 200u);
  EXPECT_GT(state.aligning[0].session_points.size(), 50u);
  EXPECT_GE(state.aligning[0].session_stride, params.max_points);
  EXPECT_LT(state.aligning[0].session_stride, 2 * params.max_points);
  const Eigen::Isometry3d left = aligner.correction("rig", "t1") * passError();
  // Still correcting at the end (1.6 cm uncorrected; 200 points fit it more coarsely than 8000).
  EXPECT_LT(left.translation().norm(), 0.01);
}

TEST(SessionAligner, ABrokenSessionPointsPartIsNamedAndAVersion3SectionStillLoads) {
  LabelledMap map(config());
  mapFirstPassAndTenOfTheNext(&map);
  std::ostringstream os(std::ios::binary);
  map.aligner().writeTo(os);
  const std::string bytes = os.str();
  std::istringstream whole(bytes, std::ios::binary);
  const size_t kept = SessionAligner::readState(whole).aligning.at(0).session_points.size();
  ASSERT_GT(kept, 0u);
  // The session being aligned ends with stride (u32), count (u32), then the points (3 doubles
  // and a u32 match each); each rig's session follows.
  const size_t point_size = 3 * sizeof(double) + 4;
  const size_t end = bytes.size() - rigSessionsSize(bytes);
  const size_t stride_at = end - kept * point_size - 8;
  std::string zero_stride = bytes;
  std::memset(&zero_stride[stride_at], 0, 4);
  rejects(zero_stride, "session stride 0");
  std::string not_finite = bytes;
  const double nan = std::nan("");
  std::memcpy(&not_finite[end - 4 - sizeof nan], &nan, sizeof nan);
  rejects(not_finite, "session point not finite");
  std::string bad_match = bytes;
  const uint32_t beyond = 20000000;  // more than any reference holds
  std::memcpy(&bad_match[end - 4], &beyond, sizeof beyond);
  rejects(bad_match, "session match 20000000 is not one of the");
  rejects(bytes.substr(0, stride_at + 4), "alignment session size");
  std::string too_many = bytes;
  const uint32_t many = 20000000;
  std::memcpy(&too_many[stride_at + 4], &many, sizeof many);
  rejects(too_many, "alignment session of 20000000 points is too large");
  // Points but no reference: no sessions, no reference key or points, stride 1, one point.
  std::string orphan(4 * 6 + point_size, '\0');
  const uint32_t header[6] = {4, 0, 0, 0, 1, 1};  // version, sessions, key length, points, ...
  std::memcpy(&orphan[0], header, sizeof header);
  rejects(orphan, "alignment session points without a reference");
  // Version 3 (before the session's points were kept): the same bytes without the tail.
  const std::string v3 = asVersion(bytes.substr(0, stride_at), 3, 0);
  std::istringstream old(v3, std::ios::binary);
  const SessionAligner::State state = SessionAligner::readState(old);
  ASSERT_EQ(state.aligning.size(), 1u);
  EXPECT_TRUE(state.aligning[0].session_points.empty());
  EXPECT_EQ(state.sessions.at("rig/t1").frames, 10);
  EXPECT_FALSE(state.aligning[0].reference_points.empty());
  EXPECT_EQ(state.aligning[0].key, "rig/t1");
  EXPECT_EQ(state.aligning[0].rig, "");  // not known before version 6
  std::string v8 = bytes;
  const uint32_t eight = 8;
  std::memcpy(&v8[0], &eight, sizeof eight);
  rejects(v8, "alignment version 8 is not 3 to 7");
}

// A later pass the aligner cannot solve (too few depth points for a solve) stays where the rig
// put it: unsettled over the first frames, which may still bring a solve, then settled, so its
// evidence counts (no better pose is coming).
TEST(SessionAligner, APassThatCannotBeSolvedSettlesAfterTheFirstFrames) {
  LabelledMap map(config());
  mapFirstPass(&map);
  const int full = config().registration_full_frames;
  for (int i = 0; i < full + 5; ++i) {
    DecodedFrame f = frameOf(i + 3, "t1", passError());
    // Only a 6 x 6 patch of depth: a few points a frame, never the pairs a solve needs.
    for (int v = 0; v < f.height(); ++v)
      for (int u = 0; u < f.width(); ++u)
        if (u < 60 || u >= 66 || v < 45 || v >= 51)
          f.depth_m[size_t(v) * size_t(f.width()) + size_t(u)] = 0;
    EXPECT_FALSE(map.alignToMap(&f).aligned) << "frame " << i;
    EXPECT_EQ(map.aligner().settled(f), i >= full) << "frame " << i;
    map.integrate(f);
  }
  EXPECT_FALSE(map.aligner().corrections().at("rig/t1").solved);
}

// While a later pass is unsettled the visibility detector takes no evidence from its frames:
// every instance's status stays as it was, but for the pass's first frame, which starts the new
// pass: each instance's evidence goes back to no less than the neutral prior, and a present one
// is "unverified" until this pass sees it. Once settled, the cup gone since the first pass is
// reported removed, and the book and laptop stay.
TEST(SessionAligner, TheDetectorTakesNoEvidenceFromAnUnsettledPass) {
  LabelledMap map(config());
  DetectionLoop loop(DetectionConfig{}, &map, {true, false});
  for (int i = 0; i < 30; ++i) {
    DecodedFrame f = frameOf(i, "t0", Eigen::Isometry3d::Identity());
    map.alignToMap(&f);
    map.integrate(f);
    EXPECT_FALSE(loop.afterIntegrate(f).unsettled) << "first pass, frame " << i;
  }
  std::map<std::string, int64_t> ids;  // confirmed instance by class
  for (const InstanceInfo& info : map.registry().infos(true)) ids[info.category] = info.id;
  ASSERT_EQ(ids.count("cup"), 1u);
  ASSERT_EQ(ids.count("book"), 1u);
  std::vector<Box> without_cup = room();
  without_cup.erase(std::remove_if(without_cup.begin(), without_cup.end(),
                                   [](const Box& b) { return b.category == "cup"; }),
                    without_cup.end());
  const auto same = [](const std::vector<InstanceDecisionStatus>& a,
                       const std::vector<InstanceDecisionStatus>& b, bool pass_start) {
    if (a.size() != b.size()) return false;
    for (size_t k = 0; k < a.size(); ++k) {
      if (a[k].id != b[k].id || a[k].supported_frames != b[k].supported_frames) return false;
      if (pass_start) {
        const bool unverified_now =
            a[k].state == MonitoredState::kPresent && b[k].state == MonitoredState::kUnverified;
        if ((a[k].state != b[k].state && !unverified_now) ||
            (a[k].state == MonitoredState::kPresent && b[k].confidence != 0.5f))
          return false;
      } else if (a[k].state != b[k].state || a[k].confidence != b[k].confidence ||
                 a[k].coverage != b[k].coverage || a[k].evidence_frames != b[k].evidence_frames) {
        return false;
      }
    }
    return true;
  };
  int unsettled = 0;
  for (int i = 0; i < 25; ++i) {
    const int64_t t = 10000000 + 100000 * int64_t(i);
    DecodedFrame f =
        renderBoxes(without_cup, view(i + 3), i + 3, t, "t1", 128, 96, 106.0, 100 * (i + 3) + 1);
    f.world_T_camera = passError() * f.world_T_camera;
    map.alignToMap(&f);
    map.integrate(f);
    const std::vector<InstanceDecisionStatus> before = loop.visibility()->statuses();
    const DetectionLoop::Events ev = loop.afterIntegrate(f);
    EXPECT_EQ(ev.unsettled, !map.aligner().settled(f));
    if (!ev.unsettled) continue;
    ++unsettled;
    EXPECT_TRUE(ev.visibility.empty()) << "frame " << i;
    EXPECT_TRUE(same(before, loop.visibility()->statuses(), i == 0))
        << "evidence taken on frame " << i;
  }
  EXPECT_GE(unsettled, 3);
  EXPECT_EQ(loop.unsettledFrames(), unsettled);
  EXPECT_EQ(loop.visibility()->status(ids["cup"])->state, MonitoredState::kRemoved);
  EXPECT_NE(loop.visibility()->status(ids["book"])->state, MonitoredState::kRemoved);
}

}  // namespace
}  // namespace changemon

namespace changemon {
namespace {

// Restored in the middle of the first pass, the map goes on exactly as the uninterrupted one:
// the first pass is not aligned to the frames it has integrated itself, and the frame count
// (the registry's frame indices) continues instead of starting over.
TEST(SessionAligner, AFirstPassRestoredMidWayIsNotAlignedToItself) {
  LabelledMap whole(config()), part(config());
  for (int i = 0; i < 10; ++i) {
    DecodedFrame a = frameOf(i, "t0", Eigen::Isometry3d::Identity()), b = a;
    whole.alignToMap(&a);
    whole.integrate(a);
    part.alignToMap(&b);
    part.integrate(b);
  }
  auto restored = restoreLabelledMap(config(), labelledMapSnapshot(part, StateMeta{}));
  EXPECT_EQ(restored->framesIntegrated(), 10);
  for (int i = 10; i < 20; ++i) {
    DecodedFrame a = frameOf(i, "t0", Eigen::Isometry3d::Identity()), b = a;
    EXPECT_FALSE(whole.alignToMap(&a).aligned);
    EXPECT_FALSE(restored->alignToMap(&b).aligned) << "frame " << i << " aligned to its own pass";
    EXPECT_TRUE(b.world_T_camera.isApprox(a.world_T_camera));
    whole.integrate(a);
    restored->integrate(b);
  }
  EXPECT_EQ(restored->framesIntegrated(), whole.framesIntegrated());
  std::ostringstream x, y;
  whole.registry().writeTo(x);
  restored->registry().writeTo(y);
  EXPECT_EQ(x.str(), y.str()) << "the restored map's instances differ from the uninterrupted one";
}

// Two rigs re-scanning at once, their frames interleaved on the bus: each rig's pass is aligned
// as it would be alone (its own reference and points), and is settled on its own.
Eigen::Isometry3d otherRigError() {
  Eigen::Isometry3d e = Eigen::Isometry3d::Identity();
  e.linear() = Eigen::AngleAxisd(-0.4 * M_PI / 180, Eigen::Vector3d(0.2, 0.6, 1).normalized())
                   .toRotationMatrix();
  e.translation() = Eigen::Vector3d(-0.010, 0.011, -0.005);
  return e;
}

struct RigRun {
  std::vector<Eigen::Isometry3d> poses;  // each frame's corrected pose
  std::vector<bool> settled;
};

// Rig "rig" (t1, passError) for 25 frames; with `other`, each of its frames after one of rig-b
// (b1, otherRigError); with `restore_at`, the map saved and restored before that frame.
std::pair<RigRun, RigRun> runRigs(bool other, int restore_at = -1) {
  auto map = std::make_unique<LabelledMap>(config());
  mapFirstPass(map.get());
  RigRun a, b;
  for (int i = 0; i < 25; ++i) {
    if (i == restore_at) map = restoreLabelledMap(config(), labelledMapSnapshot(*map, StateMeta{}));
    DecodedFrame fa = frameOf(i + 3, "t1", passError());
    map->alignToMap(&fa);
    a.poses.push_back(fa.world_T_camera);
    a.settled.push_back(map->aligner().settled(fa));
    map->integrate(fa);
    if (!other) continue;
    DecodedFrame fb = frameOf(i + 7, "b1", otherRigError());
    fb.rig_id = "rig-b";
    map->alignToMap(&fb);
    b.poses.push_back(fb.world_T_camera);
    b.settled.push_back(map->aligner().settled(fb));
    map->integrate(fb);
  }
  return {a, b};
}

TEST(SessionAligner, TwoRigsInterleavedAreEachAlignedAsAlone) {
  const RigRun alone = runRigs(false).first;
  const auto [a, b] = runRigs(true);
  // Rig "rig": the same corrections and settling, frame by frame, as without rig-b.
  ASSERT_EQ(a.poses.size(), alone.poses.size());
  for (size_t i = 0; i < a.poses.size(); ++i) {
    EXPECT_TRUE(a.poses[i].isApprox(alone.poses[i], 1e-12)) << "frame " << i;
    EXPECT_EQ(a.settled[i], alone.settled[i]) << "frame " << i;
  }
  EXPECT_FALSE(a.settled.front());  // its first frames are unsettled, also between rig-b's
  EXPECT_TRUE(a.settled.back());
  // Rig-b's pass is corrected to the map too, and its first frames are unsettled as well.
  const Eigen::Isometry3d truth = renderBoxes(room(), view(24 + 7), 0, 0).world_T_camera;
  const Eigen::Isometry3d residual = b.poses.back() * truth.inverse();
  EXPECT_GT(otherRigError().translation().norm(), 0.015);
  EXPECT_LT(residual.translation().norm(), 0.005);
  EXPECT_LT(rotationDeg(residual), 0.15);
  EXPECT_FALSE(b.settled.front());
  EXPECT_TRUE(b.settled.back());
  // Their section holds both sessions being aligned; two of one rig, or implausibly many, are
  // refused by name.
  {
    auto map = std::make_unique<LabelledMap>(config());
    mapFirstPass(map.get());
    for (const char* rig : {"rig", "rig-b"}) {
      DecodedFrame f = frameOf(3, std::string(rig) == "rig" ? "t1" : "b1", passError());
      f.rig_id = rig;
      map->alignToMap(&f);
      map->integrate(f);
    }
    std::ostringstream os(std::ios::binary);
    map->aligner().writeTo(os);
    const std::string bytes = os.str();
    std::istringstream is(bytes, std::ios::binary);
    const SessionAligner::State state = SessionAligner::readState(is);
    ASSERT_EQ(state.aligning.size(), 2u);
    EXPECT_EQ(state.aligning[0].rig, "rig-b");
    EXPECT_EQ(state.aligning[1].rig, "rig");
    // After the sessions table (3 sessions: key, frames, flags, unsettled, pose): the count.
    size_t at = 8;
    for (int i = 0; i < 3; ++i) {
      uint32_t len = 0;
      std::memcpy(&len, &bytes[at], sizeof len);
      at += 4 + len + 8 + 1 + 1 + 8 + 12 * sizeof(double);
    }
    std::string many = bytes;
    const uint32_t lots = 5000;
    std::memcpy(&many[at], &lots, sizeof lots);
    rejects(many, "alignment of 5000 sessions at once is too many");
    // The first string field `field` (length-prefixed) after the count, replaced by `by`.
    const auto replaced = [&](const std::string& field, const std::string& by) {
      const size_t found = bytes.find(field, at);
      EXPECT_NE(found, std::string::npos) << "no field " << field.substr(4);
      std::string out = bytes;
      if (found != std::string::npos) out.replace(found, field.size(), by);
      return out;
    };
    rejects(replaced(std::string("\x03\0\0\0rig", 7), std::string("\x05\0\0\0rig-b", 9)),
            "alignment of 'rig/t1' listed with 'rig-b/b1': one session per rig");
    rejects(replaced(std::string("\x08\0\0\0rig-b/b1", 12), std::string("\0\0\0\0", 4)),
            "alignment reference without a session key");
  }
  // A save and restore while both are being aligned changes nothing.
  for (int cut : {5, 15}) {
    const auto [ra, rb] = runRigs(true, cut);
    for (size_t i = 0; i < a.poses.size(); ++i) {
      EXPECT_TRUE(ra.poses[i].isApprox(a.poses[i], 1e-12)) << "cut " << cut << " frame " << i;
      EXPECT_TRUE(rb.poses[i].isApprox(b.poses[i], 1e-12)) << "cut " << cut << " frame " << i;
      EXPECT_EQ(ra.settled[i], a.settled[i]) << "cut " << cut << " frame " << i;
      EXPECT_EQ(rb.settled[i], b.settled[i]) << "cut " << cut << " frame " << i;
    }
  }
}

// A second rig that starts while the first pass is still under way: the map holds that pass's
// first frames only, and nothing has ended that it could be a later pass of.
TEST(SessionAligner, ASessionStartedBeforeAnyPassEndedIsNotAligned) {
  const auto rigFrame = [](const char* rig, int i, const char* session) {
    DecodedFrame f = frameOf(
        i, session, std::string(rig) == "rig" ? Eigen::Isometry3d::Identity() : otherRigError());
    f.rig_id = rig;
    return f;
  };
  // Rig "rig" maps its first pass; rig-b joins at its 4th frame, rig-c at its 11th, first after
  // a restart. Their poses are left as their rigs gave them, and count as settled.
  auto map = std::make_unique<LabelledMap>(config());
  for (int i = 0; i < 30; ++i) {
    if (i == 10) map = restoreLabelledMap(config(), labelledMapSnapshot(*map, StateMeta{}));
    std::vector<DecodedFrame> frames;
    if (i >= 10) frames.push_back(rigFrame("rig-c", i + 11, "c0"));
    frames.push_back(rigFrame("rig", i, "t0"));
    if (i >= 3) frames.push_back(rigFrame("rig-b", i + 7, "b0"));
    for (DecodedFrame& f : frames) {
      const Eigen::Isometry3d given = f.world_T_camera;
      EXPECT_FALSE(map->alignToMap(&f).aligned) << f.rig_id << " frame " << i;
      EXPECT_TRUE(f.world_T_camera.isApprox(given, 1e-15)) << f.rig_id << " frame " << i;
      EXPECT_TRUE(map->aligner().settled(f)) << f.rig_id << " frame " << i;
      map->integrate(f);
    }
  }
  // Once "rig" has ended its pass, rig-b's next session is a later pass: corrected to the map.
  for (int i = 0; i < 2; ++i) {
    DecodedFrame f = rigFrame("rig", i, "t1");
    map->alignToMap(&f);
    map->integrate(f);
  }
  bool aligned = false;
  for (int i = 0; i < 20; ++i) {
    DecodedFrame f = rigFrame("rig-b", i + 7, "b1");
    aligned = map->alignToMap(&f).aligned || aligned;
    map->integrate(f);
  }
  EXPECT_TRUE(aligned);
  const Eigen::Isometry3d residual =
      map->aligner().correction("rig-b", "b1") * otherRigError();  // its error, corrected
  EXPECT_LT(residual.translation().norm(), 0.005);
  // Each rig's session is in the section; one naming an unknown session, or a rig listed twice,
  // is refused by name.
  std::ostringstream os(std::ios::binary);
  map->aligner().writeTo(os);
  const std::string bytes = os.str();
  std::istringstream is(bytes, std::ios::binary);
  const auto rigs = SessionAligner::readState(is).rig_sessions;
  EXPECT_EQ(rigs, (std::map<std::string, std::string>{
                      {"rig", "rig/t1"}, {"rig-b", "rig-b/b1"}, {"rig-c", "rig-c/c0"}}));
  const size_t tail = bytes.rfind(std::string("\x05\0\0\0rig-c", 9));
  ASSERT_NE(tail, std::string::npos);
  std::string unknown = bytes;
  unknown.replace(tail + 9 + 4, 8, "rig-c/c9");
  rejects(unknown, "alignment rig 'rig-c': unknown session 'rig-c/c9'");
  std::string twice = bytes;
  twice.replace(tail, 9, std::string("\x05\0\0\0rig-b", 9));
  rejects(twice, "alignment rig 'rig-b': listed twice");
  std::string many = bytes;
  const uint32_t lots = 5000;
  std::memcpy(&many[bytes.size() - rigSessionsSize(bytes)], &lots, sizeof lots);
  rejects(many, "alignment rig count: implausible 5000");
  // A version 6 section (the same without each rig's session) loads without them.
  std::string v6 = bytes.substr(0, bytes.size() - rigSessionsSize(bytes));
  const uint32_t six = 6;
  std::memcpy(&v6[0], &six, sizeof six);
  std::istringstream old(v6, std::ios::binary);
  const SessionAligner::State state = SessionAligner::readState(old);
  EXPECT_TRUE(state.rig_sessions.empty());
  EXPECT_EQ(state.sessions.size(), 5u);
}

TEST(SessionAligner, ABrokenProgressSectionIsRejectedByName) {
  LabelledMap map(config());
  mapFirstPass(&map);
  StateSnapshot snap = labelledMapSnapshot(map, StateMeta{});
  ASSERT_EQ(snap.sections.at("map_progress"), "frames_integrated 30\n");
  for (const std::string bad : {"frames_integrated x\n", "frames 30\n", "frames_integrated 3\n"}) {
    snap.sections["map_progress"] = bad;
    try {
      restoreLabelledMap(config(), snap);
      ADD_FAILURE() << "loaded '" << bad << "'";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("map_progress"), std::string::npos) << e.what();
    }
  }
  // Older snapshots have no such section: the count continues from the newest frame index.
  snap.sections.erase("map_progress");
  EXPECT_GT(restoreLabelledMap(config(), snap)->framesIntegrated(), 0);
}

}  // namespace
}  // namespace changemon
