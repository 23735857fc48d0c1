// `changemon replay SCAN`: publishes a recorded scan (ARKit folder, frames folder or LCM log) as
// rgbd_frame_t messages to an LCM URL, or writes them to an LCM log that lcm-logplayer replays.
// Every frame that cannot be read or that the daemon's decoder would reject is reported with the
// file it came from and skipped; the replay goes on and ends with a summary.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "daemon/cli/command.h"
#include "daemon/lcm/frame_message.h"
#include "daemon/lcm/lcm_log.h"
#include "daemon/lcm/lcm_url.h"
#include "daemon/lcm/scan_source.h"
#include "daemon/util/arg_parser.h"
#include "mapping/core/frame_decoder.h"

namespace changemon::cli {
namespace {

constexpr const char* kProgram = "changemon replay";
using Clock = std::chrono::steady_clock;

volatile std::sig_atomic_t g_interrupted = 0;
void onSignal(int) { g_interrupted = 1; }

// How fast to publish. Wall-clock time is used for pacing only; frame contents and utimes come
// from the scan.
struct Rate {
  enum Kind { kRealtime, kMax, kMultiple, kFps } kind = kRealtime;
  double value = 1;  // the multiple, or frames per second
};

std::optional<Rate> parseRate(const std::string& text) {
  Rate r;
  if (text == "realtime") return r;
  if (text == "max") return Rate{Rate::kMax, 0};
  auto number = [](const std::string& s, double* out) {
    char* end = nullptr;
    *out = std::strtod(s.c_str(), &end);
    return !s.empty() && *end == '\0' && std::isfinite(*out) && *out > 0;
  };
  if (text.size() > 3 && text.compare(text.size() - 3, 3, "fps") == 0 &&
      number(text.substr(0, text.size() - 3), &r.value)) {
    r.kind = Rate::kFps;
    return r;
  }
  if (text.size() > 1 && text.back() == 'x' && number(text.substr(0, text.size() - 1), &r.value)) {
    r.kind = Rate::kMultiple;
    return r;
  }
  return std::nullopt;
}

// Where frames go: an LCM URL or a log file.
class FrameSink {
 public:
  virtual ~FrameSink() = default;
  virtual void publish(const std::string& channel, const rgbd_frame_t& msg) = 0;
};

class LcmSink : public FrameSink {
 public:
  explicit LcmSink(const std::string& url) : lcm_(openLcm(url)) {}
  void publish(const std::string& channel, const rgbd_frame_t& msg) override {
    if (lcm_->publish(channel, &msg) != 0)
      throw std::runtime_error("LCM publish on " + channel + " failed");
  }

 private:
  std::unique_ptr<lcm::LCM> lcm_;
};

class LogSink : public FrameSink {
 public:
  explicit LogSink(const std::string& path) : log_(path) {}
  // The log time is the frame's capture time, so lcm-logplayer replays at the capture rate.
  void publish(const std::string& channel, const rgbd_frame_t& msg) override {
    log_.write(msg.utime, channel, msg);
  }

 private:
  LcmLogWriter log_;
};

// A progress bar on stderr, redrawn at most 10 times a second; error lines are printed above it.
class Progress {
 public:
  Progress(bool enabled, size_t total) : enabled_(enabled), total_(total) {}
  void update(size_t done, size_t skipped, bool force = false) {
    if (!enabled_) return;
    const auto now = Clock::now();
    if (!force && now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    constexpr int kWidth = 30;
    const int filled = total_ ? static_cast<int>(kWidth * done / total_) : kWidth;
    std::fprintf(stderr, "\r[%s%s] %zu/%zu frames, %zu skipped\033[K",
                 std::string(filled, '#').c_str(), std::string(kWidth - filled, '.').c_str(), done,
                 total_, skipped);
    drawn_ = true;
  }
  void line(const std::string& text) {
    if (drawn_) std::fputs("\r\033[K", stderr);
    std::fprintf(stderr, "%s\n", text.c_str());
    drawn_ = false;
  }
  void finish() {
    if (drawn_) std::fputs("\n", stderr);
    drawn_ = false;
  }

 private:
  bool enabled_;
  size_t total_;
  Clock::time_point last_{};
  bool drawn_ = false;
};

struct Skip {
  std::string source;  // the frame's file
  std::string reason;  // "unreadable" or the decoder's reject reason
  std::string detail;
};

// Sleeps until `deadline` in short steps so that Ctrl-C stays responsive.
void sleepUntil(Clock::time_point deadline) {
  while (!g_interrupted && Clock::now() < deadline)
    std::this_thread::sleep_until(std::min(deadline, Clock::now() + std::chrono::milliseconds(50)));
}

int runReplay(int argc, char** argv) {
  std::string scan, format = "auto", url, out, channel = "CHANGEMON_FRAMES", rate_text, fps_text,
                    scale_text, session, rig, start_text;
  bool quiet = false, no_validate = false;
  ArgParser args(kProgram,
                 "Publishes a recorded scan as rgbd_frame_t messages to LCM, or writes them to an "
                 "LCM log.\nExit status: 0 every frame published, 1 some frames skipped (each "
                 "named on stderr), 2 usage error or no frames.");
  args.positional("SCAN", "scan folder (arkit, frames) or LCM log (lcmlog)", &scan);
  args.option("format", "arkit|frames|lcmlog", "format of SCAN (default: detected)", &format);
  args.option("lcm-url", "URL",
              std::string("publish to this LCM URL (default ") + kDefaultLcmUrl + ")", &url);
  args.option("out", "FILE.lcmlog", "write an LCM log instead of publishing", &out);
  args.option("channel", "NAME", "channel (default CHANGEMON_FRAMES)", &channel);
  args.option("rate", "RATE",
              "realtime (frame timestamps), max, <N>x (N times real time) or <F>fps (default: "
              "realtime when publishing, max with --out)",
              &rate_text);
  args.option("fps", "N", "frame rate of scans without timestamps (default 30)", &fps_text);
  args.option("depth-scale", "S", "frames format: depth png value per metre (default 1000)",
              &scale_text);
  args.option("session", "ID", "session_id (default: the scan's folder or file name)", &session);
  args.option("rig", "ID", "rig_id (default 'replay'; an LCM log keeps its own unless given)",
              &rig);
  args.option("start-utime", "US", "utime of frame 0 for scans without timestamps (default 0)",
              &start_text);
  args.flag("quiet", "no progress bar and no summary (errors are still printed)", &quiet);
  args.flag("no-validate", "publish frames the daemon's decoder would reject, too", &no_validate);
  if (auto code = args.parse(argc, argv)) return *code;

  auto usage = [](const std::string& message) {
    std::fprintf(stderr, "%s: %s\n", kProgram, message.c_str());
    return 2;
  };
  if (!url.empty() && !out.empty()) return usage("give --lcm-url or --out, not both");
  if (rate_text.empty()) rate_text = out.empty() ? "realtime" : "max";
  const std::optional<Rate> rate = parseRate(rate_text);
  if (!rate)
    return usage("--rate: '" + rate_text +
                 "' is not realtime, max, <N>x or <F>fps (e.g. 2x, 15fps)");
  if (channel.empty()) return usage("--channel must not be empty");

  ScanOptions options;
  if (!fps_text.empty() &&
      (!parseOptionNumber("fps", fps_text, &options.fps) || !(options.fps > 0)))
    return usage("--fps must be a positive number");
  if (!scale_text.empty() && (!parseOptionNumber("depth-scale", scale_text, &options.depth_scale) ||
                              !(options.depth_scale > 0)))
    return usage("--depth-scale must be a positive number");
  if (!start_text.empty()) {
    long long v = 0;
    if (!parseOptionInteger("start-utime", start_text, &v)) return 2;
    options.start_utime = v;
  }
  if (!rig.empty()) options.rig_id = rig;
  options.session_id = session;
  options.replace_recorded_ids = !rig.empty() || !session.empty();
  options.lcm_channel = "";  // an lcmlog source: every rgbd_frame_t, whatever its channel

  std::unique_ptr<ScanReader> reader;
  try {
    reader = openScan(scan, format, options);
  } catch (const std::exception& e) {
    return usage(e.what());
  }
  if (reader->size() == 0)
    return usage("no frames found in " + scan + " (format " + reader->formatName() + ")");

  std::unique_ptr<FrameSink> sink;
  const std::string destination = out.empty() ? (url.empty() ? kDefaultLcmUrl : url) : out;
  try {
    if (out.empty())
      sink = std::make_unique<LcmSink>(destination);
    else
      sink = std::make_unique<LogSink>(out);
  } catch (const std::exception& e) {
    return usage(e.what());
  }

  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  Progress progress(!quiet && isatty(STDERR_FILENO), reader->size());
  std::vector<Skip> skips;
  std::map<std::string, int64_t> skip_counts;
  int64_t published = 0, bytes = 0;
  std::optional<int64_t> first_utime, last_utime;
  const Clock::time_point wall_start = Clock::now();
  std::optional<Clock::time_point> pace_origin;
  int64_t pace_utime0 = 0, paced_frames = 0;

  for (size_t i = 0; i < reader->size() && !g_interrupted; ++i) {
    progress.update(i, skips.size());
    RawFrame frame;
    auto skip = [&](const std::string& reason, const std::string& detail) {
      skips.push_back({reader->frameSource(i), reason, detail});
      ++skip_counts[reason];
      progress.line("error: " + detail + " (frame skipped)");
    };
    try {
      frame = reader->read(i);
    } catch (const ScanError& e) {
      skip("unreadable", e.what());
      continue;
    }
    if (!no_validate) {
      const DecodeResult decoded = decodeFrame(frame);
      if (!decoded.ok()) {
        skip(rejectReasonName(decoded.reason), reader->frameSource(i) + ": " +
                                                   rejectReasonName(decoded.reason) + ": " +
                                                   decoded.detail);
        continue;
      }
    }

    // Pacing: the first published frame sets the origin; later frames wait for their time.
    if (!pace_origin) {
      pace_origin = Clock::now();
      pace_utime0 = frame.utime;
    } else if (rate->kind != Rate::kMax) {
      double offset_s = 0;
      if (rate->kind == Rate::kFps)
        offset_s = paced_frames / rate->value;
      else
        offset_s = (frame.utime - pace_utime0) * 1e-6 /
                   (rate->kind == Rate::kMultiple ? rate->value : 1.0);
      if (offset_s > 0)
        sleepUntil(*pace_origin + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(offset_s)));
      if (g_interrupted) break;
    }
    ++paced_frames;

    const rgbd_frame_t msg = toFrameMessage(frame);
    try {
      sink->publish(channel, msg);
    } catch (const std::exception& e) {
      progress.finish();
      std::fprintf(stderr, "%s: %s: %s\n", kProgram, destination.c_str(), e.what());
      return 2;
    }
    ++published;
    bytes += msg.getEncodedSize();
    if (!first_utime) first_utime = frame.utime;
    last_utime = frame.utime;
  }
  progress.update(reader->size(), skips.size(), true);
  progress.finish();

  const double wall_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  if (!quiet) {
    std::printf("%s: %s (%s, %zu frames) -> %s, channel %s\n", kProgram, scan.c_str(),
                reader->formatName().c_str(), reader->size(), destination.c_str(), channel.c_str());
    std::printf("published  %lld frames, %lld bytes, in %.2f s (%.1f frames/s)\n",
                static_cast<long long>(published), static_cast<long long>(bytes), wall_s,
                wall_s > 0 ? published / wall_s : 0.0);
    if (first_utime)
      std::printf("scan time  %.3f s (utime %lld .. %lld)\n", (*last_utime - *first_utime) * 1e-6,
                  static_cast<long long>(*first_utime), static_cast<long long>(*last_utime));
    std::printf("skipped    %zu frames\n", skips.size());
    for (const auto& [reason, count] : skip_counts)
      std::printf("  %-24s %lld\n", reason.c_str(), static_cast<long long>(count));
    constexpr size_t kListed = 20;
    for (size_t k = 0; k < skips.size() && k < kListed; ++k)
      std::printf("  skipped %s\n", skips[k].detail.find(skips[k].source) == 0
                                        ? skips[k].detail.c_str()
                                        : (skips[k].source + ": " + skips[k].detail).c_str());
    if (skips.size() > kListed) std::printf("  ... and %zu more\n", skips.size() - kListed);
    if (g_interrupted) std::printf("interrupted before the end of the scan\n");
  }
  if (g_interrupted) return 130;
  return skips.empty() ? 0 : 1;
}

}  // namespace

CHANGEMON_COMMAND("replay", "publish a scan folder or frames log as rgbd_frame_t messages",
                  runReplay);

}  // namespace changemon::cli
