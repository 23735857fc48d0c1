// Google Benchmark of the hot kernels of one frame, each measured alone on simulated 256x192
// frames (office preset, default noise), so a change to one kernel can be measured by itself:
//   decode            decodeFrame (validation, depth/label conversion)
//   back-projection   LabelledMap's pixel selection + back-projection + keys
//   de-duplication    LabelledMap's radix sort of (Morton code, segment) and per-voxel runs
//   octree update     LabelledOcTree::integrateBatch of one frame's unique voxels
//   footprint         evaluateFootprint of a 256-voxel footprint in view
//   integrate         the whole LabelledMap::integrate, for reference
// Back-projection and de-duplication are private steps of LabelledMap::integrate, so they are
// timed through its public per-stage timer (IntegrationTiming, manual time); a direct call would
// need LabelledMap::backProject/sortAndGroup (or a free kernel function) to be public.
//
// Run: build/tests/bench/kernels_bench [--benchmark_filter=Octree]. Not a test.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "detection/detection_config.h"
#include "detection/evidence/footprint_evidence.h"
#include "mapping/core/depth_noise_estimate.h"
#include "mapping/core/frame_decoder.h"
#include "mapping/integration/labelled_map.h"
#include "mapping/octree/labelled_octree.h"
#include "mapping/simulation/simulator.h"

namespace changemon {
namespace {

// A few frames of the office preset's reference pass, rendered once.
const std::vector<RawFrame>& rawFrames() {
  static const std::vector<RawFrame> frames = [] {
    sim::SimOptions options;
    options.preset = "office";
    options.seed = 1;
    options.frames_per_session = 16;
    options.sessions = 2;
    options.setNoiseLevel("default");
    std::vector<RawFrame> out;
    sim::Simulator(options).run([&](const RawFrame& raw, const sim::FrameTruth& truth) {
      if (truth.session == 0) out.push_back(raw);
    });
    return out;
  }();
  return frames;
}

const std::vector<DecodedFrame>& decodedFrames() {
  static const std::vector<DecodedFrame> frames = [] {
    std::vector<DecodedFrame> out;
    for (const RawFrame& raw : rawFrames()) {
      DecodeResult r = decodeFrame(raw);
      if (!r.ok()) throw std::runtime_error("simulated frame rejected: " + r.detail);
      out.push_back(std::move(*r.frame));
    }
    return out;
  }();
  return frames;
}

MappingConfig configFor(const benchmark::State& state) {
  MappingConfig m;
  m.resolution = double(state.range(0)) / 100.0;
  m.n_sample = int(state.range(1));
  return m;
}

void BM_Decode(benchmark::State& state) {
  const RawFrame& raw = rawFrames()[8];
  for (auto _ : state) {
    DecodeResult r = decodeFrame(raw);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_Decode)->Unit(benchmark::kMicrosecond);

// Integrates the same frame again and again into one map (steady state: a re-visited view) and
// reports the chosen stage's own timer.
template <int64_t IntegrationTiming::*Stage>
void integrateStage(benchmark::State& state) {
  LabelledMap map(configFor(state));
  const DecodedFrame& frame = decodedFrames()[8];
  map.integrate(frame);
  int64_t points = 0;
  for (auto _ : state) {
    const IntegrationResult r = map.integrate(frame);
    state.SetIterationTime(double(r.timing.*Stage) / 1e6);
    points = r.points;
  }
  state.counters["points"] = double(points);
}

void BM_BackProject(benchmark::State& state) {
  integrateStage<&IntegrationTiming::backproject_us>(state);
}
void BM_Dedup(benchmark::State& state) { integrateStage<&IntegrationTiming::dedup_us>(state); }
void BM_Integrate(benchmark::State& state) { integrateStage<&IntegrationTiming::total_us>(state); }

// Arguments: resolution in cm, n_sample (0 = every pixel).
#define CHANGEMON_STAGE_ARGS \
  Args({2, 0})->Args({5, 0})->Args({2, 5000})->UseManualTime()->Unit(benchmark::kMicrosecond)
BENCHMARK(BM_BackProject)->CHANGEMON_STAGE_ARGS;
BENCHMARK(BM_Dedup)->CHANGEMON_STAGE_ARGS;
BENCHMARK(BM_Integrate)->CHANGEMON_STAGE_ARGS;

// One frame's unique voxels as integrateBatch wants them (sorted by Morton code, no duplicates),
// from the points LabelledMap used, labelled with their majority class of the map.
std::vector<VoxelObservation> frameBatch(const LabelledMap& map, const LabelledOcTree& tree) {
  std::vector<VoxelObservation> batch;
  for (const FramePoint& p : map.lastPoints()) {
    VoxelObservation o;
    o.key = tree.coordToKey(octomap::point3d(p.position.x(), p.position.y(), p.position.z()));
    o.morton = mortonCode(o.key);
    o.class_id = p.segment >= 0 ? 1 : 0;
    batch.push_back(o);
  }
  std::sort(batch.begin(), batch.end(), [](const VoxelObservation& a, const VoxelObservation& b) {
    return a.morton < b.morton;
  });
  batch.erase(std::unique(batch.begin(), batch.end(),
                          [](const VoxelObservation& a, const VoxelObservation& b) {
                            return a.morton == b.morton;
                          }),
              batch.end());
  return batch;
}

// Arguments: resolution in cm, 1 = into a fresh tree each time (new leaves), 0 = into a tree
// that already holds the frame (a re-visited view: updates and saturated skips).
void BM_OctreeUpdate(benchmark::State& state) {
  MappingConfig m;
  m.resolution = double(state.range(0)) / 100.0;
  m.n_sample = 0;
  LabelledMap map(m);
  map.integrate(decodedFrames()[8]);
  const std::vector<VoxelObservation> batch = frameBatch(map, map.tree());
  const bool fresh = state.range(1) != 0;
  auto identity = [](uint32_t id) { return id; };
  LabelledOcTree warm(m.resolution);
  warm.integrateBatch(batch, identity, nullptr);
  for (auto _ : state) {
    if (fresh) {
      state.PauseTiming();
      auto tree = std::make_unique<LabelledOcTree>(m.resolution);
      state.ResumeTiming();
      benchmark::DoNotOptimize(tree->integrateBatch(batch, identity, nullptr));
      state.PauseTiming();
      tree.reset();
      state.ResumeTiming();
    } else {
      benchmark::DoNotOptimize(warm.integrateBatch(batch, identity, nullptr));
    }
  }
  state.counters["voxels"] = double(batch.size());
}
BENCHMARK(BM_OctreeUpdate)
    ->Args({2, 0})
    ->Args({2, 1})
    ->Args({5, 0})
    ->Args({5, 1})
    ->Unit(benchmark::kMicrosecond);

// Projection of one instance footprint (256 voxel centres on the surfaces the frame sees, the
// detector's per-instance cap) into the frame: the visibility detector's per-instance kernel.
// Second argument: the layer-below rule (support_behind_shift) on (1) or off (0), side by side.
void BM_FootprintProjection(benchmark::State& state) {
  MappingConfig m;
  m.n_sample = 0;
  LabelledMap map(m);
  const DecodedFrame& frame = decodedFrames()[8];
  map.integrate(frame);
  std::vector<Eigen::Vector3f> voxels;
  const auto& points = map.lastPoints();
  const size_t count = size_t(state.range(0));
  for (size_t i = 0; i < count && !points.empty(); ++i)
    voxels.push_back(points[(i * points.size()) / count].position);
  FootprintEvidenceParams params = FootprintEvidenceParams::fromConfig(DetectionConfig{});
  if (state.range(1) == 0) params.support_behind_shift = 0;
  const EvidenceFrame evidence(frame, params);
  for (auto _ : state) {
    FootprintEvidence e = evaluateFootprint(evidence, "book", voxels, m.resolution);
    benchmark::DoNotOptimize(e);
  }
  state.counters["voxels"] = double(voxels.size());
}
BENCHMARK(BM_FootprintProjection)
    ->Args({256, 0})
    ->Args({256, 1})
    ->Args({4096, 0})
    ->Args({4096, 1})
    ->Unit(benchmark::kMicrosecond);

// The sensor check's work on one sampled frame: the noise estimate's plane fits over every
// 5 x 5 tile of a full 256 x 192 frame (the daemon samples every 4th frame of a session).
void BM_DepthNoiseTiles(benchmark::State& state) {
  const DecodedFrame& frame = decodedFrames()[8];
  DepthNoiseEstimator estimator;
  for (auto _ : state) estimator.addFrame(frame);
  state.counters["tiles_per_frame"] =
      double(estimator.tilesUsed() + estimator.tilesRejected()) / double(state.iterations());
}
BENCHMARK(BM_DepthNoiseTiles)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace changemon

BENCHMARK_MAIN();
