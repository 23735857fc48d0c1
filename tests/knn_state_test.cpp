// The k-NN classifier's state in the daemon's snapshots (issue #6, `detector: knn`): a
// classifier (and a ChangePipeline) restored mid-session decides the rest of the scan exactly as
// the uninterrupted one, and differently from one restarted empty; the same state gives the
// same bytes; a truncated or corrupt state is rejected naming what is broken.

#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <memory>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "daemon/lcm/frame_message.h"
#include "daemon/lcm/lcm_log.h"
#include "detection/change_pipeline.h"
#include "detection/core/monitored_instance_io.h"
#include "detection/io/event_json.h"
#include "detection/knn/knn_change_classifier.h"
#include "mapping/io/binary_stream.h"
#include "mapping/io/state_store.h"
#include "tests/support/knn_scene.h"
#include "tests/support/lab_scene_pipeline.h"

namespace changemon {
namespace {

// --- the classifier on hand-made sessions (segments 0 = cup, 1 = table) ---

using test::cupAt;
using test::frameOf;

std::vector<Eigen::Vector3f> gridIn(float x, int n, float z = 0.05f) {
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      pts.emplace_back(x + 0.01f + 0.08f * i / n, 0.01f + 0.08f * j / n, z);
  return pts;
}

// Alternating classes from `first_segment` on (a mixed view: which points the reservoir keeps
// changes the match count).
std::vector<FramePoint> labelled(const std::vector<Eigen::Vector3f>& pts, int16_t first_segment,
                                 bool alternate = false) {
  std::vector<FramePoint> out;
  for (size_t i = 0; i < pts.size(); ++i)
    out.push_back(FramePoint{
        pts[i], static_cast<int16_t>(alternate ? (first_segment + i) % 2 : first_segment)});
  return out;
}

struct Step {
  DecodedFrame frame;
  std::vector<FramePoint> points;
};

// t0 maps cups 1..3 (cup 1's box also sees table points) and table where cup 4 appears in t1.
// t1, four frames: cup 1 seen mixed twice (before and after the cut, more points than the
// reservoir keeps), cup 2's box shows table, cup 3 is never looked at.
std::vector<Step> t1Steps() {
  std::vector<Step> steps;
  steps.push_back({frameOf("t1", 5000), labelled(gridIn(0, 5), 0, true)});
  steps.push_back({frameOf("t1", 6000), labelled(gridIn(1, 5), 1)});
  steps.push_back({frameOf("t1", 7000), labelled(gridIn(0, 6, 0.07f), 1, true)});
  auto last = labelled(gridIn(1, 4, 0.03f), 1);
  auto cup4 = labelled(gridIn(3, 5), 0);
  last.insert(last.end(), cup4.begin(), cup4.end());
  steps.push_back({frameOf("t1", 8000), last});
  return steps;
}

DetectionConfig smallReservoir() {
  DetectionConfig c;
  c.detector = "knn";
  c.knn_max_fresh_points = 12;  // < the 25 + 36 points cup 1's box gets in t1
  c.k_change = 4;
  c.r_change = 0.6;
  return c;
}

void upsertCups(KnnChangeClassifier& knn) {
  for (int64_t id = 1; id <= 3; ++id) knn.upsertInstance(cupAt(id, id - 1.0f), gridIn(id - 1, 6));
}

void feedT0(KnnChangeClassifier& knn) {
  upsertCups(knn);
  std::vector<FramePoint> pts = labelled(gridIn(0, 6), 0, true);
  for (const auto& more : {labelled(gridIn(1, 6), 0), labelled(gridIn(3, 6), 1)})
    pts.insert(pts.end(), more.begin(), more.end());
  ASSERT_TRUE(knn.processFrame(frameOf("t0", 1000), pts).empty());
}

// Events as JSON lines and the decisions, from t1's steps [begin, end) and the session's end.
std::vector<std::string> feedT1(KnnChangeClassifier& knn, size_t begin, size_t end, bool finish) {
  std::vector<std::string> out;
  const std::vector<Step> steps = t1Steps();
  for (size_t i = begin; i < end; ++i)
    for (const ChangeEvent& e : knn.processFrame(steps[i].frame, steps[i].points))
      out.push_back(eventToJsonLine(e));
  if (!finish) return out;
  knn.upsertInstance(cupAt(4, 3.0f), gridIn(3, 5));
  for (const ChangeEvent& e : knn.endSession()) out.push_back(eventToJsonLine(e));
  for (const auto& d : knn.decisions()) {
    std::ostringstream os;
    os.precision(17);
    os << "decision " << d.id << ' ' << d.evaluated << d.removed << d.added << ' '
       << d.last.fresh_points << ' ' << d.last.matches << ' ' << d.last.ratio;
    out.push_back(os.str());
  }
  return out;
}

std::string stateOf(const KnnChangeClassifier& knn) {
  std::ostringstream os;
  knn.writeStateTo(os);
  return os.str();
}

// What `target` says refusing `bytes` as its state ("accepted" when it does not refuse them).
std::string rejectionOf(KnnChangeClassifier& target, const std::string& bytes) {
  std::istringstream is(bytes);
  try {
    target.readStateFrom(is);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "accepted";
}

// A frame of rig "rig-b", a second rig on the bus.
DecodedFrame otherRigFrame(const std::string& session, int64_t utime) {
  DecodedFrame f = frameOf(session, utime);
  f.rig_id = "rig-b";
  return f;
}

TEST(KnnClassifierState, RestoredMidSessionDecidesLikeTheUninterruptedRun) {
  const DetectionConfig config = smallReservoir();
  KnnChangeClassifier whole(config);
  feedT0(whole);
  const std::vector<std::string> reference = feedT1(whole, 0, 4, true);
  ASSERT_GE(reference.size(), 6u);

  for (size_t cut : {size_t{0}, size_t{1}, size_t{2}, size_t{3}}) {
    std::string saved;
    {
      KnnChangeClassifier first(config);
      feedT0(first);
      feedT1(first, 0, cut, false);
      saved = stateOf(first);
    }
    KnnChangeClassifier restored(config);
    std::istringstream is(saved);
    restored.readStateFrom(is);
    EXPECT_TRUE(stateOf(restored) == saved) << "cut " << cut;  // nothing lost, same bytes
    EXPECT_EQ(feedT1(restored, cut, 4, true), reference) << "restored after t1 frame " << cut;

    // A restart with an empty classifier (today's behaviour: the loop re-upserts the instances)
    // decides otherwise, so the equality above is the restored state's doing.
    KnnChangeClassifier empty(config);
    upsertCups(empty);
    EXPECT_NE(feedT1(empty, cut, 4, true), reference) << "cut " << cut;
  }
}

TEST(KnnClassifierState, ReservoirGeneratorIsPartOfTheState) {
  // Cut between cup 1's two mixed views: the second one goes through the reservoir (12 kept of
  // 25 + 36), so the kept points, and the match count, follow the restored generator.
  const DetectionConfig config = smallReservoir();
  KnnChangeClassifier first(config);
  feedT0(first);
  feedT1(first, 0, 2, false);
  const std::string saved = stateOf(first);
  KnnChangeClassifier restored(config);
  std::istringstream is(saved);
  restored.readStateFrom(is);
  KnnChangeClassifier whole(config);
  feedT0(whole);
  const auto reference = feedT1(whole, 0, 4, true);
  const auto got = feedT1(restored, 2, 4, true);
  EXPECT_EQ(got, reference);
  // The same state with cup 1's generator advanced differently gives other bytes: the
  // generator is in the state (two classifiers diverging only in RNG draws differ).
  KnnChangeClassifier other(config);
  feedT0(other);
  feedT1(other, 0, 1, false);
  feedT1(other, 2, 3, false);  // a second mixed view of cup 1 at once: more reservoir draws
  EXPECT_TRUE(stateOf(other) != saved);
}

TEST(KnnClassifierState, SameStateGivesTheSameBytes) {
  const DetectionConfig config = smallReservoir();
  KnnChangeClassifier a(config), b(config);
  feedT0(a);
  feedT1(a, 0, 3, false);
  feedT0(b);
  feedT1(b, 0, 3, false);
  const std::string bytes = stateOf(a);
  EXPECT_TRUE(stateOf(a) == bytes);  // writing does not change the state
  EXPECT_TRUE(stateOf(b) == bytes);
  // Restored maps are filled in key order, not in the original insertion order: still the same
  // bytes, twice.
  KnnChangeClassifier c(config);
  std::istringstream is(bytes);
  c.readStateFrom(is);
  EXPECT_TRUE(stateOf(c) == bytes);
  EXPECT_TRUE(stateOf(c) == stateOf(c));
  EXPECT_GT(bytes.size(), 1000u);  // the cell maps and fresh points are in it
}

TEST(KnnClassifierState, TruncatedOrCorruptStateIsRejectedNamingTheField) {
  const DetectionConfig config = smallReservoir();
  KnnChangeClassifier a(config);
  feedT0(a);
  feedT1(a, 0, 3, false);
  const std::string good = stateOf(a);

  KnnChangeClassifier target(config);
  feedT0(target);
  const std::string before = stateOf(target);
  std::set<std::string> fields;
  for (size_t keep = 0; keep < good.size(); ++keep) {
    std::istringstream is(good.substr(0, keep));
    try {
      target.readStateFrom(is);
      ADD_FAILURE() << "a state cut to " << keep << " of " << good.size() << " bytes was accepted";
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("knn"), std::string::npos) << what;
      fields.insert(what);
    }
  }
  EXPECT_TRUE(stateOf(target) == before) << "a failed read changed the classifier";
  // The messages name the field they stopped in (not one generic message for all).
  EXPECT_TRUE(fields.count("truncated data reading knn pass of rig 'rig' session"));
  EXPECT_TRUE(
      fields.count("truncated data reading knn instance 1 in the pass of rig 'rig' fresh points"));
  EXPECT_TRUE(fields.count("truncated data reading knn pass of rig 'rig' points cell"));
  EXPECT_GT(fields.size(), 20u);

  std::string bad_magic = good;
  bad_magic[0] = 'X';
  EXPECT_EQ(rejectionOf(target, bad_magic), "not a knn classifier state (bad magic)");
  // A huge pass or instance count is refused before anything is allocated.
  // header 8 | class count 8 | 2 class names (u32 + 3, u32 + 5) | pass count 8 | rig u32 + 3 |
  // session u32 + 2 | start 8 | frames 8 | flag 1 | last frame: utime 8, rig u32 + 3, session
  // u32 + 2, seq 8 | cell count 8 | cells (3 floats + class) | instance count
  const size_t passes_at = 8 + 8 + (4 + 3) + (4 + 5);
  const size_t cells_at = passes_at + 8 + (4 + 3) + (4 + 2) + 8 + 8 + 1 + 8 + (4 + 3) + (4 + 2) + 8;
  uint64_t cells = 0;
  good.copy(reinterpret_cast<char*>(&cells), 8, cells_at);
  ASSERT_GT(cells, 0u);
  ASSERT_LT(cells, 100000u);
  const size_t count_at = cells_at + 8 + cells * 16;
  {
    std::string many = good;
    const uint64_t rigs = 5000;
    many.replace(passes_at, 8, reinterpret_cast<const char*>(&rigs), 8);
    EXPECT_EQ(rejectionOf(target, many), "knn pass count: implausible 5000");
  }
  {
    // Instance 1's pass rig (after its origin rig) renamed: a view of a pass that is not there.
    const std::string rig("\x03\0\0\0rig", 7);
    size_t at = good.find(rig, good.find(rig, count_at) + 1);
    ASSERT_NE(at, std::string::npos);
    std::string orphan = good;
    orphan[at + 6] = 'x';
    EXPECT_EQ(rejectionOf(target, orphan), "knn instance 1 in the pass of rig 'rix': no such pass");
    // Its count of passes (the u64 before that rig) larger than the passes there are.
    std::string more = good;
    const uint64_t two = 2;
    more.replace(at - 8, 8, reinterpret_cast<const char*>(&two), 8);
    EXPECT_EQ(rejectionOf(target, more), "knn instance 1 pass count: 2 for 1 passes");
  }
  {
    // Two passes of one rig: rig-b's pass renamed to the first rig's.
    KnnChangeClassifier two_rigs(config);
    feedT0(two_rigs);
    ASSERT_TRUE(two_rigs.processFrame(otherRigFrame("b1", 2000), {}).empty());
    std::string twice = stateOf(two_rigs);
    const size_t b = twice.find(std::string("\x05\0\0\0rig-b", 9));
    ASSERT_NE(b, std::string::npos);
    twice.replace(b, 9, std::string("\x03\0\0\0rig", 7));
    EXPECT_EQ(rejectionOf(target, twice), "knn pass of rig 'rig': listed twice");
  }
  std::string huge = good;
  const uint64_t n = 1ull << 40;
  huge.replace(count_at, 8, reinterpret_cast<const char*>(&n), 8);
  const std::string refused = rejectionOf(target, huge);
  EXPECT_NE(refused.find("knn instance count: implausible"), std::string::npos) << refused;
}

// --- two rigs on one bus ---

// t1's steps, each after a frame of rig-b (session b1 for two of them and b2 after: it sees cups
// 1-3 standing, while rig sees cups 1 and 2 gone and never looks at cup 3, and in b2 cup 5
// too); then the end. Cup 5, first seen in t1 and confirmed between rig-b's frame and rig's
// second one, appeared in rig's pass, as did cup 4, confirmed after t1's last frame. Events as
// JSON lines (each rig's own), with a save and restore of the state after `restore_after` steps
// (none: -1).
std::vector<std::string> feedInterleaved(const DetectionConfig& config, int restore_after) {
  auto knn = std::make_unique<KnnChangeClassifier>(config);
  feedT0(*knn);
  std::vector<std::string> out;
  const std::vector<Step> steps = t1Steps();
  for (size_t i = 0; i < steps.size(); ++i) {
    if (static_cast<int>(i) == restore_after) {
      const std::string saved = stateOf(*knn);
      knn = std::make_unique<KnnChangeClassifier>(config);
      std::istringstream is(saved);
      knn->readStateFrom(is);
    }
    std::vector<FramePoint> cups;
    for (float x : {0.0f, 1.0f, 2.0f, 4.0f})
      if (x < 4 || i >= 2)
        for (const FramePoint& p : labelled(gridIn(x, 5), 0)) cups.push_back(p);
    for (const ChangeEvent& e :
         knn->processFrame(otherRigFrame(i < 2 ? "b1" : "b2", steps[i].frame.utime - 500), cups))
      out.push_back(eventToJsonLine(e));
    if (i == 1) {
      MonitoredInstance cup5 = cupAt(5, 4.0f);
      cup5.first_session = "t1";
      knn->upsertInstance(cup5, gridIn(4, 5));
    }
    for (const ChangeEvent& e : knn->processFrame(steps[i].frame, steps[i].points))
      out.push_back(eventToJsonLine(e));
  }
  knn->upsertInstance(cupAt(4, 3.0f), gridIn(3, 5));
  for (const ChangeEvent& e : knn->endSession()) out.push_back(eventToJsonLine(e));
  return out;
}

std::vector<std::string> ofRig(const std::vector<std::string>& lines, const std::string& rig) {
  std::vector<std::string> out;
  for (const std::string& l : lines)
    if (l.find("\"rig_id\":\"" + rig + "\"") != std::string::npos) out.push_back(l);
  return out;
}

TEST(KnnClassifierState, AnotherRigsFramesBetweenARigsFramesEndNoneOfItsPasses) {
  const DetectionConfig config = smallReservoir();
  KnnChangeClassifier alone(config);
  feedT0(alone);
  std::vector<std::string> reference = feedT1(alone, 0, 4, true);
  reference.erase(std::remove_if(reference.begin(), reference.end(),
                                 [](const std::string& l) { return l.rfind("decision", 0) == 0; }),
                  reference.end());
  ASSERT_GE(reference.size(), 3u);

  const std::vector<std::string> both = feedInterleaved(config, -1);
  // Rig "rig"'s t1 decides as it did alone: rig-b's frames, and the end of rig-b's pass b1,
  // neither ended its pass nor added to its fresh points. Cup 5 is its addition too, decided at
  // its end: no earlier pass saw its place.
  std::vector<std::string> rig = ofRig(both, "rig");
  auto cup5 = std::find_if(rig.begin(), rig.end(), [](const std::string& l) {
    return l.find("\"instance_id\":5,") != std::string::npos;
  });
  ASSERT_NE(cup5, rig.end());
  EXPECT_NE(cup5->find("\"kind\":\"added\""), std::string::npos) << *cup5;
  rig.erase(cup5);
  EXPECT_EQ(rig, reference);
  // Rig-b's pass b2 ends with the input, after rig's, which called cups 1-3 removed: b2 saw them
  // in each of its two frames, so they are back (RETURNED, from b2; b1 decided nothing).
  const std::vector<std::string> b = ofRig(both, "rig-b");
  EXPECT_EQ(ofRig(both, "rig").size() + b.size(), both.size());
  ASSERT_EQ(b.size(), 3u);
  for (size_t i = 0; i < b.size(); ++i) {
    EXPECT_NE(b[i].find("\"instance_id\":" + std::to_string(i + 1) + ","), std::string::npos)
        << b[i];
    EXPECT_NE(b[i].find("\"kind\":\"returned\""), std::string::npos) << b[i];
    EXPECT_NE(b[i].find("\"session_id\":\"b2\""), std::string::npos) << b[i];
    EXPECT_NE(b[i].find("\"evidence_frames\":2"), std::string::npos) << b[i];
  }
  // And a save and restore between the rigs' frames changes none of it.
  for (int cut : {1, 2, 3}) EXPECT_EQ(feedInterleaved(config, cut), both) << "restored at " << cut;
}

// A version 1 state (one pass for the bus, as written before passes were per rig): session t1
// of rig "rig" after one frame that saw nothing, cups 1-3 with their t0 samples as reference.
std::string version1State(const std::string& session, bool with_reference) {
  std::ostringstream os;
  const char tag[4] = {'C', 'M', 'K', 'N'};
  binio::putHeader(os, tag, 1);
  binio::putString(os, session);
  binio::put<int64_t>(os, 5000);  // session start
  binio::put<int64_t>(os, 1);     // frames in it
  binio::put<uint8_t>(os, 0);     // evaluated since the frame
  binio::put<int64_t>(os, 5000);  // last frame: utime, rig, session, seq
  binio::putString(os, "rig");
  binio::putString(os, session);
  binio::put<int64_t>(os, 5);
  binio::put<uint64_t>(os, 2);
  binio::putString(os, "cup");
  binio::putString(os, "table");
  binio::put<uint64_t>(os, 3);
  auto points = [&](const std::vector<Eigen::Vector3f>& pts) {
    std::vector<float> flat;
    for (const auto& p : pts) flat.insert(flat.end(), {p.x(), p.y(), p.z()});
    binio::putVector(os, flat);
  };
  for (int64_t id = 1; id <= 3; ++id) {
    const MonitoredInstance cup = cupAt(id, id - 1.0f);
    writeMonitoredInstance(os, cup);
    points(gridIn(id - 1, 6));                                                    // sample
    points(with_reference ? gridIn(id - 1, 6) : std::vector<Eigen::Vector3f>());  // reference
    for (int a = 0; a < 3; ++a) binio::put(os, with_reference ? cup.bbox.min()[a] : 0.0);
    for (int a = 0; a < 3; ++a) binio::put(os, with_reference ? cup.bbox.max()[a] : 0.0);
    binio::put<uint8_t>(os, with_reference);
    points({});                                    // fresh points
    binio::putVector(os, std::vector<int32_t>());  // their classes
    binio::put<int64_t>(os, 0);                    // fresh seen
    std::ostringstream rng;
    rng << std::mt19937_64(0x6b6e6e00ull + static_cast<uint64_t>(id));
    binio::putString(os, rng.str());
    for (int flag = 0; flag < 4; ++flag) binio::put<uint8_t>(os, 0);  // removed .. evaluated
    binio::put<int64_t>(os, 0);                                       // last fresh utime
    binio::put<uint8_t>(os, 0);                                       // last classification
    binio::put<int64_t>(os, 0);
    binio::put<uint8_t>(os, 0);
    binio::put<int64_t>(os, 0);
    binio::put<double>(os, 0);
  }
  binio::put<uint64_t>(os, 0);  // earlier sessions' cells
  binio::put<uint64_t>(os, 0);  // the session's cells
  return os.str();
}

TEST(KnnClassifierState, AVersion1StateLoadsAsThePassOfItsLastFramesRig) {
  const DetectionConfig config = smallReservoir();
  // The same state as this version keeps it: the cups, then t1's first frame, seeing nothing.
  KnnChangeClassifier now(config);
  upsertCups(now);
  ASSERT_TRUE(now.processFrame(frameOf("t1", 5000), {}).empty());

  KnnChangeClassifier old(config);
  std::istringstream is(version1State("t1", true));
  old.readStateFrom(is);
  EXPECT_TRUE(stateOf(old) == stateOf(now));  // byte for byte: nothing lost or added
  const std::vector<Step> steps = t1Steps();
  std::vector<std::string> a, b;
  for (size_t i = 1; i < steps.size(); ++i) {
    for (const ChangeEvent& e : now.processFrame(steps[i].frame, steps[i].points))
      a.push_back(eventToJsonLine(e));
    for (const ChangeEvent& e : old.processFrame(steps[i].frame, steps[i].points))
      b.push_back(eventToJsonLine(e));
  }
  for (const ChangeEvent& e : now.endSession()) a.push_back(eventToJsonLine(e));
  for (const ChangeEvent& e : old.endSession()) b.push_back(eventToJsonLine(e));
  EXPECT_EQ(b, a);
  EXPECT_EQ(a.size(), 2u);  // cups 2 and 3 removed

  // A reference with no session is a broken state; the classifier keeps the one it had.
  const std::string before = stateOf(old);
  EXPECT_EQ(rejectionOf(old, version1State("", true)),
            "knn instance 1 reference flag: set before any session");
  EXPECT_TRUE(stateOf(old) == before);
}

// --- through ChangePipeline snapshots, on the simulated lab scene ---

class KnnPipelineSnapshotTest : public test::LabScenePipelineTest {
 protected:
  void SetUp() override {
    mapping_.n_discard = 200;
    detection_.detector = "knn";
  }

  std::vector<std::string> uninterrupted() const {
    std::vector<std::string> out;
    ChangePipeline p(mapping_, detection_);
    run(p, 0, frames_->size(), &out);
    finish(p, &out);
    return out;
  }
  StateSnapshot snapshotAfter(size_t cut, std::vector<std::string>* events) const {
    ChangePipeline p(mapping_, detection_);
    run(p, 0, cut, events);
    return roundTrip(p.snapshot(StateMeta{}));
  }

  MappingConfig mapping_;
  DetectionConfig detection_;
};

TEST_F(KnnPipelineSnapshotTest, RestoredMidSessionDecidesLikeTheUninterruptedRun) {
  ASSERT_EQ(frames_->size(), 180u);
  const std::vector<std::string> reference = uninterrupted();
  ASSERT_GE(reference.size(), 3u) << "the scene must give knn events for this test to mean much";
  int differing_without = 0;
  // In the first pass, at the session change, and in the second pass.
  for (size_t cut : {size_t{45}, size_t{90}, size_t{120}, size_t{150}}) {
    std::vector<std::string> got;
    StateSnapshot saved = snapshotAfter(cut, &got);
    ASSERT_TRUE(saved.sections.count("knn")) << "cut " << cut;
    std::cout << "knn section after frame " << cut << ": " << saved.sections.at("knn").size()
              << " bytes (detection section " << saved.sections.at("detection").size() << ")\n";
    std::vector<std::string> without = got;
    {
      ChangePipeline restored(mapping_, detection_, saved);
      EXPECT_TRUE(restored.snapshot(StateMeta{}).sections.at("knn") == saved.sections.at("knn"))
          << "cut " << cut;
      run(restored, cut, frames_->size(), &got);
      finish(restored, &got);
      EXPECT_EQ(got, reference) << "restored at frame " << cut;
    }
    // The same snapshot without the section (an older one) still loads, and restarts the
    // classifier empty: that must decide otherwise, or the equality above proves nothing.
    saved.sections.erase("knn");
    ChangePipeline old(mapping_, detection_, saved);
    run(old, cut, frames_->size(), &without);
    finish(old, &without);
    if (without != reference) ++differing_without;
  }
  EXPECT_GE(differing_without, 3);
}

TEST_F(KnnPipelineSnapshotTest, VisibilitySnapshotsCarryNoKnnSection) {
  detection_.detector = "visibility";
  std::vector<std::string> ignored;
  EXPECT_EQ(snapshotAfter(100, &ignored).sections.count("knn"), 0u);
}

TEST_F(KnnPipelineSnapshotTest, BrokenKnnSectionIsRejectedByName) {
  std::vector<std::string> ignored;
  StateSnapshot saved = snapshotAfter(100, &ignored);
  const std::string good = saved.sections.at("knn");
  for (size_t keep : {size_t{0}, size_t{3}, size_t{50}, good.size() / 2, good.size() - 1}) {
    saved.sections["knn"] = good.substr(0, keep);
    try {
      ChangePipeline restored(mapping_, detection_, saved);
      ADD_FAILURE() << "a knn section cut to " << keep << " bytes was accepted";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()).rfind("state section knn: ", 0), 0u) << e.what();
    }
  }
  saved.sections["knn"] = "XXXX" + good.substr(4);
  EXPECT_THROW(ChangePipeline(mapping_, detection_, saved), std::runtime_error);
}

}  // namespace
}  // namespace changemon
