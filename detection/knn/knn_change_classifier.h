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
// A session is one rig's pass: with two rigs on one bus, each rig's pass freezes its own P_t(i),
// gathers its own P_t'(i) from that rig's frames and is evaluated when that rig's session
// changes (a frame of the other rig ends nothing), as the visibility detector's passes are.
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

  // Does `frame` start a pass of its rig (a rig not seen yet, or a new session of it)? Its
  // P_t(i) are then the samples upserted before processFrame.
  bool startsPass(const DecodedFrame& frame) const;
  // Gathers the frame's points (what the mapping integrated from it) into its rig's pass; a
  // frame of a new session of its rig first closes that rig's previous pass. Returns the events
  // decided.
  std::vector<ChangeEvent> processFrame(const DecodedFrame& frame,
                                        const std::vector<FramePoint>& points);
  // Evaluates every rig's current pass now (end of input), in rig order. Idempotent until the
  // next frame.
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

  // The whole per-pass state (every rig's pass: its session, counters, last frame and 1 cm
  // points; every instance's frozen reference and fresh points per pass, with their classes,
  // reservoir counters and RNG; the decisions, the earlier passes' 1 cm points, the class ids),
  // for the daemon's snapshots: a classifier restored with readStateFrom decides the rest of the
  // passes exactly as the one that wrote it. Binary, tagged and versioned (version 1, one pass
  // for the bus, loads as the pass of its last frame's rig); hash maps are written in key order,
  // so the same state gives the same bytes. readStateFrom replaces the state (the config stays
  // the constructor's) and throws std::runtime_error naming what is wrong; the classifier is
  // then unchanged.
  void writeStateTo(std::ostream& os) const;
  void readStateFrom(std::istream& is);

 private:
  // Points of a pass or of the earlier passes, one per 1 cm cell (for ADDED by swapped roles).
  using CellMap = std::unordered_map<uint64_t, std::pair<Eigen::Vector3f, int32_t>>;
  // One rig's pass (its current session).
  struct Pass {
    std::string session;
    int64_t start_utime = 0;
    int64_t frames = 0;
    bool evaluated_since_frame = false;  // a pass-end evaluation ran since its last frame
    DecodedFrame last_frame;  // header of its latest frame (no pixels): deciding frame of events
    CellMap points;           // its points; the earlier passes' once it ends
  };
  // An instance in one rig's pass that it has a reference in.
  struct PassView {
    std::vector<Eigen::Vector3f> reference;  // P_t(i), frozen when the pass started
    Eigen::AlignedBox3d reference_box;
    std::vector<Eigen::Vector3f> fresh;  // P_t'(i) of the pass
    std::vector<int32_t> fresh_class;
    int64_t fresh_seen = 0;  // for reservoir sampling
  };
  struct Instance {
    MonitoredInstance info;
    std::vector<Eigen::Vector3f> sample;    // current reservoir
    std::map<std::string, PassView> views;  // by rig
    // The rig of the first frame after it was upserted: the pass it appeared in, whose end
    // decides its ADDED by swapped roles.
    std::string origin_rig;
    std::mt19937_64 rng;  // reservoir draws, over all its passes in frame order
    bool removed = false;
    bool added_decided = false;  // the swapped-role check was made (once per instance)
    bool added = false;          // ... and said added
    bool evaluated = false;
    int64_t last_fresh_utime = 0;
    KnnClassification last;
  };

  // The 1 cm cell of a point in the cell maps (the state stores the points only and recomputes
  // their keys).
  static uint64_t cellKey(const Eigen::Vector3f& p);
  int32_t classId(const std::string& category);
  // Instances upserted since the last frame appeared in `rig`'s pass (their origin).
  void claimNewInstances(const std::string& rig);
  void startPass(const DecodedFrame& frame);
  std::vector<ChangeEvent> evaluate(const std::string& rig, bool pass_end);
  ChangeEvent makeEvent(const Instance& inst, ChangeKind kind, const KnnClassification& c,
                        const Pass& pass, size_t reference_size) const;
  void readVersion1(std::istream& is);
  // An instance's first fields, the same in both versions (`what` names it in errors), and its
  // entry once read.
  static Instance readInstanceHead(std::istream& is, std::string* what);
  void addInstance(Instance inst, const std::string& what);

  DetectionConfig config_;
  std::map<int64_t, Instance> instances_;
  std::unordered_map<std::string, int32_t> class_ids_;
  static void putCells(std::ostream& os, const CellMap& cells);
  static CellMap getCells(std::istream& is, const std::string& what, size_t classes);
  CellMap earlier_points_;
  std::map<std::string, Pass> passes_;  // by rig
};

}  // namespace changemon
