// `changemon sim`: writes simulated scene pairs (passes t0, t1, ... of a room with changes
// between them) with their ground truth, or the fixed benchmark set. See
// mapping/simulation/simulator.h for the model.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "daemon/cli/command.h"
#include "daemon/lcm/frame_message.h"
#include "daemon/lcm/lcm_log.h"
#include "daemon/util/arg_parser.h"
#include "mapping/io/arkit_scan_writer.h"
#include "mapping/io/frames_scan_writer.h"
#include "mapping/io/json_writer.h"
#include "mapping/simulation/benchmark_set.h"
#include "mapping/simulation/ground_truth.h"
#include "mapping/simulation/scene_presets.h"
#include "mapping/simulation/simulator.h"

namespace changemon::cli {
namespace {

constexpr const char* kProgram = "changemon sim";
constexpr const char* kFramesChannel = "CHANGEMON_FRAMES";
namespace fs = std::filesystem;

// Where the frames of one scene pair go.
class FrameOutput {
 public:
  virtual ~FrameOutput() = default;
  virtual void write(int session, int frame, const RawFrame& raw) = 0;
};

class LcmLogOutput : public FrameOutput {
 public:
  explicit LcmLogOutput(const std::string& path) : writer_(path) {}
  void write(int, int, const RawFrame& raw) override {
    writer_.write(raw.utime, kFramesChannel, toFrameMessage(raw));
  }

 private:
  LcmLogWriter writer_;
};

class ArkitOutput : public FrameOutput {
 public:
  explicit ArkitOutput(std::string dir) : dir_(std::move(dir)) {}
  void write(int session, int frame, const RawFrame& raw) override {
    while (static_cast<int>(writers_.size()) <= session)
      writers_.push_back(std::make_unique<ArkitScanWriter>(
          dir_ + "/" + sim::sessionName(static_cast<int>(writers_.size()))));
    writers_[session]->write(frame, raw);
  }

 private:
  std::string dir_;
  std::vector<std::unique_ptr<ArkitScanWriter>> writers_;
};

class FramesOutput : public FrameOutput {
 public:
  explicit FramesOutput(std::string dir) : dir_(std::move(dir)) {}
  void write(int session, int frame, const RawFrame& raw) override {
    while (static_cast<int>(writers_.size()) <= session)
      writers_.push_back(std::make_unique<FramesScanWriter>(
          dir_ + "/" + sim::sessionName(static_cast<int>(writers_.size()))));
    writers_[session]->write(frame, raw);
  }

 private:
  std::string dir_;
  std::vector<std::unique_ptr<FramesScanWriter>> writers_;
};

// Removes what an earlier run wrote into dir (only the names this command writes), so a
// shorter run leaves no stale frames behind.
void clearOutput(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create directory: " + ec.message());
  for (int s = 0; s < 10; ++s) fs::remove_all(fs::path(dir) / sim::sessionName(s), ec);
  fs::remove(fs::path(dir) / "scan.lcmlog", ec);
  fs::remove(fs::path(dir) / "ground_truth.json", ec);
}

std::unique_ptr<FrameOutput> openOutput(const std::string& format, const std::string& dir) {
  clearOutput(dir);
  if (format == "lcmlog") return std::make_unique<LcmLogOutput>(dir + "/scan.lcmlog");
  if (format == "arkit") return std::make_unique<ArkitOutput>(dir);
  return std::make_unique<FramesOutput>(dir);
}

GroundTruth generate(const sim::SimOptions& options, const std::string& format,
                     const std::string& dir) {
  sim::Simulator simulator(options);
  std::unique_ptr<FrameOutput> out = openOutput(format, dir);
  GroundTruth gt = simulator.run([&](const RawFrame& raw, const sim::FrameTruth& truth) {
    out->write(truth.session, truth.frame, raw);
  });
  out.reset();  // flush and close before the ground truth says the scene is complete
  saveGroundTruth(gt, dir + "/ground_truth.json");
  return gt;
}

void printRow(const std::string& name, const sim::BenchmarkCounts& c) {
  std::printf("%-22s %8d %8d %6d %6d %7lld\n", name.c_str(), c.objects, c.removed, c.added, c.moved,
              static_cast<long long>(c.frames));
}

int runBenchmark(const std::string& dir, const std::string& format, int frames_override) {
  const auto start = std::chrono::steady_clock::now();  // only for the printed duration
  std::printf("%-22s %8s %8s %6s %6s %7s\n", "scene", "objects", "removed", "added", "moved",
              "frames");
  sim::BenchmarkCounts total;
  JsonWriter j(true);
  j.beginObject();
  j.field("format", format);
  j.key("scenes").beginArray();
  for (const sim::BenchmarkEntry& e : sim::benchmarkSet(frames_override)) {
    const GroundTruth gt = generate(e.options, format, dir + "/" + e.name);
    const sim::BenchmarkCounts c = sim::countGroundTruth(gt);
    printRow(e.name, c);
    std::fflush(stdout);
    total.objects += c.objects;
    total.removed += c.removed;
    total.added += c.added;
    total.moved += c.moved;
    total.unobserved_removed += c.unobserved_removed;
    total.frames += c.frames;
    j.beginObject();
    j.field("scene", e.name);
    j.field("preset", e.options.preset);
    j.field("noise", e.noise_level);
    j.field("seed", static_cast<uint64_t>(e.options.seed));
    j.field("objects", c.objects);
    j.field("removed", c.removed);
    j.field("added", c.added);
    j.field("moved", c.moved);
    j.field("removed_unobserved", c.unobserved_removed);
    j.field("frames", c.frames);
    j.endObject();
  }
  j.endArray();
  j.key("total").beginObject();
  j.field("objects", total.objects);
  j.field("removed", total.removed);
  j.field("added", total.added);
  j.field("moved", total.moved);
  j.field("removed_unobserved", total.unobserved_removed);
  j.field("frames", total.frames);
  j.endObject();
  j.endObject();
  {
    FILE* f = std::fopen((dir + "/benchmark.json").c_str(), "w");
    if (!f) throw std::runtime_error(dir + "/benchmark.json: cannot write");
    std::fputs((j.str() + "\n").c_str(), f);
    std::fclose(f);
  }
  std::printf("%s\n", std::string(62, '-').c_str());
  printRow("total", total);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("removed objects t1 never observed (visible < 0.1): %d; generated in %.1f s\n",
              total.unobserved_removed, seconds);
  if (total.objects < sim::kBenchmarkMinObjects || total.removed < sim::kBenchmarkMinRemoved ||
      total.added < sim::kBenchmarkMinAdded) {
    std::fprintf(
        stderr, "%s: the set is below its guaranteed totals (%d objects, %d removed, %d added)\n",
        kProgram, sim::kBenchmarkMinObjects, sim::kBenchmarkMinRemoved, sim::kBenchmarkMinAdded);
    return 1;
  }
  return 0;
}

int runSim(int argc, char** argv) {
  std::string preset = "office", seed_text, out, format = "lcmlog", frames_text, sessions_text,
              fps_text, noise = "default", reg_m_text, reg_deg_text, benchmark;
  bool clean = false;
  std::string presets;
  for (const auto& p : sim::presetNames()) presets += (presets.empty() ? "" : ", ") + p;
  ArgParser args(kProgram,
                 "Writes a simulated scene pair: DIR/t0, DIR/t1, ... (or DIR/scan.lcmlog with all "
                 "passes) and DIR/ground_truth.json.\nWith --benchmark DIR: the fixed benchmark "
                 "set, one scene pair per DIR/<scene>/, and DIR/benchmark.json with its counts.");
  args.option("preset", "NAME", "room preset: " + presets + " (default office)", &preset);
  args.option("seed", "N", "random seed (required unless --benchmark)", &seed_text);
  args.option("out", "DIR", "output directory", &out);
  args.option("format", "FMT", "arkit, frames or lcmlog (default lcmlog)", &format);
  args.option("frames-per-session", "N", "frames per pass (default 300; benchmark 150)",
              &frames_text);
  args.option("sessions", "N", "passes t0, t1, ... (default 2)", &sessions_text);
  args.option("fps", "HZ", "frame rate, 30 or 60 (default 30)", &fps_text);
  args.option("noise", "LEVEL", "clean, default or heavy (default default)", &noise);
  args.flag("clean", "no sensor or segmenter noise and no registration error (= --noise clean)",
            &clean);
  args.option("registration-error-m", "X",
              "maximum registration error of a later pass, metres "
              "(default 0.015)",
              &reg_m_text);
  args.option("registration-error-deg", "X",
              "maximum registration error of a later pass, "
              "degrees (default 0.5)",
              &reg_deg_text);
  args.option("benchmark", "DIR", "write the fixed benchmark set into DIR", &benchmark);
  if (auto code = args.parse(argc, argv)) return *code;

  if (format != "arkit" && format != "frames" && format != "lcmlog") {
    std::fprintf(stderr, "%s: --format must be arkit, frames or lcmlog, got '%s'\n", kProgram,
                 format.c_str());
    return 2;
  }
  long long frames = 0;
  if (!frames_text.empty() &&
      (!parseOptionInteger("--frames-per-session", frames_text, &frames) || frames < 1)) {
    if (frames < 1) std::fprintf(stderr, "%s: --frames-per-session must be >= 1\n", kProgram);
    return 2;
  }
  try {
    if (!benchmark.empty()) {
      if (!out.empty() || !seed_text.empty()) {
        std::fprintf(stderr,
                     "%s: --benchmark takes its own seeds and directory; drop --seed/--out\n",
                     kProgram);
        return 2;
      }
      return runBenchmark(benchmark, format, static_cast<int>(frames));
    }
    if (seed_text.empty() || out.empty()) {
      std::fprintf(stderr, "%s: --seed and --out are required (or --benchmark DIR)\n%s", kProgram,
                   args.usage().c_str());
      return 2;
    }
    sim::SimOptions options;
    long long seed = 0;
    if (!parseOptionInteger("--seed", seed_text, &seed)) return 2;
    if (seed < 0) {
      std::fprintf(stderr, "%s: --seed must be >= 0\n", kProgram);
      return 2;
    }
    options.preset = preset;
    options.seed = static_cast<uint64_t>(seed);
    options.setNoiseLevel(clean ? "clean" : noise);
    if (frames > 0) options.frames_per_session = static_cast<int>(frames);
    long long n = 0;
    if (!sessions_text.empty()) {
      if (!parseOptionInteger("--sessions", sessions_text, &n)) return 2;
      options.sessions = static_cast<int>(n);
    }
    if (!fps_text.empty()) {
      if (!parseOptionInteger("--fps", fps_text, &n)) return 2;
      options.fps = static_cast<int>(n);
    }
    double x = 0;
    if (!reg_m_text.empty()) {
      if (!parseOptionNumber("--registration-error-m", reg_m_text, &x)) return 2;
      options.changes.registration_error_m = x;
    }
    if (!reg_deg_text.empty()) {
      if (!parseOptionNumber("--registration-error-deg", reg_deg_text, &x)) return 2;
      options.changes.registration_error_deg = x;
    }
    const GroundTruth gt = generate(options, format, out);
    const sim::BenchmarkCounts c = sim::countGroundTruth(gt);
    std::printf("%s: %d monitored objects, %d removed, %d added, %d moved, %lld frames -> %s\n",
                gt.scene.c_str(), c.objects, c.removed, c.added, c.moved,
                static_cast<long long>(c.frames), out.c_str());
    return 0;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
    return 1;
  }
}

}  // namespace

CHANGEMON_COMMAND("sim", "write simulated scene pairs with ground truth, or the benchmark set",
                  runSim);

}  // namespace changemon::cli
