// The visibility detector on hand-built scenes: a camera at the origin looking down +z at a wall
// 3 m away; objects are footprints (front faces) 1.5 m in front of it, painted into the frames.
#include "detection/visibility_detector.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>

#include "detection/core/view_history_prior_views.h"
#include "mapping/io/binary_stream.h"
#include "tests/support/synthetic_frame.h"

namespace changemon {
namespace {

using test::SyntheticFrame;
using test::voxelBlock;

constexpr int kW = 160, kH = 120;
constexpr double kFx = 200;
constexpr double kVoxel = 0.02;
constexpr int64_t kFramePeriod = 16667;

// Pixel column of world x at depth 1.5 m (camera at the origin): u = 200 x / 1.5 + 79.5.
struct Object {
  int64_t id;
  std::string category;
  double x0, x1;  // world x extent of the voxel centres; y from -0.04 to 0.04
  int u0, u1;     // pixel columns of its surface
};
// Two books touching side by side, and a cup further left.
const Object kBookA{1, "book", -0.06, -0.02, 70, 78};
const Object kBookB{2, "book", 0.0, 0.04, 79, 87};
const Object kCup{3, "cup", -0.30, -0.26, 38, 46};
constexpr int kV0 = 52, kV1 = 67;

MonitoredInstance instanceOf(const Object& o, int64_t first_seen = 1000000) {
  MonitoredInstance m;
  m.id = o.id;
  m.category = o.category;
  m.voxels = voxelBlock({o.x0, -0.04, 1.5}, {o.x1, 0.04, 1.5}, kVoxel);
  m.bbox = Eigen::AlignedBox3d(Eigen::Vector3d(o.x0 - 0.01, -0.05, 1.49),
                               Eigen::Vector3d(o.x1 + 0.01, 0.05, 1.51));
  m.voxel_size = kVoxel;
  m.first_seen_utime = first_seen;
  m.last_seen_utime = first_seen;
  m.first_session = "t0";
  return m;
}

// Builds frames of one session with a given set of objects present.
class Session {
 public:
  Session(std::string id, int64_t start_utime) : id_(std::move(id)), utime_(start_utime) {}
  DecodedFrame frame(const std::vector<Object>& present,
                     const std::function<void(SyntheticFrame&)>& extra = nullptr) {
    SyntheticFrame s(kW, kH, kFx, Eigen::Isometry3d::Identity(), 3.0f);
    for (const Object& o : present) s.paint(o.u0, o.u1, kV0, kV1, 1.5f, o.category);
    if (extra) extra(s);
    DecodedFrame f = s.frame();
    f.session_id = id_;
    f.utime = utime_;
    f.seq = seq_++;
    utime_ += kFramePeriod;
    return f;
  }

 private:
  std::string id_;
  int64_t utime_;
  int64_t seq_ = 0;
};

std::vector<ChangeEvent> run(VisibilityDetector& d, Session& s, int frames,
                             const std::vector<Object>& present,
                             const std::function<void(SyntheticFrame&)>& extra = nullptr) {
  std::vector<ChangeEvent> all;
  for (int i = 0; i < frames; ++i) {
    auto events = d.processFrame(s.frame(present, extra));
    all.insert(all.end(), events.begin(), events.end());
  }
  return all;
}

TEST(VisibilityDetector, RemovesOnlyTheRemovedOfTwoTouchingBooks) {
  VisibilityDetector d{DetectionConfig{}};
  d.upsertInstance(instanceOf(kBookA));
  d.upsertInstance(instanceOf(kBookB));
  Session t0("t0", 1000000), t1("t1", 9000000);
  EXPECT_TRUE(run(d, t0, 30, {kBookA, kBookB}).empty());
  EXPECT_EQ(d.status(1)->state, MonitoredState::kPresent);

  std::vector<ChangeEvent> events;
  int decided_at = -1;
  for (int i = 0; i < 30; ++i) {
    auto ev = d.processFrame(t1.frame({kBookB}));  // book A taken away
    if (!ev.empty() && decided_at < 0) decided_at = i;
    events.insert(events.end(), ev.begin(), ev.end());
  }
  ASSERT_EQ(events.size(), 1u);
  const ChangeEvent& e = events[0];
  EXPECT_EQ(e.kind, ChangeKind::kRemoved);
  EXPECT_EQ(e.instance_id, 1);
  EXPECT_EQ(e.category, "book");
  EXPECT_LE(decided_at, 6);  // a few frames, not seconds
  EXPECT_GE(e.confidence, 0.95f);
  EXPECT_FLOAT_EQ(e.observed_fraction, 1.0f);
  EXPECT_FLOAT_EQ(e.contradicted_fraction, 1.0f);
  EXPECT_GE(e.evidence_frames, 3);
  EXPECT_EQ(e.voxel_count, 15);
  EXPECT_EQ(e.session_id, "t1");
  EXPECT_EQ(e.utime, 9000000 + decided_at * kFramePeriod);
  EXPECT_EQ(e.first_evidence_utime, 9000000);
  EXPECT_EQ(e.last_seen_utime, 1000000 + 29 * kFramePeriod);  // last t0 frame
  EXPECT_NEAR(e.bbox_min[0], -0.07,
              1e-6);  // A's face: its voxel centres (floats) less half a voxel
  EXPECT_EQ(d.status(1)->state, MonitoredState::kRemoved);
  EXPECT_EQ(d.status(2)->state, MonitoredState::kPresent);
}

// A tentative instance where book A stood (watchTentative), which the map never confirmed. The
// later pass sees through two thirds of it and shows another book's instance (cannot-linked
// with it) over the rest: a third of what those frames showed is another object of its class,
// more than watch_tentative_max_other_object 0.25 (a halo of mask bleed in front of an object
// that stays). It is not reported; with that limit at 1, or as a confirmed instance, it is.
TEST(VisibilityDetector, AWatchedInstanceMostlyShowingAnotherObjectIsNotReportedRemoved) {
  struct Case {
    const char* name;
    double max_other_object;
    bool watched;
    bool removed;
  };
  for (const Case& c : {Case{"watched", 0.25, true, false}, Case{"limit 1", 1.0, true, true},
                        Case{"confirmed", 0.25, false, true}}) {
    SCOPED_TRACE(c.name);
    DetectionConfig config;
    config.watch_tentative_max_other_object = c.max_other_object;
    VisibilityDetector d{config};
    Session t0("t0", 1000000), t1("t1", 9000000);
    d.processFrame(t0.frame({}));  // t0 is a pass before t1
    if (c.watched) {
      d.watchTentative(instanceOf(kBookA));
    } else {
      d.upsertInstance(instanceOf(kBookA));
      d.creditMapSupport(kBookA.id);
    }
    const std::vector<uint32_t> segment_instances = {0, 9};  // the book segment: instance 9
    const auto distinct = [](uint32_t, uint32_t) { return true; };
    std::vector<ChangeEvent> events;
    for (int i = 0; i < 30; ++i) {
      // The other book covers the columns of A's left voxels (x = -0.06 m: u 71.5).
      const DecodedFrame f =
          t1.frame({}, [](SyntheticFrame& s) { s.paint(70, 72, kV0, kV1, 1.5f, "book"); });
      const auto ev = d.processFrame(f, &segment_instances, distinct);
      events.insert(events.end(), ev.begin(), ev.end());
    }
    ASSERT_EQ(events.size(), c.removed ? 1u : 0u);
    if (c.removed) {
      EXPECT_EQ(events[0].instance_id, kBookA.id);
    }
    EXPECT_EQ(d.watchesTentative(kBookA.id), c.watched && !c.removed);
  }
}

TEST(VisibilityDetector, ANewPassStartsFromTheNeutralPriorNotFromTheLastPassesSupport) {
  // Within a pass, a few frames seeing through a book just seen (a moment's misregistration)
  // start from the lower clamp and remove nothing; the next pass starts from P(absent) = 1/2,
  // so the book taken away between passes is removed after min_evidence_frames frames.
  VisibilityDetector d{DetectionConfig{}};
  d.upsertInstance(instanceOf(kBookA));
  Session t0("t0", 1000000), t1("t1", 9000000);
  EXPECT_TRUE(run(d, t0, 20, {kBookA}).empty());
  EXPECT_TRUE(run(d, t0, 3, {}).empty());
  EXPECT_LT(d.status(1)->confidence, 0.75);
  EXPECT_TRUE(run(d, t0, 20, {kBookA}).empty());
  std::vector<InstanceFrameTrace> traces;
  d.setTrace({[&traces](const InstanceFrameTrace& t) { traces.push_back(t); }, nullptr});
  const auto events = run(d, t1, 3, {});
  ASSERT_EQ(traces.size(), 3u);
  EXPECT_NEAR(traces[0].log_odds, 1.0, 1e-9);  // 0, then one fully seen-through frame
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, ChangeKind::kRemoved);
  EXPECT_EQ(events[0].evidence_frames, DetectionConfig{}.min_evidence_frames);
}

// Book A's instance also took in a strip of the shelf beside it, 10 voxel columns against the
// book's 3, from masks that bled onto the shelf. The earlier pass saw the strip as shelf in two
// frames of three. The later pass sees it as shelf in every frame, with the book still there:
// counted, the strip's other-class evidence outweighs the book's support and removes the
// instance; it was like that before, so it shows no change.
TEST(VisibilityDetector, PositionsTheEarlierPassOftenSawGoneAreNoEvidenceOfAbsence) {
  const Object strip{1, "book", -0.26, -0.08, 44, 69};
  MonitoredInstance a = instanceOf(kBookA);
  a.voxels = voxelBlock({strip.x0, -0.04, 1.5}, {kBookA.x1, 0.04, 1.5}, kVoxel);
  a.bbox.min().x() = strip.x0 - 0.01;
  auto removals = [&](const DetectionConfig& config) {
    VisibilityDetector d{config};
    d.upsertInstance(a);
    Session t0("t0", 1000000), t1("t1", 9000000);
    int frame = 0;
    auto bleed = [&](SyntheticFrame& s) {
      s.paint(strip.u0, strip.u1, kV0, kV1, 1.5f, frame++ % 3 == 0 ? "book" : "shelf");
    };
    EXPECT_TRUE(run(d, t0, 30, {kBookA}, bleed).empty()) << "the earlier pass removes nothing";
    auto shelf = [&](SyntheticFrame& s) { s.paint(strip.u0, strip.u1, kV0, kV1, 1.5f, "shelf"); };
    return run(d, t1, 40, {kBookA}, shelf);
  };
  EXPECT_TRUE(removals(DetectionConfig{}).empty());
  DetectionConfig off;
  off.earlier_gone_share = 0;
  const std::vector<ChangeEvent> counted = removals(off);
  ASSERT_EQ(counted.size(), 1u) << "counted, the strip removes the instance";
  EXPECT_EQ(counted[0].kind, ChangeKind::kRemoved);
}

TEST(VisibilityDetector, RemovedObjectPutBackGivesReturned) {
  VisibilityDetector d{DetectionConfig{}};
  d.upsertInstance(instanceOf(kBookA));
  d.upsertInstance(instanceOf(kBookB));
  Session t0("t0", 1000000), t1("t1", 9000000), t2("t2", 20000000);
  run(d, t0, 20, {kBookA, kBookB});
  auto removed = run(d, t1, 20, {kBookB});
  ASSERT_EQ(removed.size(), 1u);
  auto returned = run(d, t2, 20, {kBookA, kBookB});
  ASSERT_EQ(returned.size(), 1u);
  EXPECT_EQ(returned[0].kind, ChangeKind::kReturned);
  EXPECT_EQ(returned[0].instance_id, 1);
  EXPECT_EQ(returned[0].session_id, "t2");
  EXPECT_GE(returned[0].evidence_frames, 3);
  EXPECT_GT(returned[0].confidence, 0.5f);
  EXPECT_EQ(d.status(1)->state, MonitoredState::kPresent);
}

TEST(VisibilityDetector, AnObjectSeenBackAfterARemovalCanBeRemovedAgain) {
  // The frames that saw it gone before its REMOVED are forgotten when it is seen back: they
  // were its absence then, not mask bleed. The rule is made sensitive here (any earlier gone
  // frame, 5 % of them) so that remembered, those frames would hide the next removal.
  DetectionConfig config;
  config.earlier_gone_share = 0.05;
  config.earlier_gone_min_frames = 1;
  VisibilityDetector d{config};
  d.upsertInstance(instanceOf(kBookA));
  Session t0("t0", 1000000), t1("t1", 9000000), t2("t2", 20000000), t3("t3", 30000000);
  run(d, t0, 20, {kBookA});
  ASSERT_EQ(run(d, t1, 20, {}).size(), 1u);
  auto returned = run(d, t2, 20, {kBookA});
  ASSERT_EQ(returned.size(), 1u);
  ASSERT_EQ(returned[0].kind, ChangeKind::kReturned);
  auto again = run(d, t3, 20, {});
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].kind, ChangeKind::kRemoved);
}

TEST(VisibilityDetector, AnInstanceThatKeepsComingBackStopsFlipping) {
  // Seen through for 6 frames, supported for 6, again and again (what one viewpoint and the next
  // say of an instance spanning two books): each RETURNED doubles the absent evidence the next
  // REMOVED needs, so it flips at most twice, and a long absence is still reported.
  VisibilityDetector d{DetectionConfig{}};
  d.upsertInstance(instanceOf(kBookA));
  Session t0("t0", 1000000);
  run(d, t0, 20, {kBookA});
  int removed = 0, returned = 0;
  for (int cycle = 0; cycle < 10; ++cycle) {
    for (const ChangeEvent& e : run(d, t0, 6, {}))
      removed += e.kind == ChangeKind::kRemoved ? 1 : 0;
    for (const ChangeEvent& e : run(d, t0, 6, {kBookA}))
      returned += e.kind == ChangeKind::kReturned ? 1 : 0;
  }
  EXPECT_GE(removed, 1);
  EXPECT_LE(removed, 2);
  EXPECT_EQ(returned, removed);
  EXPECT_EQ(d.status(1)->state, MonitoredState::kPresent);
  const auto gone = run(d, t0, 40, {});
  ASSERT_EQ(gone.size(), 1u);
  EXPECT_EQ(gone[0].kind, ChangeKind::kRemoved);
  EXPECT_GE(gone[0].evidence_frames, 3 << removed);
}

TEST(VisibilityDetector, NeverReobservedObjectIsNeverRemoved) {
  VisibilityDetector d{DetectionConfig{}};
  MonitoredInstance far_away = instanceOf(kBookA);
  for (auto& v : far_away.voxels) v.z() = -v.z();  // behind the camera in every frame
  far_away.bbox = Eigen::AlignedBox3d(Eigen::Vector3d(-0.07, -0.05, -1.51),
                                      Eigen::Vector3d(-0.01, 0.05, -1.49));
  d.upsertInstance(far_away);
  Session t0("t0", 1000000), t1("t1", 9000000);
  EXPECT_TRUE(run(d, t0, 10, {}).empty());
  EXPECT_TRUE(run(d, t1, 100, {}).empty());
  EXPECT_EQ(d.status(1)->state, MonitoredState::kUnverified);
  EXPECT_EQ(d.lastFrameStats().in_view, 0);  // culled by the frustum test
  EXPECT_EQ(d.lastFrameStats().voxels_checked, 0);
}

// A cup at the edge of the later pass's view: two frames see it gone, then the camera looks away
// (here: no usable depth). Two frames never reach removed_confidence; once the visit has been
// over part_decision_delay_s, the visit decides, on all it saw. The end of the input does not.
TEST(VisibilityDetector, AShortVisitThatSawItGoneThroughoutRemovesItWhenTheVisitIsOver) {
  const auto blind = [](SyntheticFrame& s) { s.setConfidence(0, kW - 1, 0, kH - 1, 0); };
  const int delay_frames = int(DetectionConfig{}.part_decision_delay_s * 1e6 / kFramePeriod);
  struct Case {
    const char* what;
    double visit_end_confidence;
    int gone_frames;
    int present_u1;  // the visit saw the cup's columns 38..present_u1 there (37: none)
    size_t removed;
  };
  for (const Case& c :
       {Case{"two frames see it gone", 0.8, 2, 37, 1}, Case{"the rule off", 0.0, 2, 37, 0},
        Case{"the visit less sure than asked", 0.9, 2, 37, 0},
        Case{"one frame sees it gone", 0.7, 1, 37, 0},
        Case{"a fifth of it is there", 0.8, 6, 39, 0}}) {
    SCOPED_TRACE(c.what);
    DetectionConfig config;
    config.visit_end_confidence = c.visit_end_confidence;
    VisibilityDetector d(config);
    d.upsertInstance(instanceOf(kCup));
    Session t0("t0", 1000000), t1("t1", 9000000);
    run(d, t0, 10, {kCup});
    const Object part_of_cup{3, "cup", -0.30, -0.26, 38, c.present_u1};
    EXPECT_TRUE(run(d, t1, c.gone_frames,
                    c.present_u1 >= 38 ? std::vector<Object>{part_of_cup} : std::vector<Object>{})
                    .empty());
    // Sure enough of the absence (and, for one frame, of the rule's P): what stops those two is
    // the share of the visit that saw it gone, and the count of frames.
    if (c.present_u1 >= 38 || c.gone_frames == 1) {
      EXPECT_GE(d.status(3)->confidence, c.visit_end_confidence);
    }
    EXPECT_LT(d.status(3)->confidence, config.removed_confidence);
    // Looking away: nothing is decided while the visit may go on.
    EXPECT_TRUE(run(d, t1, delay_frames - 2, {}, blind).empty());
    const std::vector<ChangeEvent> events = run(d, t1, 4, {}, blind);
    ASSERT_EQ(events.size(), c.removed);
    EXPECT_EQ(d.status(3)->state == MonitoredState::kRemoved, c.removed == 1);
    if (c.removed == 0) continue;
    const ChangeEvent& e = events[0];
    EXPECT_EQ(e.kind, ChangeKind::kRemoved);
    EXPECT_EQ(e.instance_id, 3);
    EXPECT_GE(e.confidence, 0.8f);  // the visit's P(absent), reported as it is
    EXPECT_LT(e.confidence, 0.95f);
    EXPECT_EQ(e.evidence_frames, 2);
    EXPECT_FLOAT_EQ(e.observed_fraction, 1.0f);
    EXPECT_FLOAT_EQ(e.contradicted_fraction, 1.0f);
    EXPECT_EQ(e.first_evidence_utime, 9000000);
    EXPECT_GE(e.utime, 9000000 + (1 + delay_frames) * kFramePeriod);
  }
  // The input ends during the visit: it was cut short, not over, and decides nothing.
  VisibilityDetector d{DetectionConfig{}};
  d.upsertInstance(instanceOf(kCup));
  Session t0("t0", 1000000), t1("t1", 9000000);
  run(d, t0, 10, {kCup});
  EXPECT_TRUE(run(d, t1, 2, {}).empty());
  EXPECT_TRUE(d.finishParts().empty());
  EXPECT_NE(d.status(3)->state, MonitoredState::kRemoved);
  EXPECT_TRUE(run(d, t1, 2, {}, blind).empty());  // nor later, for it
  EXPECT_NE(d.status(3)->state, MonitoredState::kRemoved);

  // An instance the detector never saw there (the earlier pass looked elsewhere): the short
  // visit is no evidence of a change.
  VisibilityDetector unseen{DetectionConfig{}};
  unseen.upsertInstance(instanceOf(kCup));
  Session u0("t0", 1000000), u1("t1", 9000000);
  run(unseen, u0, 10, {}, blind);
  EXPECT_TRUE(run(unseen, u1, 2, {}).empty());
  EXPECT_TRUE(run(unseen, u1, delay_frames + 4, {}, blind).empty());
  EXPECT_NE(unseen.status(3)->state, MonitoredState::kRemoved);
}

TEST(VisibilityDetector, BarelySeenObjectIsNotRemoved) {
  // A long object of which only the rightmost columns are ever in view (and seen through):
  // the evidence is confident but covers too little of it.
  VisibilityDetector d{DetectionConfig{}};
  MonitoredInstance m;
  m.id = 7;
  m.category = "keyboard";
  m.voxels = voxelBlock({-1.50, -0.04, 1.5}, {-0.52, 0.04, 1.5}, kVoxel);  // ends at u = 10
  m.bbox =
      Eigen::AlignedBox3d(Eigen::Vector3d(-1.51, -0.05, 1.49), Eigen::Vector3d(-0.51, 0.05, 1.51));
  m.voxel_size = kVoxel;
  m.first_seen_utime = m.last_seen_utime = 1000000;
  d.upsertInstance(m);
  Session t0("t0", 1000000), t1("t1", 9000000);
  // t0 saw it (its visible end carried its class); t1 sees through the visible end.
  run(d, t0, 10, {}, [](SyntheticFrame& s) { s.paint(0, 12, kV0, kV1, 1.5f, "keyboard"); });
  EXPECT_TRUE(run(d, t1, 100, {}).empty());
  auto st = d.status(7);
  EXPECT_GT(st->confidence, 0.95);  // sure the visible part is gone ...
  EXPECT_LT(st->coverage, 0.5);     // ... but that part is too small
  EXPECT_NE(st->state, MonitoredState::kRemoved);
}

TEST(VisibilityDetector, PersonPassingInFrontIsNotARemoval) {
  VisibilityDetector d{DetectionConfig{}};
  d.upsertInstance(instanceOf(kBookA));
  Session t0("t0", 1000000), t1("t1", 9000000);
  run(d, t0, 10, {kBookA});
  auto person = [](SyntheticFrame& s) { s.paint(60, 100, 0, kH - 1, 0.7f, "person"); };
  EXPECT_TRUE(run(d, t1, 60, {kBookA}, person).empty());
  // Occluded the whole time: it stays present, and was never verified in t1 (no evidence
  // either way in this pass: P(absent) stays at the pass's neutral start).
  EXPECT_EQ(d.status(1)->state, MonitoredState::kUnverified);
  EXPECT_LE(d.status(1)->confidence, 0.5);
}

TEST(VisibilityDetector, SegmenterNoiseOnAPresentObjectIsNotARemoval) {
  VisibilityDetector d{DetectionConfig{}};
  d.upsertInstance(instanceOf(kCup));
  Session t0("t0", 1000000), t1("t1", 9000000);
  run(d, t0, 10, {kCup});
  int frame = 0;
  // Every 4th frame the cup gets the wrong class, every 5th no label at all: far more often
  // than a real segmenter errs.
  auto noise = [&frame](SyntheticFrame& s) {
    ++frame;
    if (frame % 4 == 0) s.label(kCup.u0, kCup.u1, kV0, kV1, "table");
    if (frame % 5 == 0) s.label(kCup.u0, kCup.u1, kV0, kV1, "");
  };
  EXPECT_TRUE(run(d, t1, 200, {kCup}, noise).empty());
  EXPECT_EQ(d.status(3)->state, MonitoredState::kPresent);
}

TEST(VisibilityDetector, ASegmenterMissOnAPresentCupIsNotARemoval) {
  // The cup stays; its surface covers two of its three voxel columns (the third is its opening,
  // seen through to the wall in every frame). In runs of 6 frames (then 10 labelled ones) the
  // segmenter misses it: no support, a third of the positions seen through, two thirds an
  // unlabelled surface at the voxel. The unlabelled surface dilutes the seen-through share (a
  // third of a frame's weight), so the misses never add up to a removal; counted alone, the
  // seen-through third would make every missed frame a fully contradicting one and remove the
  // cup within five. (The earlier pass saw the opening through as well, so by default those
  // positions are no evidence at all, earlier_gone_share; off here, the dilution alone is tested,
  // as for a cup whose opening the earlier pass did not see.)
  DetectionConfig config;
  config.earlier_gone_share = 0;
  VisibilityDetector d{config};
  d.upsertInstance(instanceOf(kCup));
  Session t0("t0", 1000000), t1("t1", 9000000);
  const auto cup = [](const std::string& label) {
    return [label](SyntheticFrame& s) { s.paint(kCup.u0, 43, kV0, kV1, 1.5f, label); };
  };
  EXPECT_TRUE(run(d, t0, 10, {}, cup("cup")).empty());
  std::vector<InstanceFrameTrace> traces;
  d.setTrace({[&traces](const InstanceFrameTrace& t) { traces.push_back(t); }, nullptr});
  for (int cycle = 0; cycle < 3; ++cycle) {
    EXPECT_TRUE(run(d, t1, 6, {}, cup("")).empty()) << "cycle " << cycle;
    EXPECT_TRUE(run(d, t1, 10, {}, cup("cup")).empty()) << "cycle " << cycle;
  }
  EXPECT_EQ(d.status(3)->state, MonitoredState::kPresent);
  ASSERT_EQ(traces.size(), 48u);  // one per frame the cup was in view of
  const FootprintEvidence& missed = traces[0].evidence;
  EXPECT_EQ(missed.support, 0);
  EXPECT_EQ(missed.seen_through, 5);
  EXPECT_EQ(missed.unlabelled_surface, 10);
  EXPECT_EQ(traces[0].verdict, FrameVerdict::kContradicted);
  EXPECT_NEAR(traces[0].log_odds, 1.0 / 3.0, 1e-9);  // from the pass's neutral start, a third
  EXPECT_EQ(traces[6].verdict, FrameVerdict::kSupported);
  // At most 6 thirds, short of the 2.94 that P(absent) 0.95 needs (three full frames would pass
  // it).
  for (const InstanceFrameTrace& t : traces) EXPECT_LE(t.log_odds, 2.0 + 1e-9);

  // Taken away, the same cup is removed within a few frames.
  const auto gone = run(d, t1, 10, {});
  ASSERT_EQ(gone.size(), 1u);
  EXPECT_EQ(gone[0].kind, ChangeKind::kRemoved);
}

// A 6 x 5 voxel book whose instance also owns stray voxels far off (mixed pixels at a depth
// edge, mask bleed): the map's box spans them all. The earlier pass sees the book and `t0_extra`;
// the later pass sees through all of it. Returns the one REMOVED.
ChangeEvent removedBookWithStrays(const std::vector<Eigen::Vector3f>& strays,
                                  const std::function<void(SyntheticFrame&)>& t0_extra) {
  VisibilityDetector d{DetectionConfig{}};
  MonitoredInstance m;
  m.id = 9;
  m.category = "book";
  m.voxels = voxelBlock({-0.06, -0.04, 1.5}, {0.04, 0.04, 1.5}, kVoxel);
  m.bbox =
      Eigen::AlignedBox3d(Eigen::Vector3d(-0.07, -0.05, 1.49), Eigen::Vector3d(0.05, 0.05, 1.51));
  for (const Eigen::Vector3f& p : strays) {
    m.voxels.push_back(p);
    m.bbox.extend(
        Eigen::AlignedBox3d(p.cast<double>().array() - 0.01, p.cast<double>().array() + 0.01));
  }
  m.voxel_size = kVoxel;
  m.first_seen_utime = m.last_seen_utime = 1000000;
  d.upsertInstance(m);
  Session t0("t0", 1000000), t1("t1", 9000000);
  EXPECT_TRUE(run(d, t0, 10, {}, [&](SyntheticFrame& s) {
                s.paint(70, 86, kV0, kV1, 1.5f, "book");
                if (t0_extra) t0_extra(s);
              }).empty());
  const auto events = run(d, t1, 20, {});
  EXPECT_EQ(events.size(), 1u);
  return events.empty() ? ChangeEvent{} : events[0];
}

TEST(VisibilityDetector, TheEventBoxIgnoresAFewStrayVoxels) {
  // One stray voxel 0.5 m off: the REMOVED event's box is where the book was.
  const ChangeEvent e = removedBookWithStrays({{0.5f, 0.3f, 1.5f}}, nullptr);
  EXPECT_EQ(e.kind, ChangeKind::kRemoved);
  EXPECT_EQ(e.voxel_count, 31);
  EXPECT_NEAR(e.bbox_min[0], -0.07, 1e-6);
  EXPECT_NEAR(e.bbox_max[0], 0.05, 1e-6);
  EXPECT_NEAR(e.bbox_min[1], -0.05, 1e-6);
  EXPECT_NEAR(e.bbox_max[1], 0.05, 1e-6);
  EXPECT_NEAR(e.bbox_min[2], 1.49, 1e-6);
  EXPECT_NEAR(e.bbox_max[2], 1.51, 1e-6);
}

TEST(VisibilityDetector, TheEventBoxIgnoresAStrayPairThatTrimmingAloneWouldKeepHalfOf) {
  // Two stray voxels side by side 0.5 m off (lab-s303's bottle had two of 27 positions 25 cm
  // off): trimming drops the outermost position of each axis end, one of the pair, so the box
  // would still reach to the other. The pair is a piece of 2 of 32 positions: left out. The
  // earlier pass saw the pair as the book's class (mask bleed), so the later pass sees it gone
  // with the book.
  const ChangeEvent e =
      removedBookWithStrays({{0.5f, 0.3f, 1.5f}, {0.52f, 0.3f, 1.5f}}, [](SyntheticFrame& s) {
        s.paint(144, 151, 97, 102, 1.5f, "book");  // u = 200 x / 1.5 + 79.5, v likewise
      });
  EXPECT_EQ(e.kind, ChangeKind::kRemoved);
  EXPECT_EQ(e.voxel_count, 32);
  EXPECT_NEAR(e.bbox_min[0], -0.07, 1e-6);
  EXPECT_NEAR(e.bbox_max[0], 0.05, 1e-6);
  EXPECT_NEAR(e.bbox_max[1], 0.05, 1e-6);
}

// An instance that took in book A and a strip of book B beside it (the map merged the two where
// they touch): when A is taken away, the frames see through A's part and B's strip keeps showing
// its surface; the evidence of the whole footprint decides REMOVED, and the event's box is the
// part seen gone, not the instance's box over both books.
MonitoredInstance bookAWithAStripOfB() {
  MonitoredInstance m;
  m.id = 9;
  m.category = "book";
  m.voxels = voxelBlock({-0.06, -0.04, 1.5}, {0.0, 0.04, 1.5}, kVoxel);  // A's 3 columns + 1 of B
  m.bbox =
      Eigen::AlignedBox3d(Eigen::Vector3d(-0.07, -0.05, 1.49), Eigen::Vector3d(0.01, 0.05, 1.51));
  m.voxel_size = kVoxel;
  m.first_seen_utime = m.last_seen_utime = 1000000;
  m.first_session = "t0";
  return m;
}

// Passes are per rig: a second rig on the bus, in a pass of its own and looking elsewhere, ends
// none of the first rig's passes. With its frames between the first rig's, the first rig's
// removal of book A (a part of an instance over both books, and a book of its own) is decided
// as without them, also by a detector restored in the middle.
TEST(VisibilityDetector, AnotherRigsFramesBetweenARigsFramesEndNoneOfItsPasses) {
  const auto run_rigs = [](bool other_rig, bool restore) {
    DetectionConfig config;
    auto d = std::make_unique<VisibilityDetector>(config);
    d->upsertInstance(instanceOf(kBookA));
    d->upsertInstance(instanceOf(kBookB));
    MonitoredInstance row = bookAWithAStripOfB();
    row.id = 7;
    d->upsertInstance(row);
    Session t0("t0", 1000000), t1("t1", 9000000), b("b5", 1000000 + kFramePeriod / 2);
    std::vector<std::string> seen;  // "kind instance session frame-of-t1"
    const auto step = [&](DecodedFrame f, int index) {
      for (const ChangeEvent& e : d->processFrame(f))
        seen.push_back(std::string(changeKindName(e.kind)) + " " + std::to_string(e.instance_id) +
                       " " + e.session_id + " " + std::to_string(index));
      if (!other_rig) return;
      DecodedFrame away = b.frame({});
      away.rig_id = "other";
      away.world_T_camera.linear() =
          Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix();
      EXPECT_TRUE(d->processFrame(away).empty());
    };
    for (int i = 0; i < 10; ++i) step(t0.frame({kBookA, kBookB}), -1);
    for (int i = 0; i < 20; ++i) {
      if (restore && i == 2) {
        std::ostringstream saved;
        d->writeStateTo(saved);
        d = std::make_unique<VisibilityDetector>(config);
        std::istringstream is(saved.str());
        d->readStateFrom(is);
      }
      step(t1.frame({kBookB}), i);
    }
    // The first rig's next pass ends t1: the row's part is decided on t1's evidence by then.
    Session t2("t2", 20000000);
    step(t2.frame({kBookB}), 20);
    for (const GonePart& p : d->goneParts())
      seen.push_back("part of " + std::to_string(p.instance_id));
    return seen;
  };
  const std::vector<std::string> alone = run_rigs(false, false);
  ASSERT_FALSE(alone.empty());
  EXPECT_EQ(alone.front().rfind("removed 1 t1 ", 0), 0u) << alone.front();
  EXPECT_EQ(run_rigs(true, false), alone);
  EXPECT_EQ(run_rigs(true, true), alone);
}

// The rigs' passes in a saved state are checked as they are read: a rig count no bus has, or a
// rig listed twice, is rejected naming it, and the detector keeps the state it had.
TEST(VisibilityDetector, ASavedStateWithAnImplausibleOrRepeatedRigIsRejected) {
  VisibilityDetector d{DetectionConfig{}};
  d.upsertInstance(instanceOf(kBookA));
  Session ra("t0", 1000000), rb("b0", 1000000 + kFramePeriod / 2);
  for (int i = 0; i < 3; ++i) {
    DecodedFrame a = ra.frame({kBookA}), b = rb.frame({kBookA});
    a.rig_id = "ra";
    b.rig_id = "rb";
    d.processFrame(a);
    d.processFrame(b);
  }
  std::ostringstream os;
  d.writeStateTo(os);
  const std::string saved = os.str();
  // Where the rig table starts: the last frame's session ("b0"), then the count and rig "ra".
  std::ostringstream table;
  binio::putString(table, "b0");
  binio::put<uint64_t>(table, 2);
  binio::putString(table, "ra");
  const size_t at = saved.find(table.str());
  ASSERT_NE(at, std::string::npos);
  const size_t count_at = at + 4 + 2;

  VisibilityDetector restored{DetectionConfig{}};
  const auto rejects = [&](std::string bytes, const std::string& what) {
    std::istringstream is(bytes);
    try {
      restored.readStateFrom(is);
      ADD_FAILURE() << "accepted: " << what;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
    EXPECT_TRUE(restored.lastFrame().session_id.empty());  // unchanged
  };
  std::string many = saved;
  std::ostringstream n;
  binio::put<uint64_t>(n, 5000);
  many.replace(count_at, 8, n.str());
  rejects(many, "implausible rig count");
  std::string twice = saved;
  const size_t rb_at = twice.find("rb", count_at);
  ASSERT_NE(rb_at, std::string::npos);
  twice.replace(rb_at, 2, "ra");
  rejects(twice, "rig listed twice");

  std::istringstream good(saved);
  restored.readStateFrom(good);
  EXPECT_EQ(restored.lastFrame().rig_id, "rb");
}

TEST(VisibilityDetector, TheRemovedBoxIsThePartSeenGoneNotANeighboursStrip) {
  VisibilityDetector d{DetectionConfig{}};
  d.upsertInstance(bookAWithAStripOfB());
  Session t0("t0", 1000000), t1("t1", 9000000);
  EXPECT_TRUE(run(d, t0, 10, {kBookA, kBookB}).empty());
  const auto events = run(d, t1, 20, {kBookB});
  ASSERT_EQ(events.size(), 1u);
  const ChangeEvent& e = events[0];
  EXPECT_EQ(e.kind, ChangeKind::kRemoved);
  EXPECT_EQ(e.instance_id, 9);
  EXPECT_FLOAT_EQ(e.observed_fraction, 1.0f);  // B's strip was observed too (supported)
  EXPECT_NEAR(e.contradicted_fraction, 0.75, 1e-6);
  // A's voxel centres span x -0.06 .. -0.02: the box ends at A's face, short of B (x >= -0.01).
  EXPECT_NEAR(e.bbox_min[0], -0.07, 1e-6);
  EXPECT_NEAR(e.bbox_max[0], -0.01, 1e-6);
  EXPECT_NEAR(e.bbox_min[1], -0.05, 1e-6);
  EXPECT_NEAR(e.bbox_max[1], 0.05, 1e-6);
}

TEST(VisibilityDetector, TheRemovedPartSurvivesARestoreMidEpisode) {
  // The contradicted positions are part of the persisted evidence: a detector restored after a
  // few frames of the absent episode places the REMOVED where the uninterrupted one does.
  DetectionConfig config;
  VisibilityDetector d(config);
  d.upsertInstance(bookAWithAStripOfB());
  Session t0("t0", 1000000), t1("t1", 9000000);
  run(d, t0, 10, {kBookA, kBookB});
  EXPECT_TRUE(run(d, t1, 3, {kBookB}).empty());
  std::ostringstream saved;
  d.writeStateTo(saved);
  VisibilityDetector restored(config);
  std::istringstream is(saved.str());
  restored.readStateFrom(is);
  Session t1b = t1;
  const auto a = run(d, t1, 10, {kBookB});
  const auto b = run(restored, t1b, 10, {kBookB});
  ASSERT_EQ(a.size(), 1u);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(a[0].utime, b[0].utime);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(a[0].bbox_min[i], b[0].bbox_min[i]);
    EXPECT_EQ(a[0].bbox_max[i], b[0].bbox_max[i]);
  }
  EXPECT_NEAR(b[0].bbox_max[0], -0.01, 1e-6);
}

// An instance over a row of books, book A at its left end taken away. The first frame of the later
// pass shows a surface where A was, within the depth tolerance (the side of the book beside it, as
// a far view sees it), and the next ones see through A's place along the same rays. Judged at a
// tolerance wider than part_coarse_support_tolerance, that support is coarse: it does not cancel
// the frames that saw A gone, and A's part is split off. Judged finer, it does.
TEST(VisibilityDetector, ACoarseSupportDoesNotCancelTheFramesThatSawAPartGone) {
  const Object row{9, "book", -0.06, 0.10, 70, 100};  // A's 3 columns and 6 more
  const Object rest{9, "book", 0.0, 0.10, 79, 100};
  // At 1.5 m the default noise and voxel give a tolerance of 4.2 cm.
  for (const double coarse_tolerance : {0.03, 0.05}) {
    SCOPED_TRACE(coarse_tolerance);
    DetectionConfig config;
    config.part_coarse_support_tolerance = coarse_tolerance;
    VisibilityDetector d(config);
    d.upsertInstance(instanceOf(row));
    Session t0("t0", 1000000), t1("t1", 9000000);
    EXPECT_TRUE(run(d, t0, 10, {row}).empty());
    const auto a_seen_there = [](SyntheticFrame& s) { s.paint(70, 78, kV0, kV1, 1.52f, "book"); };
    EXPECT_TRUE(run(d, t1, 1, {rest}, a_seen_there).empty());
    EXPECT_TRUE(run(d, t1, config.part_gone_per_coarse_support, {rest}).empty());
    const std::vector<GonePart> parts = d.finishParts();
    if (coarse_tolerance > 0.042) {
      EXPECT_TRUE(parts.empty());
      continue;
    }
    ASSERT_EQ(parts.size(), 1u);
    EXPECT_EQ(parts[0].instance_id, 9);
    EXPECT_EQ(parts[0].gone.size(), 15u);  // A's 3 columns of 5
    for (const Eigen::Vector3f& p : parts[0].gone) EXPECT_LT(p.x(), -0.01f);
    EXPECT_EQ(parts[0].kept.size(), 30u);
  }
  // One gone frame fewer than part_gone_per_coarse_support asks for: no part.
  DetectionConfig config;
  config.part_coarse_support_tolerance = 0.03;
  VisibilityDetector d(config);
  d.upsertInstance(instanceOf(row));
  Session t0("t0", 1000000), t1("t1", 9000000);
  run(d, t0, 10, {row});
  run(d, t1, 1, {rest}, [](SyntheticFrame& s) { s.paint(70, 78, kV0, kV1, 1.52f, "book"); });
  run(d, t1, config.part_gone_per_coarse_support - 1, {rest});
  EXPECT_TRUE(d.finishParts().empty());
}

// The part rule is for classes that stand in touching rows (part_categories, books by default):
// the same row taken apart, as bottles, loses no part unless bottles are listed.
TEST(VisibilityDetector, OnlyInstancesOfThePartCategoriesLoseAPart) {
  const Object row{9, "bottle", -0.06, 0.10, 70, 100};
  const Object rest{9, "bottle", 0.0, 0.10, 79, 100};
  for (const bool listed : {false, true}) {
    SCOPED_TRACE(listed);
    DetectionConfig config;
    if (listed) config.part_categories.push_back("bottle");
    VisibilityDetector d(config);
    d.upsertInstance(instanceOf(row));
    Session t0("t0", 1000000), t1("t1", 9000000);
    EXPECT_TRUE(run(d, t0, 10, {row}).empty());
    EXPECT_TRUE(run(d, t1, 4, {rest}).empty());
    const std::vector<GonePart> parts = d.finishParts();
    if (!listed) {
      EXPECT_TRUE(parts.empty());
      continue;
    }
    ASSERT_EQ(parts.size(), 1u);
    EXPECT_EQ(parts[0].gone.size(), 15u);  // the left 3 columns of 5
  }
}

TEST(VisibilityDetector, RemovedCupOnATableIsRemovedByTheTableBeneath) {
  // After removal the camera sees the table top at the cup's voxels: another class, not
  // seen-through; it still decides, a little later.
  VisibilityDetector d{DetectionConfig{}};
  d.upsertInstance(instanceOf(kCup));
  Session t0("t0", 1000000), t1("t1", 9000000);
  run(d, t0, 10, {kCup});
  auto table = [](SyntheticFrame& s) { s.paint(30, 54, kV0 - 4, kV1 + 4, 1.51f, "table"); };
  auto events = run(d, t1, 30, {}, table);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, ChangeKind::kRemoved);
  EXPECT_EQ(events[0].instance_id, 3);
  EXPECT_LE(events[0].utime - 9000000, 10 * kFramePeriod);
}

TEST(VisibilityDetector, AddedNeedsPriorViewsThatSawTheSpaceEmpty) {
  Session t0("t0", 1000000), t1("t1", 9000000);
  FramePriorViews saw_empty;
  for (int i = 0; i < 5; ++i) saw_empty.frames.push_back(t0.frame({}));  // wall only
  FramePriorViews saw_elsewhere;  // the camera looked the other way in t0
  for (int i = 0; i < 5; ++i) {
    DecodedFrame f = t0.frame({});
    f.world_T_camera.linear() =
        Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix();
    saw_elsewhere.frames.push_back(f);
  }
  FramePriorViews saw_it;  // the cup was already there (confirmed only later)
  for (int i = 0; i < 5; ++i) saw_it.frames.push_back(t0.frame({kCup}));

  auto added_events = [&](const PriorViews* views) {
    VisibilityDetector d(DetectionConfig{}, views);
    d.upsertInstance(instanceOf(kCup, 9000000));
    Session s("t1", 9000000);
    return run(d, s, 5, {kCup});
  };
  auto events = added_events(&saw_empty);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, ChangeKind::kAdded);
  EXPECT_EQ(events[0].instance_id, 3);
  EXPECT_EQ(events[0].evidence_frames, 5);
  EXPECT_FLOAT_EQ(events[0].observed_fraction, 1.0f);
  EXPECT_EQ(events[0].first_evidence_utime, saw_empty.frames[0].utime);
  EXPECT_EQ(events[0].utime, 9000000);
  EXPECT_EQ(events[0].session_id, "t1");

  EXPECT_TRUE(added_events(&saw_elsewhere).empty());  // no prior observation: no ADDED
  EXPECT_TRUE(added_events(&saw_it).empty());         // seen occupied: not new
  EXPECT_TRUE(added_events(nullptr).empty());
}

// Prior views with scripted answers: of the footprint's positions (in the order asked), the
// first `observed` share was seen by earlier views, the first `empty` share of all of them seen
// through, the rest of the observed ones seen occupied; the others never observed.
class ScriptedPriorViews : public PriorViews {
 public:
  ScriptedPriorViews(double observed, double empty) : observed_(observed), empty_(empty) {}
  PriorViewAnswer ask(const std::vector<Eigen::Vector3f>& voxels, const std::string&, double,
                      int64_t) const override {
    PriorViewAnswer a;
    const double n = static_cast<double>(voxels.size());
    a.votes.resize(voxels.size());
    for (size_t i = 0; i < voxels.size(); ++i) {
      if (i < empty_ * n)
        a.votes[i].empty = 3;
      else if (i < observed_ * n)
        a.votes[i].occupied = 3;
    }
    a.views_with_evidence = 3;
    a.first_empty_utime = 1000000;
    return a;
  }

 private:
  double observed_, empty_;
};

// The ADDED check asks the prior views, not the frame: it runs on the next frame even when that
// frame looks elsewhere (the grid hands out only instances around the view; the due checks are
// visited besides them).
TEST(VisibilityDetector, AddedIsCheckedOnTheNextFrameAlsoWhenItLooksElsewhere) {
  Session t0("t0", 1000000), t1("t1", 9000000);
  FramePriorViews saw_empty;
  for (int i = 0; i < 5; ++i) saw_empty.frames.push_back(t0.frame({}));
  VisibilityDetector d(DetectionConfig{}, &saw_empty);
  d.upsertInstance(instanceOf(kCup, 9000000));
  DecodedFrame away = t1.frame({});
  away.world_T_camera.linear() =
      Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const auto events = d.processFrame(away);
  EXPECT_EQ(d.lastFrameStats().near_view, 0);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, ChangeKind::kAdded);
  EXPECT_EQ(events[0].instance_id, kCup.id);
}

// The map confirms an instance when the pass that showed it ends, which it learns from the next
// pass's first frame. The ADDED is the ending pass's news: decided before the new pass starts
// and stamped with that pass's last frame, also after a restore.
TEST(VisibilityDetector, AnInstanceConfirmedAsItsPassEndedIsThatPasssAddition) {
  Session t0("t0", 1000000), t1("t1", 9000000), t2("t2", 20000000);
  FramePriorViews saw_empty;
  for (int i = 0; i < 5; ++i) saw_empty.frames.push_back(t0.frame({}));
  VisibilityDetector d(DetectionConfig{}, &saw_empty);
  EXPECT_TRUE(run(d, t1, 10, {kCup}).empty());  // the cup is not an instance yet
  const int64_t t1_last = 9000000 + 9 * kFramePeriod;
  EXPECT_EQ(d.lastFrame().utime, t1_last);
  d.upsertInstance(instanceOf(kCup, 9000000));  // confirmed at t1's end
  std::ostringstream saved;
  d.writeStateTo(saved);

  const DecodedFrame first_of_t2 = t2.frame({kCup});
  const auto check = [&](VisibilityDetector& det) {
    const auto events = det.endPassOf(first_of_t2);
    ASSERT_EQ(events.size(), 1u);
    EXPECT_EQ(events[0].kind, ChangeKind::kAdded);
    EXPECT_EQ(events[0].instance_id, kCup.id);
    EXPECT_EQ(events[0].session_id, "t1");
    EXPECT_EQ(events[0].utime, t1_last);
    // The check is done: the new pass's frame adds nothing, and a second call neither.
    EXPECT_TRUE(det.endPassOf(first_of_t2).empty());
    EXPECT_TRUE(det.processFrame(first_of_t2).empty());
    EXPECT_EQ(det.lastFrame().session_id, "t2");
  };
  check(d);
  VisibilityDetector restored(DetectionConfig{}, &saw_empty);
  std::istringstream is(saved.str());
  restored.readStateFrom(is);
  EXPECT_EQ(restored.lastFrame().utime, t1_last);
  check(restored);

  // Confirmed during a pass, the ADDED comes with that pass's next frame, as before.
  VisibilityDetector during(DetectionConfig{}, &saw_empty);
  Session t1b("t1", 9000000);
  run(during, t1b, 10, {kCup});
  during.upsertInstance(instanceOf(kCup, 9000000));
  const DecodedFrame next = t1b.frame({kCup});
  EXPECT_TRUE(during.endPassOf(next).empty());
  const auto events = during.processFrame(next);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].utime, next.utime);
}

TEST(VisibilityDetector, AddedWhenThePartEarlierViewsSawWasClearlyEmpty) {
  const auto added = [](double observed, double empty) {
    ScriptedPriorViews views(observed, empty);
    VisibilityDetector d(DetectionConfig{}, &views);
    MonitoredInstance cup = instanceOf(kCup, 9000000);
    // 10 x 10 positions, so that the shares below are counts well above min_frame_voxels.
    cup.voxels = voxelBlock({-0.30, -0.10, 1.5}, {-0.12, 0.08, 1.5}, kVoxel);
    EXPECT_EQ(cup.voxels.size(), 100u);
    d.upsertInstance(cup);
    Session t1("t1", 9000000);
    const auto events = run(d, t1, 2, {kCup});
    return events.size() == 1 && events[0].kind == ChangeKind::kAdded;
  };
  // Seen in full, half of it empty: added (the contact band may read occupied).
  EXPECT_TRUE(added(1.0, 0.55));
  EXPECT_FALSE(added(1.0, 0.45));
  // Seen in part (the rest hidden before), that part all empty: added, although the empty
  // positions are less than half of the footprint.
  EXPECT_TRUE(added(0.4, 0.4));
  // ... but a part seen only half empty is no clear evidence.
  EXPECT_FALSE(added(0.4, 0.24));
  // Hardly looked at before (a fifth of it): not added, however empty that fifth was.
  EXPECT_FALSE(added(0.2, 0.2));
}

TEST(VisibilityDetector, AddedWhereAnObjectOfAnotherClassWasRemoved) {
  // Earlier views saw a surface of unknown class at the cup's place (the segmenter missed what
  // stood there, or its cells mix classes): a bottle stood there. In t1 the bottle is gone and a
  // phone lies there instead.
  const Object bottle{3, "bottle", kCup.x0, kCup.x1, kCup.u0, kCup.u1};
  const Object phone{9, "cell phone", kCup.x0, kCup.x1, kCup.u0, kCup.u1};
  const auto events_with = [&](const Object& newcomer, bool bottle_goes) {
    ScriptedPriorViews views(1.0, 0.0);  // all seen, all occupied
    VisibilityDetector d(DetectionConfig{}, &views);
    d.upsertInstance(instanceOf(bottle, 1000000));
    Session t0("t0", 1000000), t1("t1", 9000000);
    run(d, t0, 3, {bottle});  // supported: a removal candidate
    // The newcomer is confirmed at the start of t1, before the bottle is found gone.
    MonitoredInstance m = instanceOf(newcomer, 9000000);
    d.upsertInstance(m);
    auto events = run(d, t1, 20, {bottle_goes ? newcomer : bottle});
    std::vector<ChangeKind> kinds;
    for (const ChangeEvent& e : events) kinds.push_back(e.kind);
    return std::make_pair(kinds, events);
  };
  auto [kinds, events] = events_with(phone, true);
  ASSERT_EQ(kinds.size(), 2u);
  EXPECT_EQ(kinds[0], ChangeKind::kRemoved);  // the bottle
  EXPECT_EQ(events[0].instance_id, 3);
  EXPECT_EQ(kinds[1], ChangeKind::kAdded);  // then the phone, checked again after that removal
  EXPECT_EQ(events[1].instance_id, 9);
  EXPECT_GE(events[1].utime, events[0].utime);  // the same frame: the phone is checked after
  // The bottle still there: the surface was (and is) the bottle's, the phone is no evidence.
  EXPECT_TRUE(events_with(phone, false).first.empty());
  // A new bottle where the old bottle was removed may be the same bottle mapped afresh: no ADDED.
  const Object bottle2{9, "bottle", kCup.x0, kCup.x1, kCup.u0, kCup.u1};
  const auto same_class = events_with(bottle2, true).first;
  EXPECT_EQ(std::count(same_class.begin(), same_class.end(), ChangeKind::kAdded), 0);
}

TEST(VisibilityDetector, AddedFromTheMappingsViewHistory) {
  // The same through the map's depth-only keyframes: t0 saw through the cup's place.
  ViewHistory history;
  Session t0("t0", 1000000);
  for (int i = 0; i < 3; ++i) history.addKeyframe(t0.frame({}));
  ViewHistoryPriorViews views(history);
  VisibilityDetector d(DetectionConfig{}, &views);
  d.upsertInstance(instanceOf(kCup, 9000000));
  Session t1("t1", 9000000);
  auto events = run(d, t1, 3, {kCup});
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, ChangeKind::kAdded);
  EXPECT_EQ(events[0].first_evidence_utime, 1000000);
  EXPECT_EQ(events[0].evidence_frames, 3);

  // Keyframes that saw the cup there: not added.
  ViewHistory saw_it;
  for (int i = 0; i < 3; ++i) saw_it.addKeyframe(t0.frame({kCup}));
  ViewHistoryPriorViews views2(saw_it);
  VisibilityDetector d2(DetectionConfig{}, &views2);
  d2.upsertInstance(instanceOf(kCup, 9000000));
  Session t1b("t1", 9000000);
  EXPECT_TRUE(run(d2, t1b, 3, {kCup}).empty());
}

TEST(VisibilityDetector, AddedOnASurfaceTheKeyframesSawAsAnotherClass) {
  // A flat object (a phone on a desk) lies within the depth tolerance of the surface under it,
  // so depth alone says its place was occupied before. The keyframes' cell classes tell that
  // the surface there was the desk: empty of the phone, so it is ADDED.
  const Object phone{4, "cell phone", -0.30, -0.26, 38, 46};
  const auto desk_where_the_phone_lies = [&](const std::string& category) {
    return [=](SyntheticFrame& s) {
      if (category == "table") s.segment(category, /*is_thing=*/false);
      s.paint(phone.u0 - 8, phone.u1 + 8, kV0 - 8, kV1 + 8, 1.5f, category);  // wider than it
    };
  };
  const auto added_after = [&](const std::string& prior_class) {
    ViewHistory history;
    Session t0("t0", 1000000);
    for (int i = 0; i < 3; ++i)
      history.addKeyframe(t0.frame({}, desk_where_the_phone_lies(prior_class)));
    ViewHistoryPriorViews views(history);
    VisibilityDetector d(DetectionConfig{}, &views);
    MonitoredInstance m = instanceOf(phone, 9000000);
    m.first_session = "t1";
    d.upsertInstance(m);
    Session t1("t1", 9000000);
    return run(d, t1, 3, {phone});
  };
  const auto on_desk = added_after("table");
  ASSERT_EQ(on_desk.size(), 1u);
  EXPECT_EQ(on_desk[0].kind, ChangeKind::kAdded);
  EXPECT_EQ(on_desk[0].instance_id, 4);
  EXPECT_EQ(on_desk[0].first_evidence_utime, 1000000);
  EXPECT_TRUE(added_after("cell phone").empty());  // the phone was already there
  EXPECT_TRUE(added_after("").empty());            // a surface of unknown class: no evidence
  // A book there in the earlier pass: another object stood where the phone lies now.
  const auto on_book = added_after("book");
  ASSERT_EQ(on_book.size(), 1u);
  EXPECT_EQ(on_book[0].kind, ChangeKind::kAdded);
}

TEST(VisibilityDetector, AnotherThingClassCountsFromEarlierPassesNotFromItsOwn) {
  // A cup stands where t0's keyframes saw a book (cells of the thing class "book"). No book
  // instance was ever confirmed there, so no REMOVED made the space free: the earlier pass's
  // labels alone say another object stood there, and the cup is ADDED. Keyframes of the cup's
  // own pass that labelled it "book" (the segmenter's wrong class for this very cup) prove
  // nothing: with no earlier pass, no ADDED.
  const auto book_there = [&](SyntheticFrame& s) {
    s.paint(kCup.u0 - 2, kCup.u1 + 2, kV0 - 2, kV1 + 2, 1.5f, "book");
  };
  const auto events_after = [&](bool book_in_earlier_pass) {
    ViewHistory history;
    Session t0("t0", 1000000), t1("t1", 9000000);
    Session& earlier = book_in_earlier_pass ? t0 : t1;
    for (int i = 0; i < 3; ++i) history.addKeyframe(earlier.frame({}, book_there));
    ViewHistoryPriorViews views(history);
    VisibilityDetector d(DetectionConfig{}, &views);
    const DecodedFrame confirmed = t1.frame({kCup});
    MonitoredInstance m = instanceOf(kCup, confirmed.utime);
    m.first_session = "t1";
    d.upsertInstance(m);
    auto events = d.processFrame(confirmed);
    const auto more = run(d, t1, 2, {kCup});
    events.insert(events.end(), more.begin(), more.end());
    return events;
  };
  const auto replaced = events_after(true);
  ASSERT_EQ(replaced.size(), 1u);
  EXPECT_EQ(replaced[0].kind, ChangeKind::kAdded);
  EXPECT_EQ(replaced[0].instance_id, kCup.id);
  EXPECT_EQ(replaced[0].first_evidence_utime, 1000000);
  EXPECT_TRUE(events_after(false).empty());
}

TEST(VisibilityDetector, ItsOwnPassSeeingTheNewObjectBeforeItWasConfirmedIsNoPriorOccupancy) {
  // t0's keyframes saw the desk where a phone now lies (empty of it); t1's first keyframes saw
  // the phone itself before the map confirmed it (a surface there, of the phone's class or, in
  // the segmenter's slips, another). Those are the object's own first views, not proof that it was
  // there before: it is ADDED on t0's evidence. In its first pass, with no earlier pass to go by,
  // the same unknown surface still counts against ADDED.
  const Object phone{4, "cell phone", -0.30, -0.26, 38, 46};
  const auto desk = [&](SyntheticFrame& s) {
    s.segment("table", /*is_thing=*/false);
    s.paint(phone.u0 - 8, phone.u1 + 8, kV0 - 8, kV1 + 8, 1.5f, "table");
  };
  const auto phone_on_desk = [&](SyntheticFrame& s) {
    desk(s);
    s.segment("cell phone", /*is_thing=*/true);
    s.paint(phone.u0, phone.u1, kV0, kV1, 1.5f, "cell phone");
  };
  // Two keyframes of t0 showing `earlier`, then four of the phone's own pass (t1, or t0 itself
  // when `own_pass_is_t1` is false) showing the phone before it was confirmed; then the events
  // of its confirmation frame and two more.
  const auto events_after = [&](const std::function<void(SyntheticFrame&)>& earlier,
                                bool own_pass_is_t1) {
    ViewHistory history;
    Session t0("t0", 1000000), t1("t1", 9000000);
    Session& own = own_pass_is_t1 ? t1 : t0;
    for (int i = 0; i < 2; ++i) history.addKeyframe(t0.frame({}, earlier));
    for (int i = 0; i < 4; ++i) history.addKeyframe(own.frame({}, phone_on_desk));
    ViewHistoryPriorViews views(history);
    VisibilityDetector d(DetectionConfig{}, &views);
    const DecodedFrame confirmed = own.frame({phone});
    MonitoredInstance m = instanceOf(phone, confirmed.utime);
    m.first_session = own_pass_is_t1 ? "t1" : "t0";
    d.upsertInstance(m);
    auto events = d.processFrame(confirmed);
    const auto more = run(d, own, 2, {phone});
    events.insert(events.end(), more.begin(), more.end());
    return events;
  };
  const auto added = events_after(desk, true);
  ASSERT_EQ(added.size(), 1u);
  EXPECT_EQ(added[0].kind, ChangeKind::kAdded);
  EXPECT_EQ(added[0].instance_id, 4);
  EXPECT_EQ(added[0].first_evidence_utime, 1000000);
  // The phone already on the desk in t0 (unknown class there then too): not added.
  EXPECT_TRUE(events_after(phone_on_desk, true).empty());
  // First pass only: t0 saw the desk, then the phone before confirming it: not added.
  EXPECT_TRUE(events_after(desk, false).empty());
}

TEST(VisibilityDetector, FrustumCullingSkipsInstancesOutOfView) {
  VisibilityDetector d{DetectionConfig{}};
  d.upsertInstance(instanceOf(kBookA));
  for (int i = 0; i < 50; ++i) {
    MonitoredInstance m = instanceOf(kBookB);
    m.id = 100 + i;
    for (auto& v : m.voxels) v.x() += 10.0f + i;  // far to the right, out of the image
    m.bbox.translate(Eigen::Vector3d(10.0 + i, 0, 0));
    d.upsertInstance(m);
  }
  Session t0("t0", 1000000);
  run(d, t0, 1, {kBookA});
  EXPECT_EQ(d.lastFrameStats().tracked, 51);
  EXPECT_EQ(d.lastFrameStats().in_view, 1);
  EXPECT_EQ(d.lastFrameStats().voxels_checked, 15);
  // 10 m and more to the side, beyond the view's bounds: the grid never hands them out, so a
  // frame's work does not grow with them.
  EXPECT_EQ(d.lastFrameStats().near_view, 1);

  // A restored detector rebuilds its grid: the same instance is visited, the others are not.
  std::stringstream state;
  d.writeStateTo(state);
  VisibilityDetector restored{DetectionConfig{}};
  restored.readStateFrom(state);
  run(restored, t0, 1, {kBookA});
  EXPECT_EQ(restored.lastFrameStats().tracked, 51);
  EXPECT_EQ(restored.lastFrameStats().near_view, 1);
  EXPECT_EQ(restored.lastFrameStats().in_view, 1);
  EXPECT_EQ(restored.lastFrameStats().voxels_checked, 15);
  // A forgotten instance leaves the grid too.
  restored.eraseInstance(kBookA.id);
  run(restored, t0, 1, {kBookA});
  EXPECT_EQ(restored.lastFrameStats().near_view, 0);
  EXPECT_EQ(restored.lastFrameStats().voxels_checked, 0);
}

TEST(VisibilityDetector, FootprintSubsampleIsBoundedAndOrderIndependent) {
  auto voxels = voxelBlock({0, 0, 0}, {0.38, 0.38, 0.38}, kVoxel);  // 8000 voxels
  auto reversed = voxels;
  std::reverse(reversed.begin(), reversed.end());
  auto a = footprintSubsample(voxels, 256), b = footprintSubsample(reversed, 256);
  ASSERT_EQ(a.size(), 256u);
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]);
  EXPECT_EQ(footprintSubsample(voxels, 10000).size(), voxels.size());
}

}  // namespace
}  // namespace changemon

namespace changemon {
namespace {

// A book 2.5 cm thick beside another, 0.75 m from the camera (2.7 px per cm): its 2 cm voxels
// are centred at x = 0.01 (on it) and x = 0.03 (on the neighbour, 0.025 .. 0.05). Removed, its
// first voxel column is seen through and its second still shows the neighbour's book: half
// and half, no decision. Its own surface points (x 0.003 .. 0.018) are all seen through.
TEST(VisibilityDetector, AThinBookIsCheckedAtItsOwnSurfacePointsNotAtVoxelsItShares) {
  constexpr float kZ = 0.75f;
  constexpr int kThinU0 = 80, kThinU1 = 86, kNeighbourU0 = 87, kNeighbourU1 = 92;
  constexpr int kRow0 = 46, kRow1 = 73;  // y -0.04 .. 0.04 at 0.75 m
  auto frame = [&](bool thin_present, int64_t utime, const std::string& session) {
    SyntheticFrame s(kW, kH, kFx, Eigen::Isometry3d::Identity(), 3.0f);
    if (thin_present) s.paint(kThinU0, kThinU1, kRow0, kRow1, kZ, "book");
    // The neighbour is another segment of the same class (the segmenter's other instance).
    s.paint(kNeighbourU0, kNeighbourU1, kRow0, kRow1, kZ, "book");
    DecodedFrame f = s.frame();
    f.session_id = session;
    f.utime = utime;
    return f;
  };
  auto thinBook = [&](bool with_points) {
    MonitoredInstance m;
    m.id = 5;
    m.category = "book";
    m.voxels = voxelBlock({0.01, -0.04, kZ}, {0.03, 0.04, kZ}, kVoxel);
    m.bbox = Eigen::AlignedBox3d(Eigen::Vector3d(0.0, -0.05, kZ - 0.01),
                                 Eigen::Vector3d(0.04, 0.05, kZ + 0.01));
    m.voxel_size = kVoxel;
    m.first_seen_utime = m.last_seen_utime = 1000000;
    m.first_session = "t0";
    if (with_points) m.surface_points = voxelBlock({0.003, -0.04, kZ}, {0.018, 0.04, kZ}, 0.005);
    return m;
  };
  for (bool with_points : {false, true}) {
    SCOPED_TRACE(with_points ? "surface points" : "voxel centres");
    VisibilityDetector d{DetectionConfig{}};
    const MonitoredInstance book = thinBook(with_points);
    if (with_points) {
      ASSERT_GE(book.surface_points.size(), 16u);  // enough to be used
    }
    d.upsertInstance(book);
    std::vector<ChangeEvent> events;
    for (int i = 0; i < 20; ++i) {
      auto ev = d.processFrame(frame(true, 1000000 + i * kFramePeriod, "t0"));
      events.insert(events.end(), ev.begin(), ev.end());
    }
    EXPECT_TRUE(events.empty());
    EXPECT_EQ(d.status(5)->state, MonitoredState::kPresent);
    for (int i = 0; i < 20; ++i) {
      auto ev = d.processFrame(frame(false, 9000000 + i * kFramePeriod, "t1"));
      events.insert(events.end(), ev.begin(), ev.end());
    }
    if (!with_points) {
      EXPECT_TRUE(events.empty()) << "half its voxels show the neighbour: no decision";
      continue;
    }
    ASSERT_EQ(events.size(), 1u);
    EXPECT_EQ(events[0].kind, ChangeKind::kRemoved);
    EXPECT_FLOAT_EQ(events[0].contradicted_fraction, 1.0f);
    EXPECT_EQ(events[0].voxel_count, 10) << "the event counts the instance's voxels, not points";
  }
}

}  // namespace
}  // namespace changemon
