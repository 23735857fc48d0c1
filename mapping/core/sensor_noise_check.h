#pragma once
// A running check of the depth sensor against the configured noise model: while a rig's session
// runs, every kSampleEvery-th frame of it goes to that rig's DepthNoiseEstimator
// (depth_noise_estimate.h), and once enough of them are in, the session gets one report of the
// measured model beside the configured one (detection.depth_noise_base, depth_noise_quadratic).
// Rigs are followed apart, so frames of several rigs interleaved on one bus each get theirs. A
// sensor twice as noisy as configured makes the detector read its surfaces' spread as seen through;
// the daemon logs the report so that an operator sees that before trusting its REMOVED events. It
// decides nothing.

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>

#include "mapping/core/depth_noise_estimate.h"
#include "mapping/core/frame.h"

namespace changemon {

// Where a measured model is compared with the configured one: the detector works mostly at 1-3 m.
constexpr double kSensorNoiseCompareDepthM = 2.0;
// The measured sigma at that depth over the configured one (0 when the configured one is 0).
double sigmaRatioToConfigured(const DepthNoiseFit& measured, double configured_base,
                              double configured_quadratic);

struct SensorNoiseReport {
  std::string rig_id, session_id;
  int64_t frames_sampled = 0;
  int64_t tiles = 0;
  DepthNoiseFit measured;
  double configured_base = 0, configured_quadratic = 0;
  double ratio_at_2m = 0;  // measured sigma at 2 m over the configured one
  bool mismatch = false;   // the ratio is beyond kMismatchRatio either way
};

class SensorNoiseCheck {
 public:
  static constexpr int kSampleEvery = 4;     // frames of a session per sampled frame
  static constexpr int kSamplesPerTry = 20;  // sampled frames before each attempt to fit
  static constexpr int kTries = 3;           // attempts per session (too few planar tiles)
  static constexpr double kMismatchRatio = 1.5;

  SensorNoiseCheck(double configured_base, double configured_quadratic,
                   DepthNoiseEstimateParams params = {});

  void observe(const DecodedFrame& frame);
  // The next report ready (each rig session's once), oldest first.
  std::optional<SensorNoiseReport> takeReport();

 private:
  struct RigSession {
    std::string session;
    DepthNoiseEstimator estimator;
    int64_t frames = 0, sampled = 0;
    bool done = false;  // reported, or out of tries, for this session
  };

  double configured_base_, configured_quadratic_;
  DepthNoiseEstimateParams params_;
  std::map<std::string, RigSession> rigs_;  // by rig id (a rig's own session at a time)
  std::deque<SensorNoiseReport> ready_;
};

}  // namespace changemon
