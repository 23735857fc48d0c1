#pragma once
// The detection loop over a LabelledMap: after each integrated frame, brings the detectors'
// view of the confirmed instances up to date (new, grown, merged away) and runs them on the
// frame. Used by `changemon compare` and the daemon, so both decide the same way.
//
// The visibility detector (the default) and the paper's k-NN classifier can run side by side on
// the same map; the instance states in the registry follow the `detector` of the config.

#include <cstdint>
#include <istream>
#include <memory>
#include <ostream>
#include <string>
#include <unordered_map>
#include <vector>

#include "detection/core/change_event.h"
#include "detection/core/view_history_prior_views.h"
#include "detection/detection_config.h"
#include "detection/knn/knn_change_classifier.h"
#include "detection/visibility_detector.h"
#include "mapping/integration/labelled_map.h"

namespace changemon {

// A confirmed registry instance in the detectors' plain form (footprint voxel centres, box).
MonitoredInstance monitoredInstanceOf(const InstanceRegistry& registry, uint32_t id);

class DetectionLoop {
 public:
  struct Detectors {
    bool visibility = true;
    bool knn = false;
  };
  // `map` must outlive the loop.
  DetectionLoop(const DetectionConfig& config, LabelledMap* map, Detectors which);

  // A part of an instance split off into an instance of its own (VisibilityDetector::goneParts),
  // whose REMOVED is among the visibility events.
  struct Split {
    int64_t from = 0, part = 0;
    int64_t utime = 0;
  };
  struct Events {
    std::vector<ChangeEvent> visibility;
    std::vector<ChangeEvent> knn;
    std::vector<Split> splits;
    // The frame's pass was still being registered (SessionAligner::settled): the visibility
    // detector took no evidence from it.
    bool unsettled = false;
    // The frame saw from nearly where the rig's last frame with evidence did
    // (VisibilityDetector::repeatsView): the visibility detector took no evidence from it.
    bool repeated_view = false;
  };
  // Call right after map->integrate(frame) for the same frame.
  Events afterIntegrate(const DecodedFrame& frame);
  // End of input: the k-NN classifier decides each rig's pass it was in.
  Events finish();

  const VisibilityDetector* visibility() const { return visibility_.get(); }
  const KnnChangeClassifier* knn() const { return knn_.get(); }
  // Frames the visibility detector skipped because their pass's registration had not settled.
  int64_t unsettledFrames() const { return unsettled_frames_; }
  // Frames it skipped because they repeated their rig's last view with evidence.
  int64_t repeatedViewFrames() const { return repeated_view_frames_; }

  // The loop's own bookkeeping (which instances were synced at what size) and the visibility
  // detector's decision state, for snapshots taken between frames: a loop restored on the
  // restored map decides the following frames as the uninterrupted one would. The k-NN
  // classifier's state is separate (below; ChangePipeline keeps it in its own section); without
  // it the classifier restarts from the current instances.
  // readStateFrom throws std::runtime_error naming what is wrong.
  void writeStateTo(std::ostream& os) const;
  void readStateFrom(std::istream& is);
  // The k-NN classifier's per-pass state (KnnChangeClassifier::writeStateTo); only when the
  // loop runs it. After readKnnStateFrom the loop continues the restored passes instead of
  // refreshing every instance's sample at the next frame.
  void writeKnnStateTo(std::ostream& os) const;
  void readKnnStateFrom(std::istream& is);

 private:
  void sync(uint32_t id);
  // An instance the map confirmed while this loop was not watching it (a restored map, or a
  // pass end): monitored from now on, with the map's frames standing for the detector's own
  // support (VisibilityDetector::creditMapSupport).
  void monitorOnTheMapsWord(uint32_t id);
  // At the first frame (utime `now`) of a rig's new pass: the tentative instances last seen in
  // `ended` (the pass it ends), or in that frame after an earlier one, that were seen in
  // watch_tentative_min_frames frames with watch_tentative_min_points points are watched for
  // REMOVED (VisibilityDetector::watchTentative). One walk over the records per pass end.
  void watchTentativeOf(const std::string& ended, int64_t now);
  void dropMerged();
  void applyStates(const std::vector<ChangeEvent>& events);
  // Splits the visibility detector's gone parts off their instances in the map; their REMOVED
  // events are stamped with `frame`'s time, rig and session.
  void splitGoneParts(const std::vector<GonePart>& parts, const DecodedFrame& frame, Events* out);

  DetectionConfig config_;
  LabelledMap* map_;
  ViewHistoryPriorViews prior_views_;
  std::unique_ptr<VisibilityDetector> visibility_;
  std::unique_ptr<KnnChangeClassifier> knn_;
  std::unordered_map<uint32_t, size_t> synced_voxels_;  // id -> footprint size at last sync
  // InstanceRegistry::recordsErased() when dropMerged last looked for ids gone from the map.
  static constexpr uint64_t kNeverChecked = ~uint64_t{0};
  uint64_t records_erased_seen_ = kNeverChecked;
  int64_t unsettled_frames_ = 0;
  int64_t repeated_view_frames_ = 0;
};

}  // namespace changemon
