#include "detection/change_pipeline.h"

#include <chrono>
#include <sstream>

#include "mapping/io/map_state.h"
#include "mapping/io/string_sink.h"

namespace changemon {
namespace {

constexpr const char* kRigClocksSection = "rig_clocks";
// The detection loop's state (DetectionLoop::writeStateTo, tagged and versioned). Snapshots
// written before it existed load with an empty detector state.
constexpr const char* kDetectionSection = "detection";
// The k-NN classifier's per-session state (KnnChangeClassifier::writeStateTo), written when it
// runs (`detector: knn`). Without it the classifier restarts empty at the next frame.
constexpr const char* kKnnSection = "knn";

int64_t microsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() -
                                                               start)
      .count();
}

DetectionLoop::Detectors detectorsFor(const DetectionConfig& config) {
  DetectionLoop::Detectors which;
  which.visibility = config.detector == "visibility";
  which.knn = config.detector == "knn";
  return which;
}

std::string encodeRigClocks(const std::map<std::string, int64_t>& clocks) {
  std::ostringstream os;
  for (const auto& [rig, utime] : clocks) os << utime << ' ' << rig << '\n';
  return os.str();
}

std::map<std::string, int64_t> decodeRigClocks(const std::string& text) {
  std::map<std::string, int64_t> clocks;
  std::istringstream is(text);
  std::string line;
  while (std::getline(is, line)) {
    auto space = line.find(' ');
    if (space == std::string::npos)
      throw std::runtime_error("state section rig_clocks: malformed line '" + line + "'");
    clocks[line.substr(space + 1)] = std::stoll(line.substr(0, space));
  }
  return clocks;
}

// The sensor check measures depth as the map uses it, against the detector's model.
SensorNoiseCheck noiseCheckFor(const MappingConfig& mapping, const DetectionConfig& detection) {
  DepthNoiseEstimateParams params;
  params.min_confidence = mapping.min_confidence;
  params.max_range = mapping.max_range;
  return SensorNoiseCheck(detection.depth_noise_base, detection.depth_noise_quadratic, params);
}

}  // namespace

ChangePipeline::ChangePipeline(const MappingConfig& mapping, const DetectionConfig& detection)
    : mapping_config_(mapping),
      detection_config_(detection),
      map_(std::make_unique<LabelledMap>(mapping)),
      loop_(std::make_unique<DetectionLoop>(detection, map_.get(), detectorsFor(detection))),
      noise_check_(noiseCheckFor(mapping, detection)) {}

ChangePipeline::ChangePipeline(const MappingConfig& mapping, const DetectionConfig& detection,
                               const StateSnapshot& saved)
    : mapping_config_(mapping),
      detection_config_(detection),
      noise_check_(noiseCheckFor(mapping, detection)) {
  if (!saved.meta.config_fingerprint.empty() &&
      saved.meta.config_fingerprint != configFingerprint(mapping))
    throw std::runtime_error("state was built with another mapping configuration (" +
                             saved.meta.config_fingerprint + ", now " + configFingerprint(mapping) +
                             ")");
  map_ = restoreLabelledMap(mapping, saved);
  if (auto it = saved.sections.find(kRigClocksSection); it != saved.sections.end())
    decoder_.restoreRigClocks(decodeRigClocks(it->second));
  last_frame_utime_ = saved.meta.last_frame_utime;
  loop_ = std::make_unique<DetectionLoop>(detection, map_.get(), detectorsFor(detection));
  if (auto it = saved.sections.find(kDetectionSection); it != saved.sections.end()) {
    std::istringstream is(it->second);
    try {
      loop_->readStateFrom(is);
    } catch (const std::exception& e) {
      throw std::runtime_error(std::string("state section ") + kDetectionSection + ": " + e.what());
    }
  }
  if (auto it = saved.sections.find(kKnnSection);
      it != saved.sections.end() && loop_->knn() != nullptr) {
    std::istringstream is(it->second);
    try {
      loop_->readKnnStateFrom(is);
    } catch (const std::exception& e) {
      throw std::runtime_error(std::string("state section ") + kKnnSection + ": " + e.what());
    }
  }
}

std::vector<ChangeEvent>& ChangePipeline::chosen(DetectionLoop::Events& events) {
  return detection_config_.detector == "knn" ? events.knn : events.visibility;
}

FrameOutcome ChangePipeline::process(const RawFrame& raw) {
  FrameOutcome out;
  auto start = std::chrono::steady_clock::now();
  DecodeResult decoded = decoder_.decode(raw);
  out.timing.decode_us = microsSince(start);
  if (!decoded.ok()) {
    out.reason = decoded.reason;
    out.detail = std::move(decoded.detail);
    out.timing.total_us = out.timing.decode_us;
    return out;
  }
  DecodedFrame& frame = *decoded.frame;
  const auto align_start = std::chrono::steady_clock::now();
  map_->alignToMap(&frame);  // before anything uses the pose
  out.timing.align_us = microsSince(align_start);
  out.accepted = true;
  out.invalid_depth_pixels = frame.invalid_depth_pixels;
  out.unknown_label_pixels = frame.unknown_label_pixels;
  out.integration = map_->integrate(frame);
  out.timing.integrate = out.integration.timing;
  noise_check_.observe(frame);
  auto detect_start = std::chrono::steady_clock::now();
  DetectionLoop::Events events = loop_->afterIntegrate(frame);
  out.timing.detect_us = microsSince(detect_start);
  out.unsettled = events.unsettled;
  out.events = std::move(chosen(events));
  last_frame_utime_ = frame.utime;
  out.timing.total_us = microsSince(start);
  return out;
}

std::vector<ChangeEvent> ChangePipeline::finish() {
  DetectionLoop::Events events = loop_->finish();
  return std::move(chosen(events));
}

StateSnapshot ChangePipeline::snapshot(StateMeta meta) const {
  meta.last_frame_utime = last_frame_utime_;
  meta.config_fingerprint = configFingerprint(mapping_config_);
  StateSnapshot snap = labelledMapSnapshot(*map_, meta);
  snap.sections[kRigClocksSection] = encodeRigClocks(decoder_.rigClocks());
  StringSink detection;
  loop_->writeStateTo(detection);
  snap.sections[kDetectionSection] = detection.take();
  if (loop_->knn()) {
    StringSink knn;
    loop_->writeKnnStateTo(knn);
    snap.sections[kKnnSection] = knn.take();
  }
  return snap;
}

std::vector<InstanceInfo> ChangePipeline::instances(bool confirmed_only) const {
  return map_->registry().infos(confirmed_only);
}

InstanceCounts ChangePipeline::counts() const {
  InstanceCounts c;
  for (const InstanceInfo& info : map_->registry().infos(false)) {
    if (info.state == InstanceState::kTentative) {
      ++c.tentative;
      continue;
    }
    ++c.confirmed;
    if (info.state == InstanceState::kRemoved) ++c.removed;
  }
  return c;
}

std::string ChangePipeline::configFingerprint(const MappingConfig& m) {
  std::ostringstream os;
  os << "res=" << m.resolution << ";n_sample=" << m.n_sample << ";d_merge=" << m.d_merge
     << ";min_conf=" << m.min_confidence << ";range=" << m.min_range << ".." << m.max_range;
  return os.str();
}

}  // namespace changemon
