// How far the pass registration leaves each later pass from the simulator's true poses
// (mapping/registration/session_aligner.h). For every later pass of every scene: the error at
// the point 1.5 m along the camera's axis (where the frame puts what it sees), mean and p90 over
// the pass's frames, and the correction's own error at the pass's end. Three settings side by
// side on the same frames: no registration, the correction fixed after the first
// `registration_full_frames`, and the defaults (a solve every `registration_every_frames`).
//
//   registration_bench [bench|val|demo]
// bench: the fixed benchmark set (`changemon sim --benchmark`); val: the validation scenes of
// scripts/quality.sh (seeds 201-210, 2 per preset, 150 frames per pass); demo: office seed 7,
// the scene of scripts/demo.sh. Deterministic: the same figures on every run.

#include <cstdio>
#include <string>
#include <vector>

#include "detection/evaluation/change_metrics.h"
#include "mapping/core/frame_decoder.h"
#include "mapping/integration/labelled_map.h"
#include "mapping/simulation/benchmark_set.h"
#include "mapping/simulation/simulator.h"

namespace {

using namespace changemon;
using eval::median;
using eval::percentile;

struct Setting {
  const char* name;
  MappingConfig config;
};

struct PassError {
  double mean_mm = 0, p90_mm = 0;  // at the point 1.5 m in front of the camera
  double end_mm = 0, end_deg = 0;  // the correction's own error at the pass's end
};

double degrees(const Eigen::Isometry3d& t) {
  return Eigen::AngleAxisd(t.linear()).angle() * 180.0 / M_PI;
}

PassError summarise(const std::vector<double>& errors, const Eigen::Isometry3d& last_residual) {
  PassError e;
  if (errors.empty()) return e;
  for (double x : errors) e.mean_mm += 1000 * x / double(errors.size());
  e.p90_mm = 1000 * percentile(errors, 0.9).value_or(0);
  e.end_mm = 1000 * last_residual.translation().norm();
  e.end_deg = degrees(last_residual);
  return e;
}

// The later passes' errors of one scene under one setting.
std::vector<PassError> measure(const sim::SimOptions& options, const MappingConfig& config) {
  sim::Simulator simulator(options);
  LabelledMap map(config);
  std::vector<PassError> passes;
  std::vector<double> errors;
  Eigen::Isometry3d residual = Eigen::Isometry3d::Identity();
  int session = 0;
  simulator.run([&](const RawFrame& raw, const sim::FrameTruth& truth) {
    if (truth.session != session) {
      if (session > 0) passes.push_back(summarise(errors, residual));
      errors.clear();
      session = truth.session;
    }
    DecodeResult decoded = decodeFrame(raw);
    if (!decoded.ok()) return;
    DecodedFrame& frame = *decoded.frame;
    map.alignToMap(&frame);
    if (session > 0) {
      residual = frame.world_T_camera * truth.world_T_camera.inverse();
      const Eigen::Vector3d seen = truth.world_T_camera * Eigen::Vector3d(0, 0, 1.5);
      errors.push_back((residual * seen - seen).norm());
    }
    map.integrate(frame);
  });
  if (session > 0) passes.push_back(summarise(errors, residual));
  return passes;
}

std::vector<sim::BenchmarkEntry> scenes(const std::string& which) {
  if (which == "bench") return sim::benchmarkSet();
  std::vector<sim::BenchmarkEntry> out;
  const auto add = [&](const std::string& preset, uint64_t seed, int frames) {
    sim::BenchmarkEntry e;
    e.name = preset + "-s" + std::to_string(seed);
    e.noise_level = "default";
    e.options.preset = preset;
    e.options.seed = seed;
    e.options.setNoiseLevel("default");
    if (frames > 0) e.options.frames_per_session = frames;
    out.push_back(e);
  };
  if (which == "demo") {
    add("office", 7, 0);
  } else {
    uint64_t seed = 201;
    for (const char* preset : {"office", "lab", "living_room", "dense_shelf", "random"})
      for (int k = 0; k < 2; ++k) add(preset, seed++, 150);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string which = argc > 1 ? argv[1] : "bench";
  if (which != "bench" && which != "val" && which != "demo") {
    std::fprintf(stderr, "usage: registration_bench [bench|val|demo]\n");
    return 2;
  }
  std::vector<Setting> settings(3);
  settings[0].name = "none";
  settings[0].config.registration_points = 0;
  settings[1].name = "fixed";
  settings[1].config.registration_every_frames = 0;
  settings[2].name = "default";
  std::printf(
      "error at 1.5 m along the camera axis, per later pass: mean / p90 (mm); the "
      "correction's error at the pass's end (mm, deg)\n");
  std::printf("%-22s", "scene");
  for (const Setting& s : settings) std::printf(" | %-27s", s.name);
  std::printf("\n");
  std::vector<std::vector<PassError>> all(settings.size());
  for (const sim::BenchmarkEntry& e : scenes(which)) {
    std::vector<std::vector<PassError>> rows;
    for (const Setting& s : settings) rows.push_back(measure(e.options, s.config));
    for (size_t p = 0; p < rows[0].size(); ++p) {
      std::printf("%-19s t%zu", e.name.c_str(), p + 1);
      for (size_t s = 0; s < settings.size(); ++s) {
        const PassError& x = rows[s][p];
        std::printf(" | %5.1f / %5.1f  %5.1f %5.3f", x.mean_mm, x.p90_mm, x.end_mm, x.end_deg);
        all[s].push_back(x);
      }
      std::printf("\n");
      std::fflush(stdout);
    }
  }
  std::printf("%-22s", "median over passes");
  for (size_t s = 0; s < settings.size(); ++s) {
    std::vector<double> mean, p90, end_mm, end_deg;
    for (const PassError& x : all[s]) {
      mean.push_back(x.mean_mm);
      p90.push_back(x.p90_mm);
      end_mm.push_back(x.end_mm);
      end_deg.push_back(x.end_deg);
    }
    std::printf(" | %5.1f / %5.1f  %5.1f %5.3f", median(mean).value_or(0), median(p90).value_or(0),
                median(end_mm).value_or(0), median(end_deg).value_or(0));
  }
  std::printf("\n");
  return 0;
}
