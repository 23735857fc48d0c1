#pragma once
// The map's instances as a later pass began (`changemon compare --monitored-out`), with their
// footprints, so `changemon eval` can tell a missed removal the detector had an instance for
// from one the map never gave it: the second is the mapping's miss (issue 4), the first the
// detector's (issue 5).
//
// monitored.json: {"session": the later pass, "resolution": voxel size (m), "instances": [each
// instance's instance_t fields (instance_info.h) plus "voxel_centers": [[x, y, z], ...]]}, the
// tentative instances too.
//
// An object counts as held by an instance as issue 4's metric covers it
// (mapping/simulation/instance_metrics.h: enough of the instance's voxels assigned to it, among
// the objects of the reference pass), so "the map had an instance for it" means the same here
// as in `changemon map --ground-truth`.

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "mapping/instances/instance_info.h"
#include "mapping/simulation/ground_truth.h"

namespace changemon::eval {

struct MonitoredInstance {
  InstanceInfo info;
  std::vector<Eigen::Vector3d> voxel_centers;
};

struct MonitoredMap {
  std::string session;    // the later pass these instances were monitored in
  double resolution = 0;  // m
  std::vector<MonitoredInstance> instances;
};

std::string monitoredMapToJson(const MonitoredMap& map);
// Throws std::runtime_error naming the file, and the instance and field that are wrong.
MonitoredMap readMonitoredMap(const std::string& path);

// Per object of the reference pass, which of the map's instances held it: the confirmed ones
// (not removed) covering it by issue 4's rule, the confirmed ones with some of its voxels, too
// few, and the tentative ones covering it by the same rule (among the tentative instances): an
// object with only those was found but not confirmed.
struct ObjectHolders {
  std::vector<int64_t> covering;  // ascending id
  struct Partial {
    int64_t id = 0;
    int voxels_in = 0, voxels = 0;  // its voxels assigned to the object, all its voxels
  };
  std::vector<Partial> partial;  // most voxels in the object first
  struct Tentative {
    int64_t id = 0;
    int64_t points_seen = 0;
    int32_t frames_seen = 0;
  };
  std::vector<Tentative> tentative;  // most points first
};
// Keyed by gt_id: the objects present in `reference_session` (a moved object at the box it had
// there).
std::map<int32_t, ObjectHolders> objectHolders(const GroundTruth& gt,
                                               const std::string& reference_session,
                                               const MonitoredMap& map);

}  // namespace changemon::eval
