// The scene simulator: determinism, geometry of rendered frames, ground-truth visibility
// against a brute-force count, the rules of the change generator, and the noise statistics.
// Seeds here are the tests' own, never the benchmark's.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <set>

#include "mapping/core/frame_decoder.h"
#include "mapping/simulation/benchmark_set.h"
#include "mapping/simulation/ground_truth.h"
#include "mapping/simulation/scene_builder.h"
#include "mapping/simulation/scene_presets.h"
#include "mapping/simulation/sim_random.h"
#include "mapping/simulation/simulator.h"

namespace changemon::sim {
namespace {

// FNV-1a over every byte a frame carries.
struct Hasher {
  uint64_t h = 1469598103934665603ULL;
  void add(const void* data, size_t n) {
    const auto* p = static_cast<const uint8_t*>(data);
    for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ULL;
  }
  void add(const std::string& s) { add(s.data(), s.size()); }
  void add(const RawFrame& f) {
    add(&f.utime, sizeof f.utime);
    add(f.session_id);
    add(f.world_T_camera.data(), sizeof(double) * 16);
    add(f.depth.data(), f.depth.size());
    add(f.confidence.data(), f.confidence.size());
    add(f.labels.data(), f.labels.size());
    for (const auto& s : f.segments) {
      add(&s.id, sizeof s.id);
      add(s.category);
      add(&s.score, sizeof s.score);
    }
  }
};

uint64_t hashRun(const SimOptions& o, std::string* gt_json = nullptr) {
  Hasher h;
  Simulator sim(o);
  GroundTruth gt = sim.run([&](const RawFrame& f, const FrameTruth&) { h.add(f); });
  const std::string json = groundTruthToJson(gt);
  if (gt_json) *gt_json = json;
  h.add(json);
  return h.h;
}

SimOptions smallOptions(const std::string& preset, uint64_t seed, int frames) {
  SimOptions o;
  o.preset = preset;
  o.seed = seed;
  o.frames_per_session = frames;
  return o;
}

TEST(Simulator, SameSeedSameBytesDifferentSeedDifferent) {
  std::string a_json, b_json;
  const uint64_t a = hashRun(smallOptions("living_room", 77, 3), &a_json);
  const uint64_t b = hashRun(smallOptions("living_room", 77, 3), &b_json);
  const uint64_t c = hashRun(smallOptions("living_room", 78, 3));
  EXPECT_EQ(a, b);
  EXPECT_EQ(a_json, b_json);
  EXPECT_NE(a, c);
}

TEST(Simulator, ScenesAndChangesDoNotDependOnTheFrameBudgetOrRunOrder) {
  SimOptions few = smallOptions("office", 91, 2), many = smallOptions("office", 91, 40);
  Simulator a(few), b(many);
  GroundTruth ga = a.groundTruthWithoutVisibility(), gb = b.groundTruthWithoutVisibility();
  EXPECT_NE(ga.sessions[0].frame_count, gb.sessions[0].frame_count);
  for (auto* g : {&ga, &gb})
    for (auto& s : g->sessions) s.frame_count = 0;
  EXPECT_EQ(groundTruthToJson(ga), groundTruthToJson(gb));
  // Two simulators of the same options, run in the opposite order, give the same frames.
  Simulator c(few);
  std::vector<uint64_t> hc, ha;
  auto collect = [](std::vector<uint64_t>* out) {
    return [out](const RawFrame& f, const FrameTruth&) {
      Hasher h;
      h.add(f);
      out->push_back(h.h);
    };
  };
  c.run(collect(&hc));
  a.run(collect(&ha));
  EXPECT_EQ(ha, hc);
  EXPECT_EQ(ha.size(), 4u);
}

TEST(Simulator, CleanDepthIsExactAndBackProjectsOntoTheHitSurface) {
  SimOptions o = smallOptions("office", 5, 3);
  o.setNoiseLevel("clean");
  Simulator sim(o);
  int checked = 0;
  sim.run([&](const RawFrame& raw, const FrameTruth& t) {
    DecodeResult r = decodeFrame(raw);
    ASSERT_TRUE(r.ok()) << r.detail;
    const DecodedFrame& f = *r.frame;
    for (int i = 0; i < f.width() * f.height(); ++i) {
      ASSERT_EQ(f.depth_m[i], t.render->true_depth[i]);
      ASSERT_EQ(f.confidence[i], kConfidenceHigh);
    }
    // Known pixels: back-project through the decoded pose and check the point lies on the
    // surface of the object the pixel's ray hit, and its label names that object's class.
    for (int v = 7; v < f.height(); v += 23)
      for (int u = 5; u < f.width(); u += 31) {
        const int i = v * f.width() + u;
        const Eigen::Vector3d p = f.world_T_camera * pixelToCamera(f.camera, u, v, f.depth_m[i]);
        const SimObject& obj = t.scene->objects[t.render->hit_object[i]];
        if (obj.parts.empty()) {  // room shell: on one of its faces
          const Eigen::AlignedBox3d& room = t.scene->room;
          double d = 1e9;
          for (int a = 0; a < 3; ++a)
            d = std::min({d, std::abs(p[a] - room.min()[a]), std::abs(p[a] - room.max()[a])});
          EXPECT_LT(d, 1e-4);
        } else {
          bool on_boundary = false, inside = false;
          for (const auto& part : obj.parts) {
            on_boundary |= part.contains(p, 1e-4);
            inside |= part.contains(p, -1e-4);
          }
          EXPECT_TRUE(on_boundary && !inside) << obj.category << " at pixel " << u << "," << v;
        }
        const int16_t s = f.segment_index[i];
        ASSERT_GE(s, 0);
        EXPECT_EQ(f.segments[s].category, obj.category);
        ++checked;
      }
  });
  EXPECT_GT(checked, 100);
}

// One box in front of a wall, partly hidden by a second box; a few views.
struct SmallScene {
  Scene scene;
  std::vector<Eigen::Isometry3d> poses;
  int target = -1;
};
SmallScene makeSmallScene() {
  SmallScene s;
  std::mt19937_64 rng(3);
  SceneBuilder b(&s.scene, &rng);
  b.room(4, 4, 2.6);
  auto box = [&](const std::string& cat, Eigen::Vector3d c, Eigen::Vector3d size, double yaw) {
    SimObject o;
    o.category = cat;
    o.is_thing = true;
    o.monitored = true;
    o.gt_id = 100 + static_cast<int>(s.scene.objects.size());
    o.parts.push_back(Primitive::box(poseXYZYaw(c, yaw), size));
    s.scene.objects.push_back(o);
    return static_cast<int>(s.scene.objects.size()) - 1;
  };
  s.target = box("book", Eigen::Vector3d(2, 2, 0.25), Eigen::Vector3d(0.4, 0.3, 0.5), 0.3);
  box("cup", Eigen::Vector3d(1.6, 1.55, 0.15), Eigen::Vector3d(0.2, 0.2, 0.3), 0);
  s.scene.build();
  const Eigen::Vector3d look(2, 2, 0.25);
  // All from one side: the far faces stay unseen.
  for (const auto& eye : {Eigen::Vector3d(0.6, 0.8, 1.4), Eigen::Vector3d(2.1, 0.4, 1.2),
                          Eigen::Vector3d(1.0, 0.6, 0.6)})
    s.poses.push_back(lookAt(eye, look));
  return s;
}

// Brute force: for every surface sample and every view, cast the exact ray from the camera to
// the sample and see whether it gets there (present) or at least that far (absent).
double bruteForceFraction(const Scene& scene, const std::vector<SurfacePoint>& points,
                          const std::vector<Eigen::Isometry3d>& poses, const CameraIntrinsics& k,
                          bool present, double tol) {
  int seen = 0;
  for (const auto& s : points) {
    bool ok = false;
    for (const auto& T : poses) {
      const Eigen::Vector3d eye = T.translation();
      if (s.normal.dot(eye - s.position) <= 0) continue;
      const Eigen::Vector3d pc = T.inverse() * s.position;
      if (pc.z() <= 0) continue;
      const double u = k.fx * pc.x() / pc.z() + k.cx, v = k.fy * pc.y() / pc.z() + k.cy;
      if (u < -0.5 || v < -0.5 || u >= k.width - 0.5 || v >= k.height - 0.5) continue;
      RayHit hit;
      const Eigen::Vector3d dir = s.position - eye;
      if (!scene.castRay(eye, dir, 1e-9, &hit)) continue;
      const double reach = hit.t * dir.norm(), dist = dir.norm();
      if (present ? std::abs(reach - dist) <= tol : reach >= dist - tol) {
        ok = true;
        break;
      }
    }
    seen += ok;
  }
  return static_cast<double>(seen) / points.size();
}

TEST(Visibility, AgreesWithBruteForceForPresentAndAbsentObjects) {
  SmallScene s = makeSmallScene();
  const CameraIntrinsics k = defaultDepthCamera();
  VisibilityOptions vo;
  const std::vector<SurfacePoint> points = sampleExposedSurface(s.scene, s.target, vo);
  // The bottom face stands on the floor: hidden, so not part of the denominator.
  for (const auto& p : points) EXPECT_GT(p.normal.z(), -0.5);
  ASSERT_GT(points.size(), 1000u);

  for (bool present : {true, false}) {
    Scene scene = s.scene;
    if (!present) {
      scene.objects[s.target].parts.clear();  // removed: only its former surface is left
      scene.build();
    }
    VisibilityAccumulator acc(vo);
    acc.addObject(7, points, present);
    std::mt19937_64 rng(1);
    RenderedDepth r;
    for (size_t f = 0; f < s.poses.size(); ++f) {
      renderDepth(scene, k, s.poses[f], DepthNoise::clean(), rng, &r);
      acc.addFrame(static_cast<int>(f), 1000 + static_cast<int64_t>(f), k, s.poses[f], r.true_depth,
                   {});
    }
    const double brute = bruteForceFraction(scene, points, s.poses, k, present, 0.01);
    const ObjectVisibility v = acc.result(7);
    EXPECT_GT(brute, 0.2);
    EXPECT_LT(brute, 0.95);  // the cup and the far side hide part of it
    EXPECT_NEAR(v.visible_fraction, brute, 0.03) << (present ? "present" : "absent");
    EXPECT_EQ(v.first_frame, 0);
    EXPECT_EQ(v.first_utime, 1000);
  }
}

TEST(Visibility, UnusablePixelsDoNotCount) {
  SmallScene s = makeSmallScene();
  const CameraIntrinsics k = defaultDepthCamera();
  const std::vector<SurfacePoint> points = sampleExposedSurface(s.scene, s.target, {});
  VisibilityAccumulator acc;
  acc.addObject(1, points, true);
  std::mt19937_64 rng(1);
  RenderedDepth r;
  renderDepth(s.scene, k, s.poses[0], DepthNoise::clean(), rng, &r);
  acc.addFrame(0, 0, k, s.poses[0], r.true_depth, std::vector<uint8_t>(r.true_depth.size(), 0));
  EXPECT_EQ(acc.result(1).visible_fraction, 0.0);
  EXPECT_EQ(acc.result(1).first_frame, -1);
}

TEST(SessionChanges, FollowTheRules) {
  int laptop_cases = 0, wedged_removed = 0;
  for (const std::string preset : {"office", "lab", "living_room", "dense_shelf", "random"})
    for (uint64_t seed : {11u, 12u, 13u}) {
      SimOptions o = smallOptions(preset, seed, 1);
      o.sessions = 3;
      Simulator sim(o);
      const Scene& t0 = sim.scenes()[0];
      int monitored = 0;
      for (const auto& obj : t0.objects) monitored += obj.monitored;
      const SessionChangeSet& c = sim.changes()[1];
      const double share = static_cast<double>(c.removed.size()) / monitored;
      EXPECT_GE(share, 0.15) << preset << seed;
      EXPECT_LE(share, 0.30) << preset << seed;
      EXPECT_GE(c.added.size(), 2u);
      EXPECT_GE(c.moved.size(), 1u) << preset << seed;
      EXPECT_TRUE(sim.changes()[2].moved.empty());
      for (int32_t id : c.removed) {
        const SimObject& obj = t0.objects[t0.indexOf(id)];
        EXPECT_TRUE(obj.monitored);
        EXPECT_EQ(sim.scenes()[1].indexOf(id), -1);
        wedged_removed += obj.wedged;
        if (obj.category == "laptop" && obj.companion_gt_id &&
            sim.scenes()[1].indexOf(obj.companion_gt_id) >= 0)
          ++laptop_cases;
      }
      // The registration error stays within its bounds.
      const Eigen::Isometry3d E = c.registration_error;
      EXPECT_LE(E.translation().norm(), 0.015 + 1e-9);
      EXPECT_LE(Eigen::AngleAxisd(E.rotation()).angle(), 0.5 * M_PI / 180 + 1e-9);
      EXPECT_GT(E.translation().norm(), 0.0);

      // Ground truth: moves are a removal at bbox plus an addition at moved_to.
      const GroundTruth gt = sim.groundTruthWithoutVisibility();
      std::map<std::string, int> changes;
      for (const auto& g : gt.objects) {
        ++changes[g.change];
        if (g.change == "moved") {
          ASSERT_TRUE(g.moved_to_min && g.moved_to_max);
          const Eigen::Vector3d before = 0.5 * (g.bbox_min + g.bbox_max);
          const Eigen::Vector3d after = 0.5 * (*g.moved_to_min + *g.moved_to_max);
          EXPECT_GT((after - before).norm(), 0.25);
          EXPECT_EQ(g.present_in.size(), 3u);
          EXPECT_EQ(g.moved_in, "t1");
        } else {
          EXPECT_FALSE(g.moved_to_min.has_value());
        }
        if (g.change == "added") {
          EXPECT_NE(g.present_in.front(), "t0") << g.gt_id;
          EXPECT_EQ(g.present_in.back(), "t2") << g.gt_id;
        }
        if (g.change == "removed") {
          EXPECT_EQ(g.present_in.front(), "t0");
          EXPECT_NE(g.present_in.back(), "t2");
        }
      }
      EXPECT_EQ(changes["moved"], static_cast<int>(c.moved.size()));
      EXPECT_EQ(changes["removed"],
                static_cast<int>(c.removed.size() + sim.changes()[2].removed.size()));
      if (preset == "office") {
        EXPECT_GE(laptop_cases, 1) << "office seed " << seed;
      }
    }
  EXPECT_GT(wedged_removed, 10);
}

// A moved object's new place has measures of its own: a pass may look where the object was and
// never where it went (or the reverse), and the addition is scored on where it went. Checked
// against the rendered frames: a new place no usable pixel of the pass hit was not observed, and
// one hit often was.
TEST(Simulator, AMovedObjectsNewPlaceIsObservedOnlyWhereThePassSawIt) {
  int unseen = 0, seen = 0, differ = 0;
  for (uint64_t seed : {31u, 32u, 33u}) {
    SimOptions o = smallOptions("office", seed, 40);
    Simulator sim(o);
    std::map<int32_t, int> hits;  // gt_id -> usable pixels of t1 on the object (at its new place)
    const GroundTruth gt = sim.run([&](const RawFrame& f, const FrameTruth& t) {
      if (t.session != 1) return;
      for (size_t i = 0; i < t.render->hit_object.size(); ++i) {
        const int32_t idx = t.render->hit_object[i];
        if (idx >= 0 && t.render->depth[i] > 0 && f.confidence[i] == kConfidenceHigh)
          ++hits[t.scene->objects[size_t(idx)].gt_id];
      }
    });
    for (const GroundTruthObject& g : gt.objects) {
      if (g.change != "moved") continue;
      ASSERT_EQ(g.moved_to_visible_fraction.size(), 2u) << g.gt_id;  // t0 and t1
      const double now = g.moved_to_visible_fraction.at("t1");
      const int n = hits.count(g.gt_id) ? hits[g.gt_id] : 0;
      if (n == 0) {
        ++unseen;
        EXPECT_EQ(now, 0.0) << "seed " << seed << " object " << g.gt_id;
        EXPECT_FALSE(g.moved_to_first_observed_frame.count("t1"));
      } else if (n >= 200) {
        ++seen;
        EXPECT_GT(now, 0.1) << "seed " << seed << " object " << g.gt_id << ": " << n << " px";
        EXPECT_TRUE(g.moved_to_first_observed_frame.count("t1"));
      }
      if (std::abs(now - g.visible_fraction.at("t1")) > 0.2) ++differ;
    }
  }
  EXPECT_GT(seen, 0);
  EXPECT_GT(unseen + differ, 0) << "no case tells the new place's measures from the old place's";
}

TEST(SessionChanges, LaterPassesCoverSomethingWellSomethingBarelyAndSomethingNot) {
  Simulator sim(smallOptions("office", 21, 1));
  const auto& cov = sim.coverage()[1];
  EXPECT_TRUE(std::count(cov.begin(), cov.end(), Coverage::kWell) > 0);
  EXPECT_TRUE(std::count(cov.begin(), cov.end(), Coverage::kGlimpse) > 0);
  EXPECT_TRUE(std::count(cov.begin(), cov.end(), Coverage::kNone) > 0);
  for (Coverage c : sim.coverage()[0]) EXPECT_EQ(c, Coverage::kWell);
}

TEST(DepthSensor, NoiseSigmaAtTwoMetresMatchesTheModel) {
  Scene scene;
  std::mt19937_64 build_rng(1);
  SceneBuilder b(&scene, &build_rng);
  b.room(6, 6, 3);
  scene.build();
  const CameraIntrinsics k = defaultDepthCamera();
  // Facing the -x wall squarely from 2 m.
  const Eigen::Isometry3d T = lookAt(Eigen::Vector3d(2, 3, 1.5), Eigen::Vector3d(0, 3, 1.5));
  DepthNoise noise;
  noise.invalid_rate = 0;
  std::mt19937_64 rng = makeRng(4, "test-depth");
  RenderedDepth r;
  double sum = 0, sum2 = 0;
  int n = 0;
  for (int rep = 0; rep < 3; ++rep) {
    renderDepth(scene, k, T, noise, rng, &r);
    for (int v = 60; v < 132; ++v)
      for (int u = 80; u < 176; ++u) {
        const int i = v * k.width + u;
        ASSERT_NEAR(r.true_depth[i], 2.0, 1e-9);
        const double e = r.depth[i] - r.true_depth[i];
        sum += e;
        sum2 += e * e;
        ++n;
      }
  }
  const double mean = sum / n, sigma = std::sqrt(sum2 / n - mean * mean);
  const double expected = 0.001 + 0.0025 * 4;
  EXPECT_NEAR(sigma, expected, 0.2 * expected);
  EXPECT_NEAR(mean, 0.0, 0.001);
}

TEST(DepthSensor, EdgesAreLowConfidenceWithMixedPixelsAndFarIsLow) {
  SmallScene s = makeSmallScene();
  const CameraIntrinsics k = defaultDepthCamera();
  std::mt19937_64 rng(9);
  RenderedDepth r;
  renderDepth(s.scene, k, s.poses[0], DepthNoise(), rng, &r);
  int edges = 0, edge_low = 0, mixed = 0, invalid = 0;
  for (int v = 1; v + 1 < k.height; ++v)
    for (int u = 1; u + 1 < k.width; ++u) {
      const int i = v * k.width + u;
      invalid += r.depth[i] == 0;
      const double z = r.true_depth[i];
      const double jump =
          std::max(std::abs(r.true_depth[i + 1] - z), std::abs(r.true_depth[i - 1] - z));
      if (jump < 0.3) continue;
      ++edges;
      edge_low += r.confidence[i] == kConfidenceLow;
      // A mixed pixel lies well between the two surfaces, far from its own.
      mixed += r.depth[i] > 0 && std::abs(r.depth[i] - z) > 0.1;
    }
  EXPECT_GT(edges, 50);
  EXPECT_EQ(edge_low, edges);
  EXPECT_GT(mixed, edges / 5);
  EXPECT_LT(mixed, edges);
  EXPECT_GT(invalid, 0);
  for (size_t i = 0; i < r.depth.size(); ++i)
    if (r.depth[i] > 4.05) {
      EXPECT_EQ(r.confidence[i], kConfidenceLow);
    }
}

TEST(Segmenter, RatesMatchTheParametersAndIdsAreFresh) {
  // A synthetic frame: two big things on stuff; no rendering needed.
  Scene scene;
  std::mt19937_64 brng(1);
  SceneBuilder b(&scene, &brng);
  b.room(5, 5, 3);
  auto thing = [&](const char* cat) {
    SimObject o;
    o.category = cat;
    o.is_thing = true;
    o.monitored = true;
    o.gt_id = static_cast<int>(scene.objects.size()) + 1;
    scene.objects.push_back(o);
    return static_cast<int>(scene.objects.size()) - 1;
  };
  const int laptop = thing("laptop"), cup = thing("cup");
  const int w = 64, h = 48;
  std::vector<int32_t> hit(w * h, scene.room_face_object[0]);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      if (v > 30) hit[v * w + u] = scene.room_face_object[4];
      if (u >= 5 && u < 25 && v >= 5 && v < 25) hit[v * w + u] = laptop;
      if (u >= 35 && u < 55 && v >= 10 && v < 40) hit[v * w + u] = cup;
    }
  SegmenterNoise noise;
  noise.spurious_per_frame = 0.5;
  int visible = 0, missed = 0, wrong = 0, spurious = 0, repeated_ids = 0;
  std::set<int32_t> previous;
  const int frames = 3000;
  for (int f = 0; f < frames; ++f) {
    std::mt19937_64 rng = makeRng(5, "test-seg", f);
    std::vector<int32_t> labels;
    std::vector<Segment> segs;
    SegmentationStats st;
    segmentFrame(scene, hit, w, h, noise, rng, &labels, &segs, &st);
    visible += st.things_visible;
    missed += st.things_missed;
    wrong += st.things_wrong_class;
    spurious += st.spurious;
    std::set<int32_t> ids;
    for (const auto& s : segs) ids.insert(s.id);
    for (int32_t l : labels) EXPECT_TRUE(l == 0 || ids.count(l));
    if (ids == previous) ++repeated_ids;
    previous = ids;
    // Stuff is labelled, one segment per class.
    int walls = 0;
    for (const auto& s : segs) walls += s.category == "wall";
    EXPECT_LE(walls, 1);
  }
  EXPECT_EQ(visible, 2 * frames);
  EXPECT_NEAR(static_cast<double>(missed) / visible, 0.08, 0.015);
  EXPECT_NEAR(static_cast<double>(wrong) / (visible - missed), 0.03, 0.01);
  EXPECT_NEAR(static_cast<double>(spurious) / frames, 0.5, 0.05);
  EXPECT_LT(repeated_ids, frames / 100);
}

TEST(Segmenter, CleanLabelsAreExact) {
  SmallScene s = makeSmallScene();
  const CameraIntrinsics k = defaultDepthCamera();
  std::mt19937_64 rng(2);
  RenderedDepth r;
  renderDepth(s.scene, k, s.poses[0], DepthNoise::clean(), rng, &r);
  std::vector<int32_t> labels;
  std::vector<Segment> segs;
  segmentFrame(s.scene, r.hit_object, k.width, k.height, SegmenterNoise::clean(), rng, &labels,
               &segs);
  std::map<int32_t, std::string> cat;
  for (const auto& seg : segs) cat[seg.id] = seg.category;
  for (size_t i = 0; i < labels.size(); ++i)
    ASSERT_EQ(cat.at(labels[i]), s.scene.objects[r.hit_object[i]].category);
}

TEST(Presets, EveryPresetHasFurnitureAndMonitoredClutter) {
  for (const auto& name : presetNames()) {
    const Scene s = buildPreset(name, 42);
    std::map<std::string, int> count;
    for (const auto& o : s.objects) ++count[o.category];
    EXPECT_GE(s.room.sizes().x(), 4.0) << name;
    EXPECT_LE(s.room.sizes().x(), 8.0) << name;
    EXPECT_GT(count["book"], 3) << name;
    EXPECT_GT(count["table"] + count["shelf"], 0) << name;
    EXPECT_GT(count["cell phone"] + count["cup"] + count["bottle"], 2) << name;
    int monitored = 0;
    for (const auto& o : s.objects) monitored += o.monitored;
    EXPECT_GE(monitored, 20) << name;
    // Objects do not interpenetrate (books touch, nothing overlaps by more than 1 mm).
    for (size_t i = 0; i < s.objects.size(); ++i) {
      if (!s.objects[i].is_thing) continue;
      const Eigen::Vector3d c = s.objects[i].aabb().center();
      EXPECT_FALSE(s.occupied(c, static_cast<int>(i))) << name << " " << s.objects[i].category;
    }
  }
  EXPECT_THROW(buildPreset("garage", 1), std::invalid_argument);
  const Scene office = buildPreset("office", 42);
  int laptops_with_keyboard = 0, chairs = 0;
  for (const auto& o : office.objects) {
    laptops_with_keyboard += o.category == "laptop" && o.companion_gt_id != 0;
    chairs += o.category == "chair";
  }
  EXPECT_GE(laptops_with_keyboard, 1);
  EXPECT_GE(chairs, 3);
}

TEST(Benchmark, SetMeetsItsTotalsAndCoversEveryPresetAndNoiseLevel) {
  std::set<std::string> presets, levels;
  BenchmarkCounts total;
  for (const BenchmarkEntry& e : benchmarkSet()) {
    presets.insert(e.options.preset);
    levels.insert(e.noise_level);
    const BenchmarkCounts c = countGroundTruth(Simulator(e.options).groundTruthWithoutVisibility());
    total.objects += c.objects;
    total.removed += c.removed;
    total.added += c.added;
  }
  EXPECT_GE(benchmarkSet().size(), 8u);
  EXPECT_EQ(presets.size(), presetNames().size());
  EXPECT_EQ(levels, (std::set<std::string>{"clean", "default", "heavy"}));
  EXPECT_GE(total.objects, kBenchmarkMinObjects);
  EXPECT_GE(total.removed, kBenchmarkMinRemoved);
  EXPECT_GE(total.added, kBenchmarkMinAdded);
}

TEST(SimOptions, RejectsOutOfRangeValuesByName) {
  SimOptions o;
  o.fps = 25;
  try {
    Simulator s(o);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("fps"), std::string::npos);
  }
  EXPECT_THROW(o.setNoiseLevel("loud"), std::invalid_argument);
}

}  // namespace
}  // namespace changemon::sim
