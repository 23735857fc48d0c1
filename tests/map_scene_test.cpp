// Scene-level split and merge behaviour of the labelled map on small simulated scenes (the
// simulator's own seeds, not the benchmark's): touching same-class objects (books on a shelf,
// phones and keyboards side by side) must come out as one instance each.
#include <gtest/gtest.h>

#include "mapping/core/frame_decoder.h"
#include "mapping/integration/labelled_map.h"
#include "mapping/simulation/instance_metrics.h"
#include "mapping/simulation/simulator.h"

namespace changemon {
namespace {

struct SceneRun {
  InstanceMetrics metrics;
  size_t confirmed = 0;
};

SceneRun mapScene(const std::string& preset, uint64_t seed, const std::string& noise,
                  int n_sample) {
  sim::SimOptions options;
  options.preset = preset;
  options.seed = seed;
  options.frames_per_session = 90;
  options.sessions = 2;
  options.setNoiseLevel(noise);
  sim::Simulator simulator(options);
  MappingConfig config;
  config.n_sample = n_sample;
  // Objects are evaluated from 200 sample-equivalent points; confirm them from there too (the
  // default 1000 needs longer scans than a test's 90 frames).
  config.n_discard = 200;
  LabelledMap map(config);
  const GroundTruth truth_without = simulator.groundTruthWithoutVisibility();
  // Only the reference pass is mapped: keep the objects present in t0 at their t0 place.
  std::vector<MetricObject> t0_objects;
  for (const auto& o : truth_without.objects) {
    if (!o.monitored) continue;
    if (std::find(o.present_in.begin(), o.present_in.end(), "t0") == o.present_in.end()) continue;
    t0_objects.push_back({o.gt_id, o.category, o.bbox_min, o.bbox_max, 0});
  }
  ObservedPointCounter counter(&t0_objects, config.resolution);
  simulator.run([&](const RawFrame& raw, const sim::FrameTruth& truth) {
    if (truth.session != 0) return;
    DecodeResult d = decodeFrame(raw);
    ASSERT_TRUE(d.ok()) << d.detail;
    map.integrate(*d.frame);
    const double weight = 5000.0 / double(std::max<size_t>(1, map.lastPoints().size()));
    for (const FramePoint& p : map.lastPoints()) counter.add(p.position, weight);
  });
  std::vector<MetricInstance> confirmed;
  const auto& reg = map.registry();
  for (const auto& [id, rec] : reg.records()) {
    if (!rec.confirmed()) continue;
    MetricInstance mi{id, reg.category(rec.class_id).name, {}};
    for (const auto& k : rec.footprint) mi.voxel_centers.push_back(reg.voxelCenter(k));
    confirmed.push_back(std::move(mi));
  }
  InstanceMetricsParams params;
  params.voxel = config.resolution;
  SceneRun run;
  run.metrics = computeInstanceMetrics(t0_objects, confirmed, params);
  run.confirmed = confirmed.size();
  std::printf("%s seed %llu %s n_sample %d: %s\n", preset.c_str(),
              static_cast<unsigned long long>(seed), noise.c_str(), n_sample,
              instanceMetricsJson(run.metrics).c_str());
  return run;
}

// Regression floors, below issue 4's targets (split-free >= 0.95, over-merge <= 0.02, purity
// >= 0.95 on the benchmark set), which the association does not reach yet: measured here
// 0.84 / 0.00 / 1.00 (clean shelf) and 0.42 / 0.04 / 1.00 (office, default noise, 90 frames:
// most misses are objects seen in fewer than min_frames frames or 100 points so far; dropping
// the labels of mask bleed, mapping/core/occlusion_edge.h, took it from 0.47 and purity from
// 0.99).
TEST(MapScene, DenseShelfCleanBooksStaySeparate) {
  const SceneRun r = mapScene("dense_shelf", 4242, "clean", 0);
  ASSERT_GT(r.metrics.objects_evaluated, 50);
  EXPECT_GE(r.metrics.split_free_fraction, 0.8);
  EXPECT_LE(r.metrics.over_merge_fraction, 0.03);
  EXPECT_GE(r.metrics.purity_median, 0.95);
}

TEST(MapScene, OfficeDefaultNoiseSplitsAndMergesRarely) {
  const SceneRun r = mapScene("office", 4243, "default", 0);
  ASSERT_GT(r.metrics.objects_evaluated, 30);
  EXPECT_GE(r.metrics.split_free_fraction, 0.40);
  EXPECT_LE(r.metrics.over_merge_fraction, 0.08);
  EXPECT_GE(r.metrics.purity_median, 0.95);
}

}  // namespace
}  // namespace changemon
