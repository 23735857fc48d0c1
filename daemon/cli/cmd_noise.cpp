// `changemon noise SCAN`: measures the depth sensor's noise model from a scan's own frames
// (mapping/core/depth_noise_estimate.h) and prints it per depth bin, with the detection settings
// that match it (detection.depth_noise_base, detection.depth_noise_quadratic).
#include <cstdio>
#include <string>

#include "daemon/cli/command.h"
#include "daemon/config/config_options.h"
#include "daemon/lcm/scan_source.h"
#include "daemon/util/arg_parser.h"
#include "mapping/core/depth_noise_estimate.h"
#include "mapping/core/frame_decoder.h"
#include "mapping/core/sensor_noise_check.h"
#include "mapping/io/json_writer.h"

namespace changemon::cli {
namespace {

constexpr const char* kProgram = "changemon noise";

int runNoise(int argc, char** argv) {
  std::string scan_path, format = "auto", fps_text;
  bool json = false;
  ArgParser args(
      kProgram,
      "Measures the depth noise sigma(d) = base + quadratic * d^2 of a scan's sensor from "
      "the planar patches its frames see, and prints the matching detection settings.\n"
      "Exit status: 0 fitted, 1 too few planar patches at two depths, 2 usage or file "
      "error.");
  args.positional("SCAN", "scan folder (arkit, frames) or LCM log file (lcmlog)", &scan_path);
  args.option("format", "arkit|frames|lcmlog|auto", "scan format (default auto)", &format);
  args.option("fps", "F", "frame rate of formats without timestamps (default 30)", &fps_text);
  args.flag("json", "print the result as one JSON object", &json);
  ConfigOptions config_options;  // the model it is compared with, and the map's depth limits
  config_options.addTo(args);
  if (auto code = args.parse(argc, argv)) return *code;

  AppConfig config;
  try {
    config = config_options.load();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
    return 2;
  }
  DepthNoiseEstimateParams params;
  params.min_confidence = config.mapping.min_confidence;
  params.max_range = config.mapping.max_range;
  DepthNoiseEstimator estimator(params);
  const double configured_base = config.detection.depth_noise_base;
  const double configured_quadratic = config.detection.depth_noise_quadratic;
  int64_t frames = 0, rejected = 0;
  try {
    ScanOptions options;
    if (!fps_text.empty() && !parseOptionNumber("fps", fps_text, &options.fps)) return 2;
    auto scan = openScan(scan_path, format, options);
    FrameDecoder decoder;
    for (size_t k = 0; k < scan->size(); ++k) {
      RawFrame raw;
      try {
        raw = scan->read(k);
      } catch (const ScanError& e) {
        std::fprintf(stderr, "%s: skipped frame %zu: %s\n", kProgram, k, e.what());
        ++rejected;
        continue;
      }
      DecodeResult decoded = decoder.decode(raw);
      if (!decoded.ok()) {
        std::fprintf(stderr, "%s: rejected %s: %s: %s\n", kProgram, scan->frameSource(k).c_str(),
                     rejectReasonName(decoded.reason), decoded.detail.c_str());
        ++rejected;
        continue;
      }
      estimator.addFrame(*decoded.frame);
      ++frames;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
    return 2;
  }
  const DepthNoiseFit fit = estimator.fit();
  if (json) {
    JsonWriter j(true);
    j.beginObject();
    j.field("frames", frames);
    j.field("frames_rejected", rejected);
    j.field("tiles_used", estimator.tilesUsed());
    j.field("tiles_rejected", estimator.tilesRejected());
    j.key("bins").beginArray();
    for (const DepthNoiseBin& b : estimator.bins()) {
      if (b.tiles == 0) continue;
      j.beginObject();
      j.field("depth_m", b.depth_m);
      j.field("tiles", b.tiles);
      j.field("sigma_m", b.sigma_m);
      j.endObject();
    }
    j.endArray();
    j.key("fit").beginObject();
    j.field("ok", fit.ok);
    j.field("depth_noise_base", fit.base_m);
    j.field("depth_noise_quadratic", fit.quadratic);
    j.field("bins_used", int64_t(fit.bins_used));
    j.endObject();
    j.key("configured").beginObject();
    j.field("depth_noise_base", configured_base);
    j.field("depth_noise_quadratic", configured_quadratic);
    j.endObject();
    j.endObject();
    std::printf("%s\n", j.str().c_str());
  } else {
    std::printf("%lld frames (%lld rejected), %lld planar tiles (%lld on edges left out)\n",
                static_cast<long long>(frames), static_cast<long long>(rejected),
                static_cast<long long>(estimator.tilesUsed()),
                static_cast<long long>(estimator.tilesRejected()));
    std::printf("%8s %8s %10s %10s\n", "depth m", "tiles", "sigma mm", "fit mm");
    for (const DepthNoiseBin& b : estimator.bins()) {
      if (b.tiles == 0) continue;
      std::printf("%8.2f %8lld %10.2f", b.depth_m, static_cast<long long>(b.tiles),
                  1000 * b.sigma_m);
      if (fit.ok) std::printf(" %10.2f", 1000 * fit.sigmaAt(b.depth_m));
      std::printf("\n");
    }
    std::printf("configured: sigma(d) = %.2f mm + %.2f mm/m^2 * d^2 (detection.depth_noise_*)\n",
                1000 * configured_base, 1000 * configured_quadratic);
    if (fit.ok) {
      std::printf(
          "measured:   sigma(d) = %.2f mm + %.2f mm/m^2 * d^2 over %d bins (%.2f times the "
          "configured sigma at 2 m); for changemond.yaml:\n"
          "detection:\n  depth_noise_base: %.5f\n  depth_noise_quadratic: %.5f\n",
          1000 * fit.base_m, 1000 * fit.quadratic, fit.bins_used,
          sigmaRatioToConfigured(fit, configured_base, configured_quadratic), fit.base_m,
          fit.quadratic);
    } else {
      std::printf("too few planar tiles at two depths to fit sigma(d)\n");
    }
  }
  return fit.ok ? 0 : 1;
}

}  // namespace

CHANGEMON_COMMAND("noise", "measure the depth sensor's noise model from a scan's planar patches",
                  runNoise);

}  // namespace changemon::cli
