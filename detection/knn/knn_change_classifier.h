#pragma once
// The paper's change classifier (§3.4, Figure 4) as a selectable baseline (`detector: knn`),
// implemented as written and not tuned:
//  - P_t(i): the instance's point sample (all of the instance's class), frozen when a session
//    starts; P_t'(i): the fresh points of the session, with their pixels' classes, that fall
//    inside the instance's axis-aligned box (no margin);
//  - removed if m = |P_t'(i)| < n_change; otherwise, with I the k_change nearest neighbours in
//    P_t'(i) (nanoflann, exact) of each point of P_t(i), n_matches = the number of (p1, p2 in
//    I[p1]) with the same class, removed if n_matches / (k_change * |P_t(i)|) < r_change;
//  - evaluated at the end of each session (and every knn_every_frames frames when set).
// An instance that t' never looked at has m = 0 and is called removed: that is the paper's
// behaviour (its false positives), reproduced on purpose.
//
// ADDED comes from the swapped roles, as the paper suggests: for an instance first seen in the
// session, P_1 = its point sample and P_2 = the points earlier sessions saw inside its box
// (kept as one labelled point per 1 cm cell); "removed" in that direction means added. So an
// instance in space no earlier session looked at is called added too, by the same rule.
// RETURNED: a removed instance that a later evaluation finds "no change".

#include <Eigen/Core>
#include <cstdint>
#include <istream>
#include <map>
#include <ostream>
#include <random>
#include <string>
#include <unordered_map>
#include <vector>

#include "detection/core/change_event.h"
#include "detection/core/monitored_instance.h"
#include "detection/detection_config.h"
#include "mapping/core/frame.h"
#include "mapping/integration/labelled_map.h"  // FramePoint: the points the map integrated

namespace changemon {

// Figure 4 on two labelled clouds. Class labels are small integers; -1 matches nothing.
struct KnnClassification {
  bool removed = false;
  int64_t fresh_points = 0;     // m = |P_2|
  bool too_few_points = false;  // removed by the n_change rule
  int64_t matches = 0;          // n_matches
  double ratio = 0;             // n_matches / (k * |P_1|), 0 when too_few_points
};
KnnClassification classifyKnnChange(const std::vector<Eigen::Vector3f>& reference,
                                    const std::vector<int32_t>& reference_class,
                                    const std::vector<Eigen::Vector3f>& fresh,
                                    const std::vector<int32_t>& fresh_class, int n_change,
                                    int k_change, double r_change);

class KnnChangeClassifier {
 public:
  explicit KnnChangeClassifier(const DetectionConfig& config);

  // A confirmed instance and its current point sample (the registry's reservoir).
  void upsertInstance(const MonitoredInstance& instance,
                      const std::vector<Eigen::Vector3f>& sample_points);
  void eraseInstance(int64_t id);

  // Gathers the frame's points (what the mapping integrated from it); a frame of a new session
  // first closes the previous one. Returns the events decided.
  std::vector<ChangeEvent> processFrame(const DecodedFrame& frame,
                                        const std::vector<FramePoint>& points);
  // Evaluates the current session now (end of input). Idempotent until the next frame.
  std::vector<ChangeEvent> endSession();

  struct Decision {
    int64_t id = 0;
    std::string category;
    bool evaluated = false;  // was in the last evaluation
    bool removed = false;
    bool added = false;
    KnnClassification last;
  };
  std::vector<Decision> decisions() const;  // by id
  const std::string& session() const { return session_; }

  // The whole per-session state (every instance's frozen reference, the session's fresh points
  // with their classes and reservoir counters and RNG, the decisions, the earlier sessions'
  // 1 cm points, the class ids, the session counters), for the daemon's snapshots: a classifier
  // restored with readStateFrom decides the rest of the session exactly as the one that wrote
  // it. Binary, tagged and versioned; hash maps are written in key order, so the same state
  // gives the same bytes. readStateFrom replaces the state (the config stays the constructor's)
  // and throws std::runtime_error naming what is wrong; the classifier is then unchanged.
  void writeStateTo(std::ostream& os) const;
  void readStateFrom(std::istream& is);

 private:
  struct Instance {
    MonitoredInstance info;
    std::vector<Eigen::Vector3f> sample;     // current reservoir
    std::vector<Eigen::Vector3f> reference;  // P_t(i), frozen at session start
    Eigen::AlignedBox3d reference_box;
    bool has_reference = false;
    std::vector<Eigen::Vector3f> fresh;  // P_t'(i) of the current session
    std::vector<int32_t> fresh_class;
    int64_t fresh_seen = 0;  // for reservoir sampling
    std::mt19937_64 rng;
    bool removed = false;
    bool added_decided = false;  // the swapped-role check was made (once per instance)
    bool added = false;          // ... and said added
    bool evaluated = false;
    int64_t last_fresh_utime = 0;
    KnnClassification last;
  };

  // The 1 cm cell of a point in earlier_points_ / session_points_ (the state stores the points
  // only and recomputes their keys).
  static uint64_t cellKey(const Eigen::Vector3f& p);
  int32_t classId(const std::string& category);
  void startSession(const DecodedFrame& frame);
  std::vector<ChangeEvent> evaluate(bool session_end);
  ChangeEvent makeEvent(const Instance& inst, ChangeKind kind, const KnnClassification& c) const;

  DetectionConfig config_;
  std::map<int64_t, Instance> instances_;
  std::unordered_map<std::string, int32_t> class_ids_;
  // Points of earlier sessions, one per 1 cm cell (for ADDED by swapped roles).
  using CellMap = std::unordered_map<uint64_t, std::pair<Eigen::Vector3f, int32_t>>;
  static void putCells(std::ostream& os, const CellMap& cells);
  static CellMap getCells(std::istream& is, const std::string& what, size_t classes);
  CellMap earlier_points_;
  CellMap session_points_;
  std::string session_;
  int64_t session_start_utime_ = 0;
  int64_t frames_in_session_ = 0;
  bool evaluated_since_frame_ = false;  // a session-end evaluation ran since the last frame
  DecodedFrame last_frame_;  // header of the latest frame (no pixels): deciding frame of events
};

}  // namespace changemon
