// `changemon bench [--frames N] [--scene PRESET] [--seed S] [--threads 1|2] [--quick] [--json]
//  [--no-octomap]`: the performance benchmark of issue 7. Simulated 256x192 frames (default
// noise: clutter, depth noise, segmenter noise) go through the real ChangePipeline (decode,
// integrate, detect); each frame's CPU time (this thread's clock) and wall time are measured.
//
// Phases, in this order (memory first, before any frame cache exists):
//  1. growth and memory: one pipeline at 2 cm, every pixel, fed the simulator's two passes of
//     the room over and over (each loop re-renders the same frames, re-stamped onto one 60 Hz
//     clock, as a new session "loop<k>-t<s>") until 10k frames; ms/frame over the loop-long
//     window ending at 1k, 5k and 10k frames (the same images in every window), resident
//     memory at 5k and 10k;
//  2. throughput: --frames cached frames (the two passes) at 2 and 5 cm, n_sample 0 and 5000;
//     median/p99 ms and sustained fps = frames / CPU seconds, stage shares (the pipeline's wall
//     stage timings); with --threads 2 also 2 cm full with decoding on a second thread;
//  3. baseline: octomap::OcTree::insertPointCloud (default sensor model, 2 cm) of the same world
//     points the 2 cm full pipeline used, from the camera position, on a few of those frames;
//  4. instances, and frames and instances together, in one lockstep run. The base stream is a
//     part of the room: the first half of the growth loop's first pass (125 frames), looped (a new
//     session per loop, re-stamped like phase 1), so that the room's own confirmed instances stay
//     below the smallest target (the whole room holds more: phase 1's memory line counts them).
//     Pipelines: three "young" ones that integrate the last 1k frames of the stream and one "old"
//     one that integrates all 10k. Before the last window (the growth loop's length, 500 frames)
//     each is topped up to exactly its count of confirmed instances (50, 200, 1000; the old one
//     1000) with synthetic frames (bench_support.h, on top of the 1k / 10k room frames): books on
//     walls far outside the room, so almost all of the instances are in the map but never in view;
//     what this measures is the cost of a map that holds many instances, not of many instances in
//     view. Then all four integrate the window's frames in lockstep (frame k on each pipeline in
//     turn, the order rotating), so a change of the machine's load hits all alike. Instance growth
//     = young@1000 / young@50; combined growth = old (10k frames, 1000 instances) / young (1k
//     frames, 50 instances). The counts printed are the confirmed instances when the window starts
//     and ends (re-seen room objects may still be confirmed in the window).

#include <octomap/OcTree.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "daemon/cli/bench_support.h"
#include "daemon/cli/command.h"
#include "daemon/service/bounded_queue.h"
#include "daemon/util/arg_parser.h"
#include "detection/change_pipeline.h"
#include "detection/detection_loop.h"
#include "mapping/io/json_writer.h"
#include "mapping/simulation/scene_presets.h"

namespace changemon::cli {
namespace {

constexpr const char* kProgram = "changemon bench";
constexpr double kTargetFrameMs = 1000.0 / 60.0;

struct BenchOptions {
  int frames = 300;  // cached frames of the throughput phase (two passes)
  std::string scene = "office";
  uint64_t seed = 1;
  int threads = 2;
  bool quick = false;
  bool octomap = true;
  int growth_loop_frames = 500;  // frames of one simulator run (two passes) in the growth phases
  // The first point plus multiples of the loop (see runGrowthLockstep).
  std::vector<int64_t> growth_points = {1000, 5000, 10000};
  std::vector<int> instance_targets = {50, 200, 1000};
  int instance_loop_frames = 125;  // the looped part of the room in phase 4 (a prefix of t0)
  int octomap_frames = 5;
};

// Wall-clock micros per stage, summed over a run (from FrameOutcome::timing).
struct StageSums {
  int64_t decode = 0, align = 0, backproject = 0, dedup = 0, associate = 0, tree = 0, registry = 0,
          views = 0, integrate_other = 0, detect = 0, total = 0;
  void add(const PipelineTiming& t) {
    const IntegrationTiming& i = t.integrate;
    decode += t.decode_us;
    align += t.align_us;
    backproject += i.backproject_us;
    dedup += i.dedup_us;
    associate += i.associate_us;
    tree += i.tree_us;
    registry += i.registry_us;
    views += i.views_us;
    integrate_other += i.total_us - (i.backproject_us + i.dedup_us + i.associate_us + i.tree_us +
                                     i.registry_us + i.views_us);
    detect += t.detect_us;
    total += t.total_us;
  }
  // (name, micros) in pipeline order; "other" is what the stage timers do not cover.
  std::vector<std::pair<const char*, int64_t>> named() const {
    const int64_t covered = decode + align + backproject + dedup + associate + tree + registry +
                            views + integrate_other + detect;
    return {{"decode", decode},
            {"align", align},
            {"backproject", backproject},
            {"dedup", dedup},
            {"associate", associate},
            {"tree", tree},
            {"registry", registry},
            {"views", views},
            {"integrate_other", integrate_other},
            {"detect", detect},
            {"other", std::max<int64_t>(0, total - covered)}};
  }
};

struct RunResult {
  std::string name;
  std::vector<double> cpu_ms, wall_ms;
  StageSums stages;
  double points_per_frame = 0;
  double voxels_per_frame = 0;
  size_t tree_bytes = 0;
  size_t confirmed = 0;

  double fps() const {  // sustained: frames per CPU second of one core
    double s = 0;
    for (double ms : cpu_ms) s += ms;
    return s > 0 ? 1000.0 * double(cpu_ms.size()) / s : 0;
  }
};

struct OctomapResult {
  std::vector<double> cpu_ms;
  double points_per_frame = 0;
};

struct GrowthResult {
  std::vector<double> window_ms;         // median CPU ms per window, one per growth point
  std::vector<StageSums> window_stages;  // summed stage wall micros per window
  std::vector<size_t> window_frames;
  double rss_mid_mb = 0, rss_end_mb = 0, peak_rss_mb = 0;
  size_t tree_bytes = 0, view_bytes = 0, registry_bytes = 0;
  size_t keyframes = 0, confirmed = 0;
  Eigen::Vector3d room = Eigen::Vector3d::Zero();
  int loop_frames = 0;
  // Lockstep run (runGrowthLockstep): per growth point, the old pipeline's window median and
  // the concurrently measured young pipeline's (at the first point); the first pair is equal.
  std::vector<double> lockstep_old_ms, lockstep_young_ms;
  double ratio() const {
    return lockstep_young_ms.empty() || lockstep_young_ms.back() <= 0
               ? 0
               : lockstep_old_ms.back() / lockstep_young_ms.back();
  }
};

// One pipeline of the instance lockstep run (runInstanceLockstep).
struct InstanceArm {
  int64_t frames = 0;         // frames of the room integrated when its window ends
  int target = 0;             // confirmed instances asked for
  size_t base_confirmed = 0;  // the room's own confirmed instances before the top-up
  size_t confirmed = 0;       // confirmed when the window starts ...
  size_t confirmed_end = 0;   // ... and when it ends
  int64_t synthetic_frames = 0;
  bench::SampleStats cpu;  // over the window
  StageSums stages;        // summed stage wall micros over the window
};

struct InstanceLockstepResult {
  int loop_frames = 0;             // the looped part of the room
  int window_frames = 0;           // timed frames per pipeline
  std::vector<InstanceArm> young;  // one per instance target, at the first growth point
  InstanceArm old;                 // at the last growth point, with the largest target
  double instanceRatio() const {
    return young.empty() || young.front().cpu.median <= 0
               ? 0
               : young.back().cpu.median / young.front().cpu.median;
  }
  double combinedRatio() const {
    return young.empty() || young.front().cpu.median <= 0
               ? 0
               : old.cpu.median / young.front().cpu.median;
  }
};

struct TwoThreadResult {
  double fps = 0;  // frames / wall seconds, decoding overlapped with integration + detection
  bench::SampleStats consumer_cpu;
  double wall_s = 0;
};

MappingConfig mappingFor(double resolution, int n_sample) {
  MappingConfig m;
  m.resolution = resolution;
  m.n_sample = n_sample;
  return m;
}

// Processes one frame through the pipeline, timing it; throws when the frame is rejected (the
// simulated stream must be valid, a rejection would make the figures meaningless).
FrameOutcome timedProcess(ChangePipeline& pipeline, const RawFrame& raw, RunResult* run) {
  const int64_t cpu0 = bench::threadCpuMicros(), wall0 = bench::wallMicros();
  FrameOutcome out = pipeline.process(raw);
  const int64_t cpu = bench::threadCpuMicros() - cpu0, wall = bench::wallMicros() - wall0;
  if (!out.accepted)
    throw std::runtime_error("frame seq " + std::to_string(raw.seq) + " of session " +
                             raw.session_id + " rejected: " + rejectReasonName(out.reason) + ": " +
                             out.detail);
  if (run) {
    run->cpu_ms.push_back(double(cpu) / 1e3);
    run->wall_ms.push_back(double(wall) / 1e3);
    run->stages.add(out.timing);
    run->points_per_frame += double(out.integration.points);
    run->voxels_per_frame += double(out.integration.unique_voxels);
  }
  return out;
}

void finishRun(const ChangePipeline& pipeline, RunResult* run) {
  const double n = std::max<double>(1, double(run->cpu_ms.size()));
  run->points_per_frame /= n;
  run->voxels_per_frame /= n;
  run->tree_bytes = pipeline.map().tree().memoryUsage();
  run->confirmed = pipeline.map().registry().confirmedCount();
}

// One configuration over the cached frames. When `clouds` is given, the world points of the
// frames at `cloud_frames` are kept for the OctoMap baseline, with the camera position.
RunResult runConfig(const std::string& name, const std::vector<RawFrame>& frames,
                    const MappingConfig& mapping, const std::vector<size_t>& cloud_frames,
                    std::vector<std::pair<octomap::Pointcloud, octomap::point3d>>* clouds) {
  RunResult run;
  run.name = name;
  ChangePipeline pipeline(mapping, DetectionConfig{});
  for (size_t k = 0; k < frames.size(); ++k) {
    timedProcess(pipeline, frames[k], &run);
    if (!clouds || std::find(cloud_frames.begin(), cloud_frames.end(), k) == cloud_frames.end())
      continue;
    octomap::Pointcloud cloud;
    for (const FramePoint& p : pipeline.map().lastPoints())
      cloud.push_back(p.position.x(), p.position.y(), p.position.z());
    const auto& T = frames[k].world_T_camera;  // row-major camera-to-world
    clouds->emplace_back(std::move(cloud),
                         octomap::point3d(float(T[3]), float(T[7]), float(T[11])));
  }
  finishRun(pipeline, &run);
  return run;
}

// The cheapest honest parallelism the public API allows: ChangePipeline::process is one call
// (decode, integrate, detect on one thread), and back-projection and de-duplication are private
// steps of LabelledMap::integrate. So a second thread decodes frame k+1 (FrameDecoder) while
// this one integrates and detects frame k (LabelledMap::integrate + DetectionLoop, the calls
// ChangePipeline::process makes after decoding). Throughput = frames / wall seconds.
TwoThreadResult runTwoThreads(const std::vector<RawFrame>& frames, const MappingConfig& mapping) {
  const DetectionConfig detection;
  LabelledMap map(mapping);
  DetectionLoop::Detectors which;
  which.visibility = detection.detector == "visibility";
  which.knn = detection.detector == "knn";
  DetectionLoop loop(detection, &map, which);
  BoundedQueue<DecodedFrame> queue(2);
  std::atomic<bool> produced{false};
  std::string error;
  const int64_t wall0 = bench::wallMicros();
  std::thread producer([&] {
    FrameDecoder decoder;
    for (const RawFrame& raw : frames) {
      DecodeResult decoded = decoder.decode(raw);
      if (!decoded.ok()) {
        error = std::string("frame rejected: ") + rejectReasonName(decoded.reason);
        break;
      }
      while (!queue.waitForRoom(std::chrono::seconds(1))) {
      }
      queue.push(std::move(*decoded.frame));
    }
    produced = true;
    queue.close();
  });
  std::vector<double> cpu_ms;
  for (;;) {
    std::optional<DecodedFrame> frame = queue.pop(std::chrono::milliseconds(200));
    if (!frame) {
      if (produced && queue.size() == 0) break;
      continue;
    }
    const int64_t cpu0 = bench::threadCpuMicros();
    map.integrate(*frame);
    loop.afterIntegrate(*frame);
    cpu_ms.push_back(double(bench::threadCpuMicros() - cpu0) / 1e3);
  }
  producer.join();
  if (!error.empty()) throw std::runtime_error("two-thread run: " + error);
  TwoThreadResult r;
  r.wall_s = double(bench::wallMicros() - wall0) / 1e6;
  r.fps = r.wall_s > 0 ? double(cpu_ms.size()) / r.wall_s : 0;
  r.consumer_cpu = bench::summarize(cpu_ms);
  return r;
}

OctomapResult runOctomap(
    const std::vector<std::pair<octomap::Pointcloud, octomap::point3d>>& clouds,
    double resolution) {
  OctomapResult r;
  octomap::OcTree tree(resolution);  // default sensor model: hit 0.7, miss 0.4, clamping
  for (const auto& [cloud, origin] : clouds) {
    const int64_t cpu0 = bench::threadCpuMicros();
    tree.insertPointCloud(cloud, origin);
    r.cpu_ms.push_back(double(bench::threadCpuMicros() - cpu0) / 1e3);
    r.points_per_frame += double(cloud.size());
  }
  if (!clouds.empty()) r.points_per_frame /= double(clouds.size());
  return r;
}

size_t registryBytes(const InstanceRegistry& registry) {
  std::ostringstream os;
  registry.writeTo(os);
  return os.str().size();
}

GrowthResult runGrowth(const BenchOptions& o) {
  GrowthResult g;
  g.loop_frames = o.growth_loop_frames;
  const sim::Simulator simulator(
      bench::benchSimOptions(o.scene, o.seed, std::max(1, o.growth_loop_frames / 2)));
  g.room = simulator.scenes()[0].room.sizes();
  ChangePipeline pipeline(mappingFor(0.02, 0), DetectionConfig{});
  const int64_t total = o.growth_points.back(), mid = o.growth_points[1];
  std::vector<double> cpu_ms;
  cpu_ms.reserve(size_t(total));
  std::vector<PipelineTiming> timings;
  timings.reserve(size_t(total));
  RunResult scratch;
  int64_t index = 0;
  for (int loop = 0; index < total; ++loop) {
    simulator.run([&](const RawFrame& raw, const sim::FrameTruth&) {
      if (index >= total) return;
      RawFrame frame = raw;
      bench::restamp(index, &frame);
      frame.session_id = "loop" + std::to_string(loop) + "-" + raw.session_id;
      scratch.cpu_ms.clear();
      timings.push_back(timedProcess(pipeline, frame, &scratch).timing);
      cpu_ms.push_back(scratch.cpu_ms.back());
      ++index;
      if (index == mid) g.rss_mid_mb = bench::residentMb();
      if (index == total) g.rss_end_mb = bench::residentMb();
    });
  }
  for (int64_t point : o.growth_points) {
    const int64_t begin = std::max<int64_t>(0, point - o.growth_loop_frames);
    g.window_ms.push_back(
        bench::summarize(std::vector<double>(cpu_ms.begin() + begin, cpu_ms.begin() + point))
            .median);
    StageSums stages;
    for (int64_t k = begin; k < point; ++k) stages.add(timings[size_t(k)]);
    g.window_stages.push_back(stages);
    g.window_frames.push_back(size_t(point - begin));
  }
  g.peak_rss_mb = bench::peakResidentMb();
  const LabelledMap& map = pipeline.map();
  g.tree_bytes = map.tree().memoryUsage();
  g.view_bytes = map.viewHistory().bytes();
  g.registry_bytes = registryBytes(map.registry());
  g.keyframes = map.viewHistory().size();
  g.confirmed = map.registry().confirmedCount();
  return g;
}

// Growth with frames, robust to the machine's load: one pipeline ("old") is fed the loop of
// cached frames up to the last growth point; for each later point P a fresh pipeline ("young")
// starts at frame P - P0 and is fed the same images in lockstep (frame by frame, alternating),
// so its window ending at its frame P0 coincides in time and content with the old pipeline's
// window ending at P. Ratio = old median / young median over those windows.
void runGrowthLockstep(const BenchOptions& o, GrowthResult* g) {
  const std::vector<RawFrame> loop =
      bench::simulateFrames(bench::benchSimOptions(o.scene, o.seed, o.growth_loop_frames / 2));
  const int64_t L = int64_t(loop.size()), first = o.growth_points.front();
  const int64_t total = o.growth_points.back();
  struct Young {
    int64_t start = 0;
    std::unique_ptr<ChangePipeline> pipeline;
    std::vector<double> cpu_ms;
  };
  std::vector<Young> young;
  for (size_t i = 1; i < o.growth_points.size(); ++i) {
    Young y;
    y.start = o.growth_points[i] - first;
    if (y.start % L != 0 || L > first)
      throw std::logic_error("growth points must be the first point plus loop multiples");
    young.push_back(std::move(y));
  }
  ChangePipeline old_pipeline(mappingFor(0.02, 0), DetectionConfig{});
  std::vector<double> old_ms;
  auto frameAt = [&](int64_t index) {
    RawFrame frame = loop[size_t(index % L)];
    bench::restamp(index, &frame);
    frame.session_id = "loop" + std::to_string(index / L) + "-" + frame.session_id;
    return frame;
  };
  RunResult old_run;
  for (int64_t i = 0; i < total; ++i) {
    timedProcess(old_pipeline, frameAt(i), &old_run);
    for (Young& y : young) {
      if (i < y.start || i >= y.start + first) continue;
      if (!y.pipeline)
        y.pipeline = std::make_unique<ChangePipeline>(mappingFor(0.02, 0), DetectionConfig{});
      RunResult run;
      timedProcess(*y.pipeline, frameAt(i - y.start), &run);
      y.cpu_ms.push_back(run.cpu_ms.back());
      if (i == y.start + first - 1) y.pipeline.reset();
    }
  }
  auto windowMedian = [&](const std::vector<double>& ms, int64_t end) {
    return bench::summarize(std::vector<double>(ms.begin() + (end - L), ms.begin() + end)).median;
  };
  g->lockstep_old_ms.push_back(windowMedian(old_run.cpu_ms, first));
  g->lockstep_young_ms.push_back(g->lockstep_old_ms.front());
  for (size_t i = 0; i < young.size(); ++i) {
    g->lockstep_old_ms.push_back(windowMedian(old_run.cpu_ms, o.growth_points[i + 1]));
    g->lockstep_young_ms.push_back(windowMedian(young[i].cpu_ms, first));
  }
}

// A pipeline of the instance lockstep run with its own 60 Hz stream clock.
struct LockstepArm {
  InstanceArm result;
  int64_t start = 0;         // index of the shared stream at which it starts
  int64_t stream_index = 0;  // frames it has integrated (room and synthetic)
  std::unique_ptr<ChangePipeline> pipeline;
  std::vector<double> cpu_ms;
};

// Synthetic frames (bench_support.h) until the arm's map holds exactly its target of confirmed
// instances: whole blocks of kInstancesPerBlock books, then one block with the remainder.
void topUpInstances(const CameraIntrinsics& camera, LockstepArm* arm) {
  ChangePipeline& pipeline = *arm->pipeline;
  const size_t target = size_t(arm->result.target);
  arm->result.base_confirmed = pipeline.map().registry().confirmedCount();
  const int max_blocks = 2 * arm->result.target / bench::kInstancesPerBlock + 10;
  for (int block = 0; pipeline.map().registry().confirmedCount() < target; ++block) {
    const size_t have = pipeline.map().registry().confirmedCount();
    if (block >= max_blocks)
      throw std::runtime_error("synthetic instance frames did not confirm instances (" +
                               std::to_string(have) + " of " + std::to_string(target) +
                               " confirmed after " + std::to_string(block) + " blocks)");
    RawFrame frame = bench::instanceBlockFrame(
        block, camera, int(std::min<size_t>(target - have, bench::kInstancesPerBlock)));
    for (int k = 0; k < bench::kFramesPerBlock; ++k) {
      bench::restamp(arm->stream_index++, &frame);
      timedProcess(pipeline, frame, nullptr);
      ++arm->result.synthetic_frames;
    }
  }
}

// Phase 4 (see the top of this file): young pipelines at the first growth point with each
// instance target and an old one at the last growth point with the largest, timed in lockstep
// over the same last window of a looped part of the room.
InstanceLockstepResult runInstanceLockstep(const BenchOptions& o) {
  std::vector<RawFrame> loop =
      bench::simulateFrames(bench::benchSimOptions(o.scene, o.seed, o.growth_loop_frames / 2));
  const int64_t L = o.instance_loop_frames, W = o.growth_loop_frames;
  const int64_t first = o.growth_points.front(), total = o.growth_points.back();
  if (L < 1 || L > int64_t(loop.size() / 2) || W % L != 0 || (total - first) % L != 0 ||
      first < W || o.instance_targets.empty())
    throw std::logic_error(
        "instance loop must be a part of the first pass dividing the window and the growth span");
  loop.resize(size_t(L));  // frees the frames of the rest (the four maps are big enough)
  InstanceLockstepResult result;
  result.loop_frames = int(L);
  result.window_frames = int(W);
  std::vector<LockstepArm> arms(o.instance_targets.size() + 1);
  for (size_t i = 0; i < arms.size(); ++i) {
    const bool old = i + 1 == arms.size();
    arms[i].start = old ? 0 : total - first;
    arms[i].result.target =
        old ? *std::max_element(o.instance_targets.begin(), o.instance_targets.end())
            : o.instance_targets[i];
    arms[i].result.frames = total - arms[i].start;
  }
  // Frame j of an arm's own stream: image j mod L, a new session per loop.
  auto frameFor = [&](int64_t j, LockstepArm* arm) {
    RawFrame frame = loop[size_t(j % L)];
    bench::restamp(arm->stream_index++, &frame);
    frame.session_id = "part" + std::to_string(j / L) + "-" + frame.session_id;
    return frame;
  };
  const int64_t window_begin = total - W;
  const CameraIntrinsics camera = loop.front().depth_camera;
  for (int64_t i = 0; i < total; ++i) {
    if (i == window_begin)
      for (LockstepArm& arm : arms) {
        topUpInstances(camera, &arm);
        arm.result.confirmed = arm.pipeline->map().registry().confirmedCount();
      }
    for (size_t k = 0; k < arms.size(); ++k) {
      LockstepArm& arm = arms[(k + size_t(i)) % arms.size()];  // rotate who goes first
      if (i < arm.start) continue;
      if (!arm.pipeline)
        arm.pipeline = std::make_unique<ChangePipeline>(mappingFor(0.02, 0), DetectionConfig{});
      RunResult run;
      const FrameOutcome out = timedProcess(*arm.pipeline, frameFor(i - arm.start, &arm), &run);
      if (i < window_begin) continue;
      arm.cpu_ms.push_back(run.cpu_ms.back());
      arm.result.stages.add(out.timing);
    }
  }
  for (LockstepArm& arm : arms) {
    arm.result.confirmed_end = arm.pipeline->map().registry().confirmedCount();
    arm.result.cpu = bench::summarize(arm.cpu_ms);
    arm.pipeline.reset();
  }
  for (size_t i = 0; i + 1 < arms.size(); ++i) result.young.push_back(arms[i].result);
  result.old = arms.back().result;
  return result;
}

// Evenly spread frame indices for the baseline.
std::vector<size_t> spreadIndices(size_t n, int count) {
  std::vector<size_t> out;
  for (int j = 0; j < count && n > 0; ++j)
    out.push_back(std::min(n - 1, size_t((double(j) + 0.5) * double(n) / double(count))));
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

double safeRatio(double a, double b) { return b > 0 ? a / b : 0; }

struct Report {
  BenchOptions options;
  GrowthResult growth;
  std::vector<RunResult> runs;  // 2cm_full, 5cm_full, 2cm_sampled, 5cm_sampled
  bool have_two_threads = false;
  TwoThreadResult two_threads;
  bool have_octomap = false;
  OctomapResult octomap;
  std::vector<double> pipeline_ms_octomap_frames;  // 2cm full CPU ms of the baseline's frames
  InstanceLockstepResult instances;
  double process_peak_rss_mb = 0;
  double total_s = 0;
};

const RunResult& runNamed(const Report& r, const std::string& name) {
  for (const auto& run : r.runs)
    if (run.name == name) return run;
  throw std::logic_error("no run " + name);
}

double octomapMedian(const Report& r) {
  return r.have_octomap ? bench::summarize(r.octomap.cpu_ms).median : 0;
}

void writeJson(const Report& r) {
  JsonWriter j(true);
  j.beginObject();
  const RunResult& full2 = runNamed(r, "2cm_full");
  const double pipeline_median = bench::summarize(full2.cpu_ms).median;
  // The headline keys first.
  j.field("fps_2cm_full", full2.fps());
  j.field("p99_ms_2cm_full", bench::summarize(full2.cpu_ms).p99);
  j.field("fps_5cm_full", runNamed(r, "5cm_full").fps());
  j.field("fps_2cm_sampled", runNamed(r, "2cm_sampled").fps());
  if (r.have_octomap) {
    j.field("octomap_ms_2cm", octomapMedian(r));
    j.field("ratio_vs_octomap_2cm", safeRatio(octomapMedian(r), pipeline_median));
  } else {
    j.key("octomap_ms_2cm").null();
    j.key("ratio_vs_octomap_2cm").null();
  }
  j.field("peak_rss_mb", r.growth.peak_rss_mb);
  const auto& w = r.growth.window_ms;
  j.field("growth_ratio_frames", r.growth.ratio());
  j.field("growth_ratio_instances", r.instances.instanceRatio());
  j.field("growth_ratio_combined", r.instances.combinedRatio());
  if (r.have_two_threads)
    j.field("fps_2cm_full_2threads", r.two_threads.fps);
  else
    j.key("fps_2cm_full_2threads").null();
  // Per configuration.
  for (const RunResult& run : r.runs) {
    const bench::SampleStats cpu = bench::summarize(run.cpu_ms),
                             wall = bench::summarize(run.wall_ms);
    j.field("median_ms_" + run.name, cpu.median);
    j.field("p99_ms_" + run.name, cpu.p99);
    j.field("fps_" + run.name, run.fps());
    j.field("wall_median_ms_" + run.name, wall.median);
    j.field("wall_p99_ms_" + run.name, wall.p99);
    j.field("points_per_frame_" + run.name, run.points_per_frame);
    j.field("voxels_per_frame_" + run.name, run.voxels_per_frame);
    j.field("tree_bytes_" + run.name, uint64_t(run.tree_bytes));
    j.key("stage_share_" + run.name).beginObject();
    for (const auto& [stage, us] : run.stages.named())
      j.field(stage, safeRatio(double(us), double(run.stages.total)));
    j.endObject();
  }
  if (r.have_two_threads) {
    j.field("two_threads_mode",
            "decode of frame k+1 on a second thread, integrate+detect of frame k on the first; "
            "fps = frames / wall seconds");
    j.field("two_threads_consumer_median_ms", r.two_threads.consumer_cpu.median);
  }
  if (r.have_octomap) {
    j.field("octomap_frames", uint64_t(r.octomap.cpu_ms.size()));
    j.field("octomap_points_per_frame", r.octomap.points_per_frame);
    const double same = bench::summarize(r.pipeline_ms_octomap_frames).median;
    j.field("median_ms_2cm_full_octomap_frames", same);
    j.field("ratio_vs_octomap_2cm_same_frames", safeRatio(octomapMedian(r), same));
  }
  // Growth and memory.
  j.key("growth_points").array(r.options.growth_points);
  j.key("growth_ms_lockstep_old").array(r.growth.lockstep_old_ms);
  j.key("growth_ms_lockstep_young").array(r.growth.lockstep_young_ms);
  j.key("growth_ms_single_run").array(r.growth.window_ms);
  j.field("growth_ratio_frames_single_run", safeRatio(w.back(), w.front()));
  j.field("growth_window_frames", r.growth.loop_frames);
  j.key("growth_stage_mean_ms").beginArray();  // per window, mean wall ms per stage
  for (size_t i = 0; i < r.growth.window_stages.size(); ++i) {
    j.beginObject();
    for (const auto& [stage, us] : r.growth.window_stages[i].named())
      j.field(stage, double(us) / 1e3 / double(std::max<size_t>(1, r.growth.window_frames[i])));
    j.endObject();
  }
  j.endArray();
  j.field("rss_mb_5k", r.growth.rss_mid_mb);
  j.field("rss_mb_10k", r.growth.rss_end_mb);
  j.field("rss_growth_5k_10k", safeRatio(r.growth.rss_end_mb, r.growth.rss_mid_mb) - 1.0);
  j.field("map_bytes",
          uint64_t(r.growth.tree_bytes + r.growth.view_bytes + r.growth.registry_bytes));
  j.field("map_tree_bytes", uint64_t(r.growth.tree_bytes));
  j.field("map_view_history_bytes", uint64_t(r.growth.view_bytes));
  j.field("map_registry_serialized_bytes", uint64_t(r.growth.registry_bytes));
  j.field("map_keyframes", uint64_t(r.growth.keyframes));
  j.key("room_m").array(
      std::vector<double>{r.growth.room.x(), r.growth.room.y(), r.growth.room.z()});
  j.field("process_peak_rss_mb", r.process_peak_rss_mb);
  // Instances.
  // Instances, and instances with frames (phase 4): young pipelines per target, then the old.
  const InstanceLockstepResult& in = r.instances;
  auto armArray = [&](const char* key, auto value) {
    j.key(key).beginArray();
    for (const InstanceArm& a : in.young) j.value(value(a));
    j.endArray();
  };
  armArray("instances_target", [](const InstanceArm& a) { return int64_t(a.target); });
  armArray("instances_confirmed", [](const InstanceArm& a) { return uint64_t(a.confirmed); });
  armArray("instances_confirmed_end",
           [](const InstanceArm& a) { return uint64_t(a.confirmed_end); });
  armArray("instances_room_confirmed",
           [](const InstanceArm& a) { return uint64_t(a.base_confirmed); });
  armArray("instances_median_ms", [](const InstanceArm& a) { return a.cpu.median; });
  auto stageMeans = [&](const InstanceArm& a) {  // mean wall ms per stage over the window
    j.beginObject();
    for (const auto& [stage, us] : a.stages.named())
      j.field(stage, double(us) / 1e3 / double(std::max(1, in.window_frames)));
    j.endObject();
  };
  j.key("instances_stage_mean_ms").beginArray();
  for (const InstanceArm& a : in.young) stageMeans(a);
  j.endArray();
  j.key("combined_old_stage_mean_ms");
  stageMeans(in.old);
  j.field("instances_frames", in.young.empty() ? 0 : in.young.front().frames);
  j.field("instances_loop_frames", in.loop_frames);
  j.field("instances_window_frames", in.window_frames);
  j.field("combined_old_frames", in.old.frames);
  j.field("combined_old_synthetic_frames", in.old.synthetic_frames);
  j.field("combined_old_confirmed", uint64_t(in.old.confirmed));
  j.field("combined_old_confirmed_end", uint64_t(in.old.confirmed_end));
  j.field("combined_old_room_confirmed", uint64_t(in.old.base_confirmed));
  j.field("combined_old_median_ms", in.old.cpu.median);
  if (!in.young.empty()) {
    j.field("combined_young_frames", in.young.front().frames);
    j.field("combined_young_confirmed", uint64_t(in.young.front().confirmed));
    j.field("combined_young_median_ms", in.young.front().cpu.median);
  }
  // Setup and machine.
  j.field("frames", r.options.frames);
  j.field("scene", r.options.scene);
  j.field("seed", r.options.seed);
  j.field("quick", r.options.quick);
  j.field("nproc", bench::cpuCount());
  j.field("cpu_model", bench::cpuModel());
  j.field("clock", "thread CPU time (CLOCK_THREAD_CPUTIME_ID) per frame; stage shares of wall");
  j.field("total_s", r.total_s);
  j.endObject();
  std::printf("%s\n", j.str().c_str());
}

const char* verdict(bool ok) { return ok ? "ok" : "MISSED"; }

void printTable(const Report& r) {
  std::printf(
      "changemon bench: scene %s seed %llu, %d frames 256x192 (two passes), %s; %s, %d cpus\n",
      r.options.scene.c_str(), static_cast<unsigned long long>(r.options.seed), r.options.frames,
      r.options.quick ? "quick" : "full", bench::cpuModel().c_str(), bench::cpuCount());
  std::printf("per-frame CPU time of one thread (decode + integrate + detect)\n");
  std::printf("%-13s %9s %9s %9s %9s %10s %9s %8s\n", "config", "median_ms", "p99_ms", "fps",
              "wall_med", "points/fr", "voxels/fr", "tree_MB");
  for (const RunResult& run : r.runs) {
    const bench::SampleStats cpu = bench::summarize(run.cpu_ms),
                             wall = bench::summarize(run.wall_ms);
    std::printf("%-13s %9.2f %9.2f %9.1f %9.2f %10.0f %9.0f %8.1f\n", run.name.c_str(), cpu.median,
                cpu.p99, run.fps(), wall.median, run.points_per_frame, run.voxels_per_frame,
                double(run.tree_bytes) / 1e6);
  }
  std::printf("stage shares (of summed wall time per stage)\n%-13s", "config");
  for (const auto& [stage, us] : r.runs.front().stages.named()) {
    (void)us;
    std::printf(" %8.8s", stage);
  }
  std::printf("\n");
  for (const RunResult& run : r.runs) {
    std::printf("%-13s", run.name.c_str());
    for (const auto& [stage, us] : run.stages.named()) {
      (void)stage;
      std::printf(" %7.1f%%", 100.0 * safeRatio(double(us), double(run.stages.total)));
    }
    std::printf("\n");
  }
  const RunResult& full2 = runNamed(r, "2cm_full");
  const bench::SampleStats s2 = bench::summarize(full2.cpu_ms);
  if (r.have_two_threads)
    std::printf(
        "2 threads, 2cm full: %.1f fps (frames / wall s; decode of frame k+1 overlapped with "
        "integrate+detect of frame k; consumer median %.2f ms)\n",
        r.two_threads.fps, r.two_threads.consumer_cpu.median);
  if (r.have_octomap)
    std::printf(
        "OctoMap OcTree::insertPointCloud 2cm: median %.1f ms/frame over %zu frames (%.0f "
        "points/frame); pipeline is %.0fx faster (%.0fx on those frames)\n",
        octomapMedian(r), r.octomap.cpu_ms.size(), r.octomap.points_per_frame,
        safeRatio(octomapMedian(r), s2.median),
        safeRatio(octomapMedian(r), bench::summarize(r.pipeline_ms_octomap_frames).median));
  const GrowthResult& g = r.growth;
  std::printf(
      "growth, 2cm full, room %.1f x %.1f x %.1f m, a %d-frame loop of the simulator's passes, "
      "single run:",
      g.room.x(), g.room.y(), g.room.z(), g.loop_frames);
  for (size_t i = 0; i < g.window_ms.size(); ++i)
    std::printf(" %.2f ms @%lld", g.window_ms[i],
                static_cast<long long>(r.options.growth_points[i]));
  std::printf(" (single-run ratio %.2f)\n", safeRatio(g.window_ms.back(), g.window_ms.front()));
  std::printf(
      "  lockstep, old pipeline vs a young one (at frame %lld) on the same frames at the same "
      "time:",
      static_cast<long long>(r.options.growth_points.front()));
  for (size_t i = 0; i < g.lockstep_old_ms.size(); ++i)
    std::printf(" @%lld %.2f/%.2f ms", static_cast<long long>(r.options.growth_points[i]),
                g.lockstep_old_ms[i], g.lockstep_young_ms[i]);
  std::printf(" (growth ratio %.2f)\n", g.ratio());
  for (size_t i = 0; i < g.window_stages.size(); ++i) {
    std::printf("  window @%lld mean wall ms:", static_cast<long long>(r.options.growth_points[i]));
    for (const auto& [stage, us] : g.window_stages[i].named())
      std::printf(" %s %.2f", stage,
                  double(us) / 1e3 / double(std::max<size_t>(1, g.window_frames[i])));
    std::printf("\n");
  }
  std::printf(
      "memory: rss %.1f MB @%lld, %.1f MB @%lld (+%.1f%%), peak %.1f MB; map %.1f MB (tree %.1f, "
      "view history %.1f in %zu keyframes, registry %.1f serialized); %zu confirmed\n",
      g.rss_mid_mb, static_cast<long long>(r.options.growth_points[1]), g.rss_end_mb,
      static_cast<long long>(r.options.growth_points.back()),
      100.0 * (safeRatio(g.rss_end_mb, g.rss_mid_mb) - 1.0), g.peak_rss_mb,
      double(g.tree_bytes + g.view_bytes + g.registry_bytes) / 1e6, double(g.tree_bytes) / 1e6,
      double(g.view_bytes) / 1e6, g.keyframes, double(g.registry_bytes) / 1e6, g.confirmed);
  const InstanceLockstepResult& in = r.instances;
  std::printf(
      "instances, lockstep over the last %d frames of a %d-frame part of the room looped (its own "
      "confirmed instances topped up with synthetic ones outside the room before the window):\n",
      in.window_frames, in.loop_frames);
  auto printArm = [](const InstanceArm& a) {
    std::printf(
        "  %6lld frames, %4zu confirmed (%zu at the window's end; %zu from the room, the rest "
        "from %lld synthetic frames): median %.2f ms, p99 %.2f ms\n",
        static_cast<long long>(a.frames), a.confirmed, a.confirmed_end, a.base_confirmed,
        static_cast<long long>(a.synthetic_frames), a.cpu.median, a.cpu.p99);
  };
  auto printStages = [&](const InstanceArm& a) {
    std::printf("    mean wall ms:");
    for (const auto& [stage, us] : a.stages.named())
      std::printf(" %s %.2f", stage, double(us) / 1e3 / double(std::max(1, in.window_frames)));
    std::printf("\n");
  };
  for (const InstanceArm& a : in.young) {
    printArm(a);
    printStages(a);
  }
  printArm(in.old);
  printStages(in.old);
  if (!in.young.empty())
    std::printf(
        "  instance growth %.2f (%zu vs %zu confirmed at %lld frames); combined growth %.2f "
        "(%lld frames and %zu confirmed vs %lld frames and %zu confirmed)\n",
        in.instanceRatio(), in.young.back().confirmed, in.young.front().confirmed,
        static_cast<long long>(in.young.front().frames), in.combinedRatio(),
        static_cast<long long>(in.old.frames), in.old.confirmed,
        static_cast<long long>(in.young.front().frames), in.young.front().confirmed);
  std::printf(
      "targets: 2cm full >= 60 fps %s, p99 <= %.1f ms %s, >= 50x octomap %s, <= 250 MB %s, "
      "growth <= 1.2: frames %s, instances %s, combined %s\n",
      verdict(full2.fps() >= 60), kTargetFrameMs, verdict(s2.p99 <= kTargetFrameMs),
      r.have_octomap ? verdict(safeRatio(octomapMedian(r), s2.median) >= 50) : "n/a",
      verdict(g.peak_rss_mb <= 250), verdict(g.ratio() <= 1.2), verdict(in.instanceRatio() <= 1.2),
      verdict(in.combinedRatio() <= 1.2));
  std::printf(
      "process peak rss %.1f MB (with the frame caches and phase 4's four maps); bench took %.0f "
      "s\n",
      r.process_peak_rss_mb, r.total_s);
}

int runBench(int argc, char** argv) {
  std::string frames_text, seed_text, threads_text;
  BenchOptions o;
  bool json = false, no_octomap = false;
  std::string presets;
  for (const auto& p : sim::presetNames()) presets += (presets.empty() ? "" : ", ") + p;
  ArgParser args(kProgram,
                 "Measures the full pipeline (decode, integrate, detect) on simulated 256x192 "
                 "frames at 2 and 5 cm, every pixel and n_sample 5000, against OctoMap's "
                 "insertPointCloud, with memory and growth over 10k frames and 1000 instances.");
  args.option("frames", "N", "cached frames of the throughput runs, two passes (default 300)",
              &frames_text);
  args.option("scene", "PRESET", "room preset: " + presets + " (default office)", &o.scene);
  args.option("seed", "S", "simulator seed (default 1)", &seed_text);
  args.option("threads", "1|2", "2 (default) also measures 2 cm full on two threads",
              &threads_text);
  args.flag("quick", "small counts (a smoke test of a few seconds)", &o.quick);
  args.flag("json", "print one JSON object instead of the table", &json);
  args.flag("no-octomap", "skip the OctoMap baseline (about 1.3 s per frame)", &no_octomap);
  if (auto code = args.parse(argc, argv)) return *code;

  long long n = 0;
  if (o.quick) {
    o.frames = 20;
    o.growth_loop_frames = 20;
    o.growth_points = {40, 100, 200};
    o.instance_loop_frames = 10;
    o.octomap_frames = 2;
  }
  if (!frames_text.empty()) {
    if (!parseOptionInteger("--frames", frames_text, &n)) return 2;
    if (n < 2 || n > 100000) {
      std::fprintf(stderr, "%s: --frames must be in 2..100000, got %lld\n", kProgram, n);
      return 2;
    }
    o.frames = static_cast<int>(n);
  }
  if (!seed_text.empty()) {
    if (!parseOptionInteger("--seed", seed_text, &n)) return 2;
    if (n < 0) {
      std::fprintf(stderr, "%s: --seed must be >= 0, got %lld\n", kProgram, n);
      return 2;
    }
    o.seed = static_cast<uint64_t>(n);
  }
  if (!threads_text.empty()) {
    if (!parseOptionInteger("--threads", threads_text, &n)) return 2;
    if (n != 1 && n != 2) {
      std::fprintf(stderr, "%s: --threads must be 1 or 2, got %lld\n", kProgram, n);
      return 2;
    }
    o.threads = static_cast<int>(n);
  }
  const auto& names = sim::presetNames();
  if (std::find(names.begin(), names.end(), o.scene) == names.end()) {
    std::fprintf(stderr, "%s: --scene must be one of %s, got '%s'\n", kProgram, presets.c_str(),
                 o.scene.c_str());
    return 2;
  }
  o.octomap = !no_octomap;

  try {
    const int64_t start = bench::wallMicros();
    Report r;
    r.options = o;
    if (!json)
      std::fprintf(stderr, "%s: growth and memory (%lld frames)...\n", kProgram,
                   static_cast<long long>(o.growth_points.back()));
    r.growth = runGrowth(o);
    if (!json) std::fprintf(stderr, "%s: growth, lockstep old/young pipelines...\n", kProgram);
    runGrowthLockstep(o, &r.growth);

    {  // the frame cache and the baseline's clouds are freed before phase 4
      if (!json)
        std::fprintf(stderr, "%s: throughput (%d frames x 4 configurations)...\n", kProgram,
                     o.frames);
      const std::vector<RawFrame> frames =
          bench::simulateFrames(bench::benchSimOptions(o.scene, o.seed, std::max(1, o.frames / 2)));
      std::vector<std::pair<octomap::Pointcloud, octomap::point3d>> clouds;
      const std::vector<size_t> cloud_frames =
          o.octomap ? spreadIndices(frames.size(), o.octomap_frames) : std::vector<size_t>{};
      r.runs.push_back(runConfig("2cm_full", frames, mappingFor(0.02, 0), cloud_frames, &clouds));
      r.runs.push_back(runConfig("5cm_full", frames, mappingFor(0.05, 0), {}, nullptr));
      r.runs.push_back(runConfig("2cm_sampled", frames, mappingFor(0.02, 5000), {}, nullptr));
      r.runs.push_back(runConfig("5cm_sampled", frames, mappingFor(0.05, 5000), {}, nullptr));
      if (o.threads == 2) {
        r.two_threads = runTwoThreads(frames, mappingFor(0.02, 0));
        r.have_two_threads = true;
      }
      if (o.octomap) {
        if (!json)
          std::fprintf(stderr, "%s: OctoMap baseline (%zu frames)...\n", kProgram, clouds.size());
        r.octomap = runOctomap(clouds, 0.02);
        for (size_t k : cloud_frames)
          r.pipeline_ms_octomap_frames.push_back(r.runs.front().cpu_ms.at(k));
        r.have_octomap = true;
      }
    }
    if (!json)
      std::fprintf(stderr, "%s: instances, and instances with frames, lockstep...\n", kProgram);
    r.instances = runInstanceLockstep(o);
    r.process_peak_rss_mb = bench::peakResidentMb();
    r.total_s = double(bench::wallMicros() - start) / 1e6;
    if (json)
      writeJson(r);
    else
      printTable(r);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
    return 1;
  }
}

}  // namespace
}  // namespace changemon::cli

CHANGEMON_COMMAND("bench",
                  "measure the pipeline's per-frame time, memory and growth against OctoMap",
                  changemon::cli::runBench);
