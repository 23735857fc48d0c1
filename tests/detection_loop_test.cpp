// DetectionLoop: the detectors follow the map's instances, and forget the ones a merge absorbed
// (checked only on frames after the registry erased a record, InstanceRegistry::recordsErased).
#include "detection/detection_loop.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "mapping/integration/labelled_map.h"
#include "tests/support/box_frames.h"

namespace changemon {
namespace {

using test::Box;
using test::everyPixelConfig;
using test::renderBoxes;
using test::tableBox;

DecodedFrame frontFrame(const std::vector<Box>& boxes, int64_t t) {
  return renderBoxes(boxes, test::frontView(int(t)), t, t * 1000, "t0", 128, 96, 106.0);
}

// A map and a detection loop fed the front view's frames of boxes, one a millisecond, keeping
// the visibility detector's events (the row-of-books tests below).
struct RowRun {
  explicit RowRun(const DetectionConfig& config) : loop(config, &map, {true, false}) {}
  // One frame of `boxes`, looking at y = target_y (5: away from the row).
  void step(const std::vector<Box>& boxes, const std::string& session, double target_y = 0) {
    const DecodedFrame f =
        renderBoxes(boxes, test::frontView(int(t), target_y), t, t * 1000, session, 128, 96, 106.0);
    ++t;
    map.integrate(f);
    DetectionLoop::Events ev = loop.afterIntegrate(f);
    events.insert(events.end(), ev.visibility.begin(), ev.visibility.end());
  }
  LabelledMap map{everyPixelConfig()};
  DetectionLoop loop;
  int64_t t = 0;
  std::vector<ChangeEvent> events;
};

TEST(DetectionLoop, AnInstanceAbsorbedByAMergeIsForgottenAlsoAfterARestore) {
  // A keyboard seen first as its two ends (two instances), then whole (one, the older id).
  const Box left{Eigen::Vector3d(0, -0.25, 0.7), Eigen::Vector3d(0.15, -0.1, 0.73), "keyboard"};
  const Box right{Eigen::Vector3d(0, 0.1, 0.7), Eigen::Vector3d(0.15, 0.25, 0.73), "keyboard"};
  const Box whole{Eigen::Vector3d(0, -0.25, 0.7), Eigen::Vector3d(0.15, 0.25, 0.73), "keyboard"};
  for (bool restart : {false, true}) {
    LabelledMap map(everyPixelConfig());
    DetectionLoop loop(DetectionConfig{}, &map, {true, false});
    int64_t t = 0;
    const auto step = [&](const std::vector<Box>& boxes) {
      const DecodedFrame f = frontFrame(boxes, t++);
      map.integrate(f);
      loop.afterIntegrate(f);
    };
    for (int i = 0; i < 3; ++i) step({tableBox(), left});
    for (int i = 0; i < 3; ++i) step({tableBox(), right});
    std::vector<int64_t> tracked;
    for (const auto& s : loop.visibility()->statuses()) tracked.push_back(s.id);
    ASSERT_EQ(tracked.size(), 2u);
    if (restart) {  // the loop's state saved and read back before the merge
      std::stringstream state;
      loop.writeStateTo(state);
      loop.readStateFrom(state);
    }
    step({tableBox(), whole});
    ASSERT_EQ(map.registry().root(uint32_t(tracked[1])), uint32_t(tracked[0]));
    EXPECT_TRUE(loop.visibility()->status(tracked[0]).has_value());
    EXPECT_FALSE(loop.visibility()->status(tracked[1]).has_value()) << "restart " << restart;
    // A frame without a merge keeps it that way.
    step({tableBox(), whole});
    EXPECT_EQ(loop.visibility()->statuses().size(), 1u);
  }
}

// A row of books the earlier pass saw as one (the segmenter's mask spanned them), and the later
// pass without its left third: that part is split off into an instance of its own and reported
// removed; what stays keeps the instance and stays present.
TEST(DetectionLoop, ABookTakenFromARowItsInstanceAlsoCoveredIsSplitOffAndReportedRemoved) {
  const Box wall{Eigen::Vector3d(0.5, -2, 0), Eigen::Vector3d(0.6, 2, 2), "wall", false};
  const Box row{Eigen::Vector3d(0, -0.15, 0.7), Eigen::Vector3d(0.15, 0.15, 0.9), "book"};
  const Box stays{Eigen::Vector3d(0, -0.05, 0.7), Eigen::Vector3d(0.15, 0.15, 0.9), "book"};
  const Box taken{Eigen::Vector3d(0, -0.15, 0.7), Eigen::Vector3d(0.15, -0.05, 0.9), "book"};
  for (bool at_end : {false, true}) {
    DetectionConfig config;
    // Decided 5 frames (5 ms here) after the row left the view, or at the end of input.
    config.part_decision_delay_s = at_end ? 1.0 : 0.005;
    RowRun run(config);
    LabelledMap& map = run.map;
    DetectionLoop& loop = run.loop;
    std::vector<ChangeEvent>& events = run.events;
    const auto step = [&](const std::vector<Box>& boxes, const std::string& session,
                          double target_y = 0) { run.step(boxes, session, target_y); };
    for (int i = 0; i < 8; ++i) step({tableBox(), wall, row}, "t0");
    uint32_t id = 0;
    for (const auto& [root, rec] : map.registry().records())
      if (map.registry().category(rec.class_id).name == "book") id = root;
    ASSERT_NE(id, 0u);
    ASSERT_TRUE(events.empty());
    for (int i = 0; i < 10; ++i) step({tableBox(), wall, stays}, "t1");
    EXPECT_TRUE(events.empty()) << "decided only once the visit is over";
    if (at_end) {
      DetectionLoop::Events last = loop.finish();
      events.insert(events.end(), last.visibility.begin(), last.visibility.end());
      ASSERT_EQ(last.splits.size(), 1u);
    } else {
      for (int i = 0; i < 8; ++i) step({tableBox(), wall, stays}, "t1", 5.0);  // looks away
    }
    ASSERT_EQ(events.size(), 1u) << "at end " << at_end;
    const ChangeEvent& e = events[0];
    EXPECT_EQ(e.kind, ChangeKind::kRemoved);
    EXPECT_EQ(e.category, "book");
    EXPECT_NE(e.instance_id, int64_t(id));
    EXPECT_EQ(e.session_id, "t1");
    EXPECT_GE(e.evidence_frames, 2);
    EXPECT_GT(e.confidence, 0.85f);
    EXPECT_FLOAT_EQ(e.contradicted_fraction, 1.0f);
    EXPECT_EQ(e.last_seen_utime / 1000, 7) << "the last frame of t0 that saw it";
    // Where the taken book was: left of y = -0.05, none of the books that stay.
    EXPECT_GE(e.bbox_min[1], -0.16);
    EXPECT_LE(e.bbox_max[1], -0.03);
    // The map: the part is an instance of its own, removed, that can never join the row again.
    const auto part = uint32_t(e.instance_id);
    ASSERT_TRUE(map.registry().instance(part));
    EXPECT_EQ(map.registry().instance(part)->state, InstanceState::kRemoved);
    EXPECT_EQ(map.registry().instance(id)->state, InstanceState::kPresent);
    EXPECT_TRUE(map.registry().cannotLink(id, part));
    EXPECT_EQ(loop.visibility()->status(part)->state, MonitoredState::kRemoved);
    EXPECT_EQ(loop.visibility()->status(id)->state, MonitoredState::kPresent);
    // More frames of the row that stays: nothing else is decided.
    for (int i = 0; i < 10; ++i) step({tableBox(), wall, stays}, "t1");
    for (int i = 0; i < 8; ++i) step({tableBox(), wall, stays}, "t1", 5.0);
    EXPECT_EQ(events.size(), 1u);
    // The book put back in a later pass (its own mask now): the part is seen again where it was
    // seen gone.
    for (int i = 0; i < 10; ++i) step({tableBox(), wall, taken, stays}, "t2");
    ASSERT_EQ(events.size(), 2u);
    EXPECT_EQ(events[1].kind, ChangeKind::kReturned);
    EXPECT_EQ(events[1].instance_id, int64_t(part));
    EXPECT_EQ(loop.visibility()->status(part)->state, MonitoredState::kPresent);
  }
}

// Two of the row's three books taken: the part seen gone is larger than the rest of the
// instance, whose support keeps the whole-instance evidence from deciding it. The part is
// split off when the rest is at least part_min_kept_share of it (here about half).
TEST(DetectionLoop, APartLargerThanTheRestIsSplitOffWhileTheRestIsSeenThere) {
  const Box wall{Eigen::Vector3d(0.5, -2, 0), Eigen::Vector3d(0.6, 2, 2), "wall", false};
  const Box row{Eigen::Vector3d(0, -0.15, 0.7), Eigen::Vector3d(0.15, 0.15, 0.9), "book"};
  const Box stays{Eigen::Vector3d(0, 0.05, 0.7), Eigen::Vector3d(0.15, 0.15, 0.9), "book"};
  for (double kept_share : {0.25, 1.0}) {
    DetectionConfig config;
    config.part_decision_delay_s = 0.005;
    config.part_min_kept_share = kept_share;
    RowRun run(config);
    for (int i = 0; i < 8; ++i) run.step({tableBox(), wall, row}, "t0");
    for (int i = 0; i < 10; ++i) run.step({tableBox(), wall, stays}, "t1");
    for (int i = 0; i < 8; ++i) run.step({tableBox(), wall, stays}, "t1", 5.0);  // looks away
    if (kept_share > 0.5) {
      EXPECT_TRUE(run.events.empty()) << "the rest smaller than the part: no part";
      continue;
    }
    ASSERT_EQ(run.events.size(), 1u);
    const ChangeEvent& e = run.events[0];
    EXPECT_EQ(e.kind, ChangeKind::kRemoved);
    // Where the taken books were: left of y = 0.05.
    EXPECT_GE(e.bbox_min[1], -0.16);
    EXPECT_LE(e.bbox_max[1], 0.07);
    EXPECT_GT(e.bbox_max[1] - e.bbox_min[1], 0.1) << "both books";
  }
}

// The same book taken away, with the visit still going on when the pass ends: the next pass's
// first frame decides the part on t1's evidence, and the REMOVED is t1's, stamped with its last
// frame, though that next frame is one the detector takes no evidence from (its pose unsettled
// or not, the part is decided before it).
TEST(DetectionLoop, APartLeftUndecidedAtAPassEndIsThatPasssRemoval) {
  const Box wall{Eigen::Vector3d(0.5, -2, 0), Eigen::Vector3d(0.6, 2, 2), "wall", false};
  const Box row{Eigen::Vector3d(0, -0.15, 0.7), Eigen::Vector3d(0.15, 0.15, 0.9), "book"};
  const Box stays{Eigen::Vector3d(0, -0.05, 0.7), Eigen::Vector3d(0.15, 0.15, 0.9), "book"};
  LabelledMap map(everyPixelConfig());
  DetectionLoop loop(DetectionConfig{}, &map, {true, false});  // parts decided 1 s after a visit
  int64_t t = 0;
  std::vector<ChangeEvent> events;
  std::vector<DetectionLoop::Split> splits;
  const auto step = [&](const std::vector<Box>& boxes, const std::string& session) {
    const DecodedFrame f =
        renderBoxes(boxes, test::frontView(int(t)), t, t * 1000, session, 128, 96, 106.0);
    ++t;
    map.integrate(f);
    DetectionLoop::Events ev = loop.afterIntegrate(f);
    events.insert(events.end(), ev.visibility.begin(), ev.visibility.end());
    splits.insert(splits.end(), ev.splits.begin(), ev.splits.end());
  };
  for (int i = 0; i < 8; ++i) step({tableBox(), wall, row}, "t0");
  for (int i = 0; i < 10; ++i) step({tableBox(), wall, stays}, "t1");
  EXPECT_TRUE(events.empty());
  const int64_t t1_last = (t - 1) * 1000;
  step({tableBox(), wall, stays}, "t2");
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, ChangeKind::kRemoved);
  EXPECT_EQ(events[0].session_id, "t1");
  EXPECT_EQ(events[0].utime, t1_last);
  // Its evidence is t1's, read before t1's rays became the earlier passes' rays.
  EXPECT_GE(events[0].evidence_frames, 2);
  EXPECT_GT(events[0].confidence, 0.85f);
  EXPECT_GE(events[0].first_evidence_utime, 8000);  // t1's first frame
  ASSERT_EQ(splits.size(), 1u);
  EXPECT_EQ(splits[0].utime, t1_last);
  EXPECT_EQ(loop.visibility()->lastFrame().session_id, "t2");
}

// The same later pass seeing the whole row: no part is gone.
TEST(DetectionLoop, ARowSeenWholeAgainIsNotSplit) {
  const Box wall{Eigen::Vector3d(0.5, -2, 0), Eigen::Vector3d(0.6, 2, 2), "wall", false};
  const Box row{Eigen::Vector3d(0, -0.15, 0.7), Eigen::Vector3d(0.15, 0.15, 0.9), "book"};
  LabelledMap map(everyPixelConfig());
  DetectionLoop loop(DetectionConfig{}, &map, {true, false});
  int64_t t = 0;
  std::vector<ChangeEvent> events;
  for (const std::string session : {"t0", "t1"})
    for (int i = 0; i < 10; ++i) {
      const DecodedFrame f = renderBoxes({tableBox(), wall, row}, test::frontView(int(t)), t,
                                         t * 1000, session, 128, 96, 106.0);
      ++t;
      map.integrate(f);
      auto ev = loop.afterIntegrate(f).visibility;
      events.insert(events.end(), ev.begin(), ev.end());
    }
  DetectionLoop::Events last = loop.finish();
  EXPECT_TRUE(events.empty());
  EXPECT_TRUE(last.visibility.empty());
  EXPECT_TRUE(last.splits.empty());
}

// The input ends two frames into the later pass's visit to a cup that is gone: the end of the
// input cuts the visit short and does not decide it (VisibilityDetector::visitSawItGone), while
// looking elsewhere for part_decision_delay_s does.
TEST(DetectionLoop, AShortVisitIsDecidedWhenTheCameraLooksAwayNotWhenTheInputEnds) {
  const Box wall{Eigen::Vector3d(0.5, -2, 0), Eigen::Vector3d(0.6, 2, 2), "wall", false};
  const Box cup{Eigen::Vector3d(0.02, -0.05, 0.7), Eigen::Vector3d(0.1, 0.05, 0.8), "cup"};
  for (bool look_away : {false, true}) {
    SCOPED_TRACE(look_away ? "looks away" : "input ends");
    LabelledMap map(everyPixelConfig());
    DetectionLoop loop(DetectionConfig{}, &map, {true, false});
    int64_t t = 0;
    std::vector<ChangeEvent> events;
    const auto step = [&](const std::vector<Box>& boxes, const std::string& session,
                          double target_y) {
      const DecodedFrame f = renderBoxes(boxes, test::frontView(int(t), target_y), t, t * 100000,
                                         session, 128, 96, 106.0);
      ++t;
      map.integrate(f);
      auto ev = loop.afterIntegrate(f).visibility;
      events.insert(events.end(), ev.begin(), ev.end());
    };
    for (int i = 0; i < 10; ++i) step({tableBox(), wall, cup}, "t0", 0.0);
    ASSERT_EQ(loop.visibility()->statuses().size(), 1u);
    const int64_t id = loop.visibility()->statuses()[0].id;
    for (int i = 0; i < 2; ++i) step({tableBox(), wall}, "t1", 0.0);
    EXPECT_TRUE(events.empty());
    // 1.5 s looking 3 m to the side (frames 0.1 s apart): the visit is over.
    if (look_away)
      for (int i = 0; i < 15; ++i) step({tableBox(), wall}, "t1", 3.0);
    const DetectionLoop::Events last = loop.finish();
    EXPECT_TRUE(last.visibility.empty());
    ASSERT_EQ(events.size(), look_away ? 1u : 0u);
    EXPECT_EQ(loop.visibility()->status(id)->state == MonitoredState::kRemoved, look_away);
    if (!look_away) continue;
    EXPECT_EQ(events[0].kind, ChangeKind::kRemoved);
    EXPECT_EQ(events[0].instance_id, id);
  }
}

// A cup the earlier pass showed in 4 frames only, confirmed when that pass ends (the first frame
// of the next: InstanceRegistry::confirmApartAtPassEnd). No segment of the later pass is on it,
// since it is gone, so the loop learns of it from the map (takeConfirmedAtPassEnd), not from the
// frame's segments, and reports it removed.
TEST(DetectionLoop, AnInstanceConfirmedAtAPassEndIsMonitoredWithoutASegmentOnIt) {
  const Box wall{Eigen::Vector3d(0.5, -2, 0), Eigen::Vector3d(0.6, 2, 2), "wall", false};
  const Box cup{Eigen::Vector3d(0.0, -0.05, 0.7), Eigen::Vector3d(0.1, 0.05, 0.82), "cup"};
  MappingConfig mapping = everyPixelConfig();
  mapping.min_frames = 6;  // 4 frames: only the pass end confirms it
  mapping.n_discard = 100;
  LabelledMap map(mapping);
  DetectionLoop loop(DetectionConfig{}, &map, {true, false});
  std::vector<ChangeEvent> events;
  int64_t t = 0;
  const auto step = [&](const std::vector<Box>& boxes, const std::string& session) {
    const DecodedFrame f = renderBoxes(boxes, test::frontView(int(t)), t, t * 33333, session, 128,
                                       96, 106.0, 100 * t + 1);
    ++t;
    map.integrate(f);
    auto ev = loop.afterIntegrate(f).visibility;
    events.insert(events.end(), ev.begin(), ev.end());
  };
  for (int i = 0; i < 4; ++i) step({tableBox(), wall, cup}, "t0");
  uint32_t id = 0;
  for (const auto& [root, rec] : map.registry().records())
    if (map.registry().category(rec.class_id).name == "cup") id = root;
  ASSERT_NE(id, 0u);
  ASSERT_FALSE(map.registry().instance(id)->confirmed());
  EXPECT_FALSE(loop.visibility()->status(id).has_value());
  step({tableBox(), wall}, "t1");
  ASSERT_TRUE(map.registry().instance(id)->confirmed());
  EXPECT_TRUE(loop.visibility()->status(id).has_value()) << "monitored from the pass end on";
  EXPECT_TRUE(map.takeConfirmedAtPassEnd().empty()) << "the loop took it";
  for (int i = 0; i < 9; ++i) step({tableBox(), wall}, "t1");
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, ChangeKind::kRemoved);
  EXPECT_EQ(events[0].instance_id, int64_t(id));
  EXPECT_EQ(events[0].session_id, "t1");
  EXPECT_EQ(events[0].last_seen_utime, 3 * 33333) << "the last frame of t0";
  EXPECT_FLOAT_EQ(events[0].observed_fraction, 1.0f);
  EXPECT_EQ(loop.visibility()->status(id)->state, MonitoredState::kRemoved);
}

// A later pass that stands still: every frame after the first sees from where it did, so it
// repeats that frame's rays (DetectionConfig::evidence_min_step, VisibilityDetector::
// repeatsView). One frame of evidence is not min_evidence_frames: the gone cup is not reported
// however many such frames come, nor after a restart between them (the view is in the saved
// state). With the gate off, or a camera that moves, the same pass reports it.
TEST(DetectionLoop, FramesRepeatingTheLastViewGiveNoEvidenceAlsoAfterARestart) {
  const Box wall{Eigen::Vector3d(0.5, -2, 0), Eigen::Vector3d(0.6, 2, 2), "wall", false};
  const Box cup{Eigen::Vector3d(0.02, -0.05, 0.7), Eigen::Vector3d(0.1, 0.05, 0.8), "cup"};
  struct Case {
    const char* name;
    double min_step;  // m (the turn limit is 3 degrees, or 0 with it)
    bool moving;      // the later pass walks 5 cm a frame; else it stands still
    bool restart;     // the loop's state saved and read back after the later pass's first frame
    size_t removed;   // REMOVED events expected
  };
  for (const Case& c :
       {Case{"still", 0.03, false, false, 0}, Case{"still, restart", 0.03, false, true, 0},
        Case{"still, gate off", 0.0, false, false, 1}, Case{"moving", 0.03, true, false, 1}}) {
    SCOPED_TRACE(c.name);
    DetectionConfig config;
    config.evidence_min_step = c.min_step;
    config.evidence_min_turn_deg = c.min_step > 0 ? 3.0 : 0.0;
    LabelledMap map(everyPixelConfig());
    DetectionLoop loop(config, &map, {true, false});
    std::vector<ChangeEvent> events;
    int64_t t = 0;
    int repeated = 0;
    const auto step = [&](const std::vector<Box>& boxes, const std::string& session,
                          const Eigen::Isometry3d& pose) {
      const DecodedFrame f =
          renderBoxes(boxes, pose, t, t * 33333, session, 128, 96, 106.0, 100 * t + 1);
      ++t;
      map.integrate(f);
      const DetectionLoop::Events out = loop.afterIntegrate(f);
      repeated += out.repeated_view ? 1 : 0;
      events.insert(events.end(), out.visibility.begin(), out.visibility.end());
    };
    for (int i = 0; i < 10; ++i) step({tableBox(), wall, cup}, "t0", test::frontView(i));
    ASSERT_EQ(loop.visibility()->statuses().size(), 1u);
    const int64_t id = loop.visibility()->statuses()[0].id;
    const int earlier_repeated = repeated;
    for (int i = 0; i < 12; ++i) {
      Eigen::Isometry3d pose = test::frontView(0);
      if (c.moving) pose.translation().y() += 0.05 * i;
      step({tableBox(), wall}, "t1", pose);
      if (i == 0 && c.restart) {
        std::stringstream state;
        loop.writeStateTo(state);
        // A saved view whose pose is not finite is refused, naming it (the eye's x, -0.8 m,
        // is the first such double in the state).
        std::string bad = state.str();
        const double eye_x = pose.translation().x(), nan = std::nan("");
        const size_t at = bad.find(std::string(reinterpret_cast<const char*>(&eye_x), 8));
        ASSERT_NE(at, std::string::npos);
        bad.replace(at, 8, std::string(reinterpret_cast<const char*>(&nan), 8));
        std::istringstream corrupt(bad);
        try {
          DetectionLoop(config, &map, {true, false}).readStateFrom(corrupt);
          ADD_FAILURE() << "a non-finite view pose was read";
        } catch (const std::runtime_error& e) {
          EXPECT_NE(std::string(e.what()).find("view pose"), std::string::npos) << e.what();
        }
        loop.readStateFrom(state);
      }
    }
    const DetectionLoop::Events last = loop.finish();
    events.insert(events.end(), last.visibility.begin(), last.visibility.end());
    // The later pass's first frame is a new pass's: it always gives evidence.
    EXPECT_EQ(repeated - earlier_repeated, c.min_step > 0 && !c.moving ? 11 : 0);
    EXPECT_EQ(loop.repeatedViewFrames(), repeated);
    ASSERT_EQ(events.size(), c.removed);
    if (c.removed == 0) continue;
    EXPECT_EQ(events[0].kind, ChangeKind::kRemoved);
    EXPECT_EQ(events[0].instance_id, id);
  }
}

// A cup the earlier pass showed in three frames: too few to confirm it (min_frames 6, no pass-end
// confirmation), so no event can name it, and the later pass sees it gone. The detection loop
// watches it from the later pass's first frame (DetectionConfig::watch_tentative_min_frames,
// VisibilityDetector::watchTentative) and reports it REMOVED, which confirms it in the map. The
// same cup relabelled (a bottle's mask on the same surface: nothing seen through) or still
// there is not reported, nor with the watch off; the watch is in the saved state, so a restart
// does not turn the relabelled cup into a confirmed instance's REMOVED.
TEST(DetectionLoop, ATentativeInstanceOfThePassBeforeIsReportedRemovedWhenSeenThrough) {
  const Box wall{Eigen::Vector3d(0.5, -2, 0), Eigen::Vector3d(0.6, 2, 2), "wall", false};
  const Box cup{Eigen::Vector3d(0.0, -0.05, 0.7), Eigen::Vector3d(0.1, 0.05, 0.82), "cup"};
  Box bottle = cup;
  bottle.category = "bottle";
  struct Case {
    const char* name;
    int min_frames;                // watch_tentative_min_frames
    std::vector<Box> later_boxes;  // besides the table and the wall
    bool restart;                  // the loop's state saved and read back after t1's first frame
    bool removed;                  // REMOVED of the cup expected
  };
  for (const Case& c :
       {Case{"gone", 3, {}, false, true}, Case{"gone, restart", 3, {}, true, true},
        Case{"watch off", 0, {}, false, false}, Case{"watched from 4 frames", 4, {}, false, false},
        Case{"relabelled", 3, {bottle}, false, false},
        Case{"relabelled, restart", 3, {bottle}, true, false},
        Case{"still there", 3, {cup}, false, false}}) {
    SCOPED_TRACE(c.name);
    MappingConfig mapping = everyPixelConfig();
    mapping.min_frames = 6;
    mapping.n_discard = 100;
    mapping.confirm_apart_points_share = 0;
    mapping.confirm_apart_large_points_share = 0;
    LabelledMap map(mapping);
    DetectionConfig config;
    config.watch_tentative_min_frames = c.min_frames;
    DetectionLoop loop(config, &map, {true, false});
    std::vector<ChangeEvent> events;
    int64_t t = 0;
    const auto step = [&](std::vector<Box> boxes, const std::string& session) {
      boxes.push_back(tableBox());
      boxes.push_back(wall);
      const DecodedFrame f = renderBoxes(boxes, test::frontView(int(t)), t, t * 33333, session, 128,
                                         96, 106.0, 100 * t + 1);
      ++t;
      map.integrate(f);
      const DetectionLoop::Events out = loop.afterIntegrate(f);
      events.insert(events.end(), out.visibility.begin(), out.visibility.end());
    };
    for (int i = 0; i < 3; ++i) step({cup}, "t0");
    uint32_t id = 0;
    for (const auto& [root, rec] : map.registry().records())
      if (map.registry().category(rec.class_id).name == "cup") id = root;
    ASSERT_NE(id, 0u);
    ASSERT_GE(map.registry().instance(id)->equivalent_points, config.watch_tentative_min_points);
    for (int i = 0; i < 10; ++i) {
      step(c.later_boxes, "t1");
      if (i == 0) {
        ASSERT_FALSE(map.registry().instance(id)->confirmed());
        EXPECT_EQ(loop.visibility()->watchesTentative(id), c.min_frames == 3) << "from t1 on";
      }
      if (i == 0 && c.restart) {
        std::stringstream state;
        loop.writeStateTo(state);
        loop.readStateFrom(state);
        EXPECT_TRUE(loop.visibility()->watchesTentative(id));
      }
    }
    const DetectionLoop::Events last = loop.finish();
    events.insert(events.end(), last.visibility.begin(), last.visibility.end());
    size_t cup_removed = 0;
    for (const ChangeEvent& e : events) {
      if (e.instance_id != int64_t(id)) continue;  // the bottle's ADDED where the cup stood
      EXPECT_NE(e.kind, ChangeKind::kAdded) << "a watched instance is no candidate for ADDED";
      if (e.kind == ChangeKind::kRemoved) ++cup_removed;
    }
    EXPECT_EQ(cup_removed, c.removed ? 1u : 0u);
    if (!c.removed) continue;
    ASSERT_EQ(events.size(), 1u);
    EXPECT_EQ(events[0].session_id, "t1");
    EXPECT_EQ(events[0].last_seen_utime, 2 * 33333) << "the last frame of t0";
    EXPECT_EQ(map.registry().instance(id)->state, InstanceState::kRemoved) << "confirmed so";
    EXPECT_FALSE(loop.visibility()->watchesTentative(id));
    EXPECT_EQ(loop.visibility()->status(id)->state, MonitoredState::kRemoved);
  }
}

}  // namespace
}  // namespace changemon
