#include "mapping/core/sensor_noise_check.h"

namespace changemon {

double sigmaRatioToConfigured(const DepthNoiseFit& measured, double configured_base,
                              double configured_quadratic) {
  const double configured =
      depthNoiseSigma(configured_base, configured_quadratic, kSensorNoiseCompareDepthM);
  return configured > 0 ? measured.sigmaAt(kSensorNoiseCompareDepthM) / configured : 0;
}

SensorNoiseCheck::SensorNoiseCheck(double configured_base, double configured_quadratic,
                                   DepthNoiseEstimateParams params)
    : configured_base_(configured_base),
      configured_quadratic_(configured_quadratic),
      params_(params) {}

void SensorNoiseCheck::observe(const DecodedFrame& frame) {
  auto it = rigs_.find(frame.rig_id);
  if (it == rigs_.end() || it->second.session != frame.session_id)
    it = rigs_
             .insert_or_assign(frame.rig_id,
                               RigSession{frame.session_id, DepthNoiseEstimator(params_)})
             .first;
  RigSession& rs = it->second;
  if (rs.done || ++rs.frames % kSampleEvery != 0) return;  // the 4th, 8th ... frame
  rs.estimator.addFrame(frame);
  if (++rs.sampled % kSamplesPerTry != 0) return;
  const DepthNoiseFit fit = rs.estimator.fit();
  if (!fit.ok) {
    rs.done = rs.sampled >= int64_t(kSamplesPerTry) * kTries;
    return;
  }
  SensorNoiseReport r;
  r.rig_id = frame.rig_id;
  r.session_id = rs.session;
  r.frames_sampled = rs.sampled;
  r.tiles = rs.estimator.tilesUsed();
  r.measured = fit;
  r.configured_base = configured_base_;
  r.configured_quadratic = configured_quadratic_;
  r.ratio_at_2m = sigmaRatioToConfigured(fit, configured_base_, configured_quadratic_);
  r.mismatch =
      r.ratio_at_2m <= 0 || r.ratio_at_2m > kMismatchRatio || r.ratio_at_2m < 1.0 / kMismatchRatio;
  ready_.push_back(r);
  rs.done = true;
}

std::optional<SensorNoiseReport> SensorNoiseCheck::takeReport() {
  if (ready_.empty()) return std::nullopt;
  SensorNoiseReport r = std::move(ready_.front());
  ready_.pop_front();
  return r;
}

}  // namespace changemon
