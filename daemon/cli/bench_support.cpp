#include "daemon/cli/bench_support.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>

#include "detection/evaluation/change_metrics.h"
#include "mapping/simulation/sim_categories.h"
#include "mapping/simulation/trajectory.h"

namespace changemon::bench {
namespace {

constexpr int64_t kStreamEpochUtime = 1700000000000000;
constexpr int64_t kStreamPeriodUs = 16667;  // 60 Hz, the iPhone's depth rate

// A "Vm...:   1234 kB" line of /proc/self/status, in MB.
double procStatusMb(const char* field) {
  std::ifstream in("/proc/self/status");
  std::string line;
  const size_t n = std::strlen(field);
  while (std::getline(in, line)) {
    if (line.compare(0, n, field) != 0 || line.size() <= n || line[n] != ':') continue;
    std::istringstream is(line.substr(n + 1));
    double kb = 0;
    is >> kb;
    return kb * 1024.0 / 1e6;
  }
  return 0;
}

template <class T>
void appendLittleEndian(const std::vector<T>& values, std::vector<uint8_t>* out) {
  out->resize(values.size() * sizeof(T));
  if (!values.empty()) std::memcpy(out->data(), values.data(), out->size());
}

}  // namespace

int64_t threadCpuMicros() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return int64_t(t.tv_sec) * 1000000 + t.tv_nsec / 1000;
}

int64_t wallMicros() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

double residentMb() { return procStatusMb("VmRSS"); }
double peakResidentMb() { return procStatusMb("VmHWM"); }

std::string cpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) != 0) continue;
    const size_t colon = line.find(':');
    if (colon == std::string::npos) break;
    size_t start = line.find_first_not_of(" \t", colon + 1);
    return start == std::string::npos ? "unknown" : line.substr(start);
  }
  return "unknown";
}

int cpuCount() { return static_cast<int>(std::max(1L, sysconf(_SC_NPROCESSORS_ONLN))); }

SampleStats summarize(const std::vector<double>& values) {
  SampleStats s;
  s.count = values.size();
  if (values.empty()) return s;
  s.median = eval::percentile(values, 0.5).value_or(0);
  s.p99 = eval::percentile(values, 0.99).value_or(0);
  double sum = 0;
  for (double v : values) sum += v;
  s.mean = sum / double(values.size());
  s.max = *std::max_element(values.begin(), values.end());
  return s;
}

sim::SimOptions benchSimOptions(const std::string& preset, uint64_t seed, int frames_per_session) {
  sim::SimOptions options;
  options.preset = preset;
  options.seed = seed;
  options.frames_per_session = frames_per_session;
  options.sessions = 2;
  options.setNoiseLevel("default");
  return options;
}

std::vector<RawFrame> simulateFrames(const sim::SimOptions& options) {
  std::vector<RawFrame> frames;
  frames.reserve(size_t(options.frames_per_session) * size_t(options.sessions));
  sim::Simulator(options).run(
      [&](const RawFrame& raw, const sim::FrameTruth&) { frames.push_back(raw); });
  return frames;
}

void restamp(int64_t index, RawFrame* frame) {
  frame->utime = kStreamEpochUtime + index * kStreamPeriodUs;
  frame->seq = index + 1;
}

RawFrame instanceBlockFrame(int block, const CameraIntrinsics& camera, int books) {
  books = std::clamp(books, 0, kInstancesPerBlock);
  const sim::CategoryInfo& book = sim::categoryInfo("book");
  RawFrame raw;
  raw.rig_id = "bench-instances";
  raw.session_id = "instances";
  raw.depth_camera = camera;
  const Eigen::Vector3d eye(100.0 + 3.0 * block, 100.0, 1.5);
  const Eigen::Matrix4d pose = sim::lookAt(eye, eye + Eigen::Vector3d::UnitY()).matrix();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) raw.world_T_camera[4 * r + c] = pose(r, c);
  raw.camera_axes = static_cast<int8_t>(CameraAxes::kOpenCv);
  raw.depth_format = static_cast<int8_t>(DepthFormat::kF32Meters);
  const int w = camera.width, h = camera.height;
  // A wall facing the camera 1 m away: every pixel at depth 1 m (confidence absent = high).
  appendLittleEndian(std::vector<float>(size_t(w) * size_t(h), 1.0f), &raw.depth);
  // An 8 x 6 grid of cells, the first `books` a book with a 2-pixel unlabelled gap around it,
  // so no two touch.
  constexpr int kCols = 8, kRows = kInstancesPerBlock / kCols, kGap = 2;
  std::vector<int32_t> labels(size_t(w) * size_t(h), 0);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const int col = u * kCols / w, row = v * kRows / h;
      const int u0 = col * w / kCols, u1 = (col + 1) * w / kCols;
      const int v0 = row * h / kRows, v1 = (row + 1) * h / kRows;
      if (u < u0 + kGap || u >= u1 - kGap || v < v0 + kGap || v >= v1 - kGap) continue;
      const int id = 1 + row * kCols + col;
      if (id <= books) labels[size_t(v) * size_t(w) + size_t(u)] = id;
    }
  raw.label_width = w;
  raw.label_height = h;
  appendLittleEndian(labels, &raw.labels);
  for (int id = 1; id <= books; ++id) {
    Segment s;
    s.id = id;
    s.category_id = book.category_id;
    s.category = book.name;
    s.is_thing = true;
    raw.segments.push_back(s);
  }
  return raw;
}

}  // namespace changemon::bench
