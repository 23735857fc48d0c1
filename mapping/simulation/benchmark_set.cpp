#include "mapping/simulation/benchmark_set.h"

namespace changemon::sim {

std::vector<BenchmarkEntry> benchmarkSet(int frames_per_session) {
  struct Spec {
    const char* preset;
    const char* noise;
    uint64_t seed;
  };
  // Fixed seeds: changing any of these changes every number reported on the benchmark.
  static const Spec kSpecs[] = {
      {"office", "default", 1001},    {"office", "clean", 1002},
      {"office", "heavy", 1003},      {"lab", "default", 2001},
      {"lab", "heavy", 2002},         {"living_room", "default", 3001},
      {"living_room", "clean", 3002}, {"dense_shelf", "default", 4001},
      {"dense_shelf", "heavy", 4002}, {"random", "default", 5001},
      {"random", "heavy", 5002},
  };
  std::vector<BenchmarkEntry> set;
  for (const Spec& s : kSpecs) {
    BenchmarkEntry e;
    e.name = std::string(s.preset) + "-" + s.noise;
    e.noise_level = s.noise;
    e.options.preset = s.preset;
    e.options.seed = s.seed;
    e.options.scene_name = e.name;
    e.options.frames_per_session = frames_per_session > 0 ? frames_per_session : 150;
    e.options.sessions = 2;
    e.options.setNoiseLevel(s.noise);
    set.push_back(e);
  }
  return set;
}

BenchmarkCounts countGroundTruth(const GroundTruth& gt) {
  BenchmarkCounts c;
  for (const auto& o : gt.objects) {
    if (!o.monitored) continue;
    ++c.objects;
    if (o.change == "removed") ++c.removed;
    if (o.change == "added") ++c.added;
    if (o.change == "moved") ++c.moved;
    if ((o.change == "removed" || o.change == "moved") && gt.sessions.size() > 1) {
      const std::string& last = gt.sessions.back().session_id;
      auto it = o.visible_fraction.find(last);
      if (it != o.visible_fraction.end() && it->second < 0.1) ++c.unobserved_removed;
    }
  }
  for (const auto& s : gt.sessions) c.frames += s.frame_count;
  return c;
}

}  // namespace changemon::sim
