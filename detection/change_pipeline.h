#pragma once
// One frame through the whole method: validate and decode (FrameDecoder), integrate into the
// labelled map (LabelledMap), run the detection loop (DetectionLoop). The daemon, `changemon
// map`-style tools and the benchmark all process frames through this class, so they decide the
// same way and time the same stages.

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "detection/core/change_event.h"
#include "detection/detection_config.h"
#include "detection/detection_loop.h"
#include "mapping/core/frame_decoder.h"
#include "mapping/core/sensor_noise_check.h"
#include "mapping/instances/instance_info.h"
#include "mapping/integration/labelled_map.h"
#include "mapping/io/state_store.h"

namespace changemon {

struct PipelineTiming {
  int64_t decode_us = 0;
  int64_t align_us = 0;         // registration of the frame's pass to the map
  IntegrationTiming integrate;  // integrate.total_us is the whole integration
  int64_t detect_us = 0;
  int64_t total_us = 0;
};

struct FrameOutcome {
  bool accepted = false;
  RejectReason reason = RejectReason::kCount;  // when rejected
  std::string detail;                          // when rejected: what was wrong
  int64_t invalid_depth_pixels = 0;
  int64_t unknown_label_pixels = 0;
  bool unsettled = false;  // its pass's registration had not settled: no detection evidence
  IntegrationResult integration;
  std::vector<ChangeEvent> events;  // of the configured detector, event_seq not yet assigned
  PipelineTiming timing;
};

struct InstanceCounts {
  int32_t tentative = 0;
  int32_t confirmed = 0;  // present, unverified and removed
  int32_t removed = 0;
};

class ChangePipeline {
 public:
  ChangePipeline(const MappingConfig& mapping, const DetectionConfig& detection);
  // Restores map, registry, view history, per-rig clocks and the detectors' evidence state from
  // a snapshot written by snapshot() (one without the "detection" section, from before it was
  // added, restores with empty evidence; one without the "knn" section restores the k-NN
  // classifier empty); throws std::runtime_error naming the missing or broken section.
  ChangePipeline(const MappingConfig& mapping, const DetectionConfig& detection,
                 const StateSnapshot& saved);

  FrameOutcome process(const RawFrame& raw);
  // End of input: detectors that decide per pass (knn) decide each rig's last one.
  std::vector<ChangeEvent> finish();

  // The state to persist; `meta` supplies the caller's fields (last_event_seq ...), the
  // pipeline fills next_instance_id, last_frame_utime and config_fingerprint.
  StateSnapshot snapshot(StateMeta meta) const;

  std::vector<InstanceInfo> instances(bool confirmed_only) const;
  InstanceCounts counts() const;
  const LabelledMap& map() const { return *map_; }
  const FrameDecoder& decoder() const { return decoder_; }
  // The depth sensor's noise measured over the current session against the configured model,
  // once per rig session when enough frames are in (sensor_noise_check.h); for the log.
  std::optional<SensorNoiseReport> takeSensorNoiseReport() { return noise_check_.takeReport(); }
  int64_t lastFrameUtime() const { return last_frame_utime_; }

  // What a snapshot's map must have been built with (resolution and everything that changes
  // how frames become voxels and instances).
  static std::string configFingerprint(const MappingConfig& mapping);

 private:
  std::vector<ChangeEvent>& chosen(DetectionLoop::Events& events);

  MappingConfig mapping_config_;
  DetectionConfig detection_config_;
  FrameDecoder decoder_;
  std::unique_ptr<LabelledMap> map_;
  std::unique_ptr<DetectionLoop> loop_;
  SensorNoiseCheck noise_check_;
  int64_t last_frame_utime_ = 0;
};

}  // namespace changemon
