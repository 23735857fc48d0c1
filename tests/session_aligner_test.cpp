#include "mapping/registration/session_aligner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <sstream>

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

double rotationDeg(const Eigen::Isometry3d& t) {
  return Eigen::AngleAxisd(t.linear()).angle() * 180 / M_PI;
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
  // After full_frames (20) aligned frames the rest of the session keeps the correction.
  EXPECT_TRUE(map.aligner().corrections().at("rig/t1").converged);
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
  mapFirstPass(&map);
  for (int i = 0; i < 10; ++i) {
    DecodedFrame f = frameOf(i, "t1", passError());
    map.alignToMap(&f);
    map.integrate(f);
  }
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
  // (u8), 3x4 pose doubles; then the reference's key and points (the session still aligns).
  const size_t key_len = std::string("rig/t1").size();
  const size_t pose_at = 4 + 4 + 4 + key_len + 8 + 1;
  const size_t reference_key_at = pose_at + 12 * sizeof(double) + 4;
  ASSERT_EQ(bytes.substr(reference_key_at, key_len), "rig/t1");
  const auto rejects = [](std::string broken, const std::string& why) {
    std::istringstream is(broken, std::ios::binary);
    try {
      SessionAligner::readState(is);
      ADD_FAILURE() << "accepted a section that should fail with: " << why;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  };
  std::string stretched = bytes;
  const double two = 2.0;
  std::memcpy(&stretched[pose_at], &two, sizeof two);
  rejects(stretched, "is not a rigid transform");
  std::string orphan = bytes;
  orphan[reference_key_at + key_len - 1] = 'X';
  rejects(orphan, "unknown session");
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
