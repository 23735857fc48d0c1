#pragma once
// How well the map's instances match the ground-truth objects (issue 4's targets):
// - an object is "covered" by a confirmed instance of its category when at least
//   max(cover_min_voxels, cover_share * instance voxels) of the instance's voxels are assigned to
//   it. A voxel's candidates are the same-category objects whose box its cube intersects, else
//   the nearest one whose box grown by one voxel contains its centre. A voxel with one
//   candidate is assigned to it. A voxel straddling touching objects (two books side by side:
//   its cube holds surface of either, and which one depends on where the grid falls) is
//   assigned to the instance's own object when that is a candidate, else to the candidate
//   whose box holds its centre deepest. The own object is the one the instance's voxels lie in
//   most: a voxel with one candidate counts 1 for it, a straddling one counts for each
//   candidate by the share of its cube inside that candidate's box (a book under two voxels
//   thick has hardly a voxel that is its alone). A voxel in
//   no box (grown by half a voxel) but within one voxel of the own object's box (purity's
//   tolerance: depth noise in front of a spine recessed behind its neighbour's) is the own
//   object's too, even when a neighbour's box is nearer. So a second object counts as covered
//   only through voxels the instance's own object cannot explain: a clean map of a book row
//   scores no over-merge, two books in one instance do;
// - split_free_fraction: share of the evaluated objects (monitored, >= min_observed_points
//   integrated points inside the box grown by one voxel) covered by exactly one confirmed
//   instance (a missed object counts as not split-free). A point counts for one object only
//   (touching books do not share their spines' points, see ObservedPointCounter). Observed
//   points are counted like n_discard counts them (InstanceRegistry): each frame's point
//   weighs 5000 / pixels used in that frame, so the threshold means the same at any n_sample;
// - over_merge_fraction: share of confirmed instances covering two or more objects;
// - purity of an instance: share of its voxels inside the box, grown by one voxel, of the object
//   it has most voxels in (0 when it covers none); purity_median over confirmed instances.
// A moved object is two objects here: its box before and its box after the move.
// A scan of several sessions is scored per pass (computeSessionInstanceMetrics).

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <unordered_map>
#include <vector>

#include "mapping/io/json_writer.h"
#include "mapping/simulation/ground_truth.h"

namespace changemon {

struct MetricObject {
  int32_t gt_id = 0;
  std::string category;
  Eigen::Vector3d min = Eigen::Vector3d::Zero(), max = Eigen::Vector3d::Zero();
  double observed_points = 0;             // sample-equivalent, see above
  std::vector<std::string> present_in{};  // sessions it is in the scene at this box (empty: all)
  std::map<std::string, double> observed_in{};  // observed points per session (when counted so)
  bool evaluate = true;  // false: competes for voxels, is not scored (computeInstanceMetrics)

  bool presentIn(const std::string& session) const;
};

struct MetricInstance {
  int64_t id = 0;
  std::string category;
  std::vector<Eigen::Vector3d> voxel_centers;
  std::string last_session{};  // the last session that saw it (per-pass scoring)
  bool evaluate = true;        // false: covers objects, is not scored for over-merge or purity
};

struct InstanceMetricsParams {
  double voxel = 0.02;  // m, the map's resolution
  double min_observed_points = 200;
  double cover_share = 0.2;
  int cover_min_voxels = 3;
};

struct InstanceMetrics {
  double split_free_fraction = 0;
  double over_merge_fraction = 0;
  double purity_median = 0;
  int instances_confirmed = 0;
  int objects_evaluated = 0;
  int objects_split = 0;   // covered by two or more confirmed instances
  int objects_missed = 0;  // covered by none
  int instances_over_merged = 0;

  // The detail behind the scores, for `changemon map --explain`.
  struct ObjectCoverage {
    int32_t gt_id = 0;
    std::string category;
    double observed_points = 0;
    std::vector<int64_t> covering;  // confirmed instance ids covering it
    // Instances holding some of its voxels, too few to cover it: where a missed object went.
    struct Holder {
      int64_t id = 0;
      int voxels_in = 0;  // the instance's voxels assigned to this object
      int voxels = 0;     // all its voxels
    };
    std::vector<Holder> holders;
    // Its index in the objects given to computeInstanceMetrics or computeSessionInstanceMetrics
    // (a moved object is two of them with one gt_id), to look it up in another scoring.
    size_t object = 0;
  };
  struct MergedInstance {
    int64_t id = 0;
    std::vector<int32_t> gt_ids;  // objects it covers
    std::vector<int> voxels_in;   // its voxels assigned to each of them
    int voxels = 0;               // all its voxels
  };
  std::vector<ObjectCoverage> evaluated;    // the evaluated objects, in ground-truth order
  std::vector<MergedInstance> over_merged;  // instances covering two or more objects
  std::vector<double> purities;             // of the scored instances, sorted
};

// The monitored objects of a ground truth (moved ones twice: the old box in the sessions before
// the move, the new one from it on), with zero observed points.
std::vector<MetricObject> metricObjects(const GroundTruth& gt);

// Counts integrated points as observed points of the objects they sample: a point inside
// several objects' boxes grown by one voxel counts once, for the nearest box (for the box
// holding it deepest when it is inside several). A coarse grid keeps it linear in the points;
// weight: 5000 / pixels used in the point's frame.
class ObservedPointCounter {
 public:
  ObservedPointCounter(std::vector<MetricObject>* objects, double voxel);
  // `session`: the point's frame's; only objects present in it can own the point (a removed
  // book's neighbour seen where it stood is not the removed book). Empty: every object.
  void add(const Eigen::Vector3f& p, double weight = 1.0, const std::string& session = "");

 private:
  uint64_t cellOf(const Eigen::Vector3d& p) const;
  std::vector<MetricObject>* objects_;
  double grow_;
  double cell_ = 0.25;
  std::unordered_map<uint64_t, std::vector<uint32_t>> grid_;
};

InstanceMetrics computeInstanceMetrics(const std::vector<MetricObject>& objects,
                                       const std::vector<MetricInstance>& confirmed,
                                       const InstanceMetricsParams& params);

// The confirmed instances as the map stood at the end of one session of the scan.
struct SessionSnapshot {
  std::string session;
  std::vector<MetricInstance> confirmed;
};

// Per-pass scoring of a scan of several sessions (snapshots in scan order): each object is
// scored in the map as it stood at the end of the last session that observed it with at least
// min_observed_points (none did alone: the one that observed it most), against the objects of
// that session only; each instance (over-merge, purity) at the end of the last session that
// saw it. Scoring the final map against every session's objects at once would count a
// neighbour's side, seen where a removed book stood (inside its box grown by a voxel), as the
// neighbour's instance covering the removed book. An instance a session saw whose voxels lie
// where objects of earlier sessions were that are gone in it, with fewer than
// cover_min_voxels that only its objects explain, is the gone object's and takes no part there
// (a removed book's instance that one segment of its neighbour joined is no second instance
// on the neighbour). Objects no snapshot's session observed are not evaluated.
InstanceMetrics computeSessionInstanceMetrics(const std::vector<MetricObject>& objects,
                                              const std::vector<SessionSnapshot>& snapshots,
                                              const InstanceMetricsParams& params);

// One JSON object with the keys split_free_fraction, over_merge_fraction, purity_median,
// instances_confirmed, objects_evaluated (plus the counts behind them, `scoring` when given:
// how the scan was scored, "per-pass" or "whole-scan", and `association` when given: what
// associated the segments, "ground_truth_oracle" for a diagnosis run). `extra`, when given,
// writes further fields into the object.
std::string instanceMetricsJson(const InstanceMetrics& m, bool pretty = false,
                                const std::string& scoring = "",
                                const std::string& association = "",
                                const std::function<void(JsonWriter&)>& extra = {});

}  // namespace changemon
