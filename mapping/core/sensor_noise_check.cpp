#include "mapping/core/sensor_noise_check.h"

namespace changemon {

SensorNoiseCheck::SensorNoiseCheck(double configured_base, double configured_quadratic,
                                   DepthNoiseEstimateParams params)
    : configured_base_(configured_base),
      configured_quadratic_(configured_quadratic),
      params_(params),
      estimator_(params) {}

void SensorNoiseCheck::observe(const DecodedFrame& frame) {
  if (frame.rig_id != rig_ || frame.session_id != session_) {
    rig_ = frame.rig_id;
    session_ = frame.session_id;
    estimator_ = DepthNoiseEstimator(params_);
    frames_ = sampled_ = 0;
    done_ = false;
  }
  if (done_ || ++frames_ % kSampleEvery != 0) return;  // the 4th, 8th ... frame
  estimator_.addFrame(frame);
  if (++sampled_ % kSamplesPerTry != 0) return;
  const DepthNoiseFit fit = estimator_.fit();
  if (!fit.ok) {
    done_ = sampled_ >= int64_t(kSamplesPerTry) * kTries;
    return;
  }
  SensorNoiseReport r;
  r.rig_id = rig_;
  r.session_id = session_;
  r.frames_sampled = sampled_;
  r.tiles = estimator_.tilesUsed();
  r.measured = fit;
  r.configured_base = configured_base_;
  r.configured_quadratic = configured_quadratic_;
  const double configured = configured_base_ + 4 * configured_quadratic_;
  r.ratio_at_2m = configured > 0 ? (fit.base_m + 4 * fit.quadratic) / configured : 0;
  r.mismatch =
      configured <= 0 || r.ratio_at_2m > kMismatchRatio || r.ratio_at_2m < 1.0 / kMismatchRatio;
  ready_ = r;
  done_ = true;
}

std::optional<SensorNoiseReport> SensorNoiseCheck::takeReport() {
  std::optional<SensorNoiseReport> r = std::move(ready_);
  ready_.reset();
  return r;
}

}  // namespace changemon
