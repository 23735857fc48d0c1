#pragma once
// Measurement helpers of `changemon bench` (cmd_bench.cpp): clocks, resident memory, machine
// info, per-frame sample statistics, the simulated frame stream and the synthetic frames that
// put many confirmed instances into a map. Only measuring code lives here; every frame goes
// through the library's own pipeline.

#include <cstdint>
#include <string>
#include <vector>

#include "mapping/core/frame.h"
#include "mapping/simulation/simulator.h"

namespace changemon::bench {

// CPU time of the calling thread: on a shared machine wall time also counts other processes.
int64_t threadCpuMicros();
// Monotonic wall clock, for measurements only (never in logic).
int64_t wallMicros();

// Resident set size now (VmRSS) and its peak so far (VmHWM), in MB (1e6 bytes); 0 if unknown.
double residentMb();
double peakResidentMb();

std::string cpuModel();  // "model name" of /proc/cpuinfo, "unknown" if absent
int cpuCount();          // online processors

struct SampleStats {
  size_t count = 0;
  double median = 0, p99 = 0, mean = 0, max = 0;
};
SampleStats summarize(const std::vector<double>& values);

// The simulator's options for the benchmark: 256x192 depth, default noise (clutter and sensor
// noise on), `frames_per_session` frames in each of two passes of the preset's room.
sim::SimOptions benchSimOptions(const std::string& preset, uint64_t seed, int frames_per_session);

// Renders the frames of one simulator run into memory, in order.
std::vector<RawFrame> simulateFrames(const sim::SimOptions& options);

// Re-stamps a frame as number `index` (0-based) of one continuous 60 Hz stream, so that frames
// of a looped or concatenated run keep time moving forward for the decoder's per-rig clock.
void restamp(int64_t index, RawFrame* frame);

// Frames that add confirmed instances far outside every simulated room: a camera 1 m in front
// of a flat wall at x = 100 + 3 * block (blocks never see each other or the room) whose image
// is a grid of kInstancesPerBlock cells, the first `books` of them separate "book" segments
// (the rest unlabelled wall, so a partial block tops a map up to an exact count). The same
// frame shown kFramesPerBlock times makes every segment a confirmed instance at n_sample 0
// (enough frames and sample-equivalent points, see instance_registry.h).
constexpr int kInstancesPerBlock = 48;
constexpr int kFramesPerBlock = 14;
RawFrame instanceBlockFrame(int block, const CameraIntrinsics& camera,
                            int books = kInstancesPerBlock);

}  // namespace changemon::bench
