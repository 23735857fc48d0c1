#include "detection/evaluation/monitored_map.h"

#include <algorithm>
#include <stdexcept>

#include "mapping/io/json_reader.h"
#include "mapping/io/json_writer.h"
#include "mapping/simulation/instance_metrics.h"

namespace changemon::eval {

std::string monitoredMapToJson(const MonitoredMap& map) {
  JsonWriter w(/*pretty=*/false);
  w.beginObject();
  w.field("session", map.session);
  w.field("resolution", map.resolution);
  w.key("instances").beginArray();
  for (const MonitoredInstance& m : map.instances) {
    w.beginObject();
    writeInstanceFields(w, m.info);
    w.key("voxel_centers").beginArray();
    for (const Eigen::Vector3d& c : m.voxel_centers)
      w.beginArray().value(c.x()).value(c.y()).value(c.z()).endArray();
    w.endArray();
    w.endObject();
  }
  w.endArray();
  w.endObject();
  return w.str();
}

MonitoredMap readMonitoredMap(const std::string& path) {
  const YAML::Node doc = loadJsonFile(path);
  MonitoredMap map;
  try {
    if (!doc.IsMap()) throw std::runtime_error("expected a JSON object");
    if (!doc["session"] || !doc["resolution"] || !doc["instances"])
      throw std::runtime_error("needs 'session', 'resolution' and 'instances'");
    map.session = doc["session"].as<std::string>();
    map.resolution = doc["resolution"].as<double>();
    if (!(map.resolution > 0)) throw std::runtime_error("'resolution' must be positive");
    if (!doc["instances"].IsSequence()) throw std::runtime_error("'instances' is not a list");
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(path + ": a field has the wrong type (" + e.msg + ")");
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  const YAML::Node list = doc["instances"];
  for (size_t i = 0; i < list.size(); ++i) {
    MonitoredInstance m;
    try {
      m.info = instanceFromJson(list[i]);
      const YAML::Node centers = list[i]["voxel_centers"];
      if (!centers || !centers.IsSequence())
        throw std::runtime_error("'voxel_centers' is missing or not a list");
      m.voxel_centers.reserve(centers.size());
      for (const YAML::Node& c : centers) {
        if (!c.IsSequence() || c.size() != 3)
          throw std::runtime_error("a voxel centre is not a list of 3 numbers");
        m.voxel_centers.emplace_back(c[0].as<double>(), c[1].as<double>(), c[2].as<double>());
      }
    } catch (const YAML::Exception& e) {
      throw std::runtime_error(path + ": instance " + std::to_string(i) +
                               ": a voxel centre is not a number (" + e.msg + ")");
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(path + ": instance " + std::to_string(i) + ": " + e.what());
    }
    map.instances.push_back(std::move(m));
  }
  return map;
}

std::map<int32_t, ObjectHolders> objectHolders(const GroundTruth& gt,
                                               const std::string& reference_session,
                                               const MonitoredMap& map) {
  // Only the reference pass's objects compete for the voxels: an object added later must not
  // take the place of the one removed from it.
  std::vector<MetricObject> objects;
  for (MetricObject& o : metricObjects(gt))
    if (o.presentIn(reference_session)) objects.push_back(std::move(o));
  // The confirmed instances the detector checks, and apart from them the tentative ones.
  std::vector<MetricInstance> confirmed, tentative;
  std::map<int64_t, const InstanceInfo*> tentative_info;
  for (const MonitoredInstance& m : map.instances) {
    if (m.info.state == InstanceState::kRemoved) continue;
    MetricInstance mi;
    mi.id = m.info.id;
    mi.category = m.info.category;
    mi.voxel_centers = m.voxel_centers;
    const bool is_tentative = m.info.state == InstanceState::kTentative;
    if (is_tentative) tentative_info[m.info.id] = &m.info;
    (is_tentative ? tentative : confirmed).push_back(std::move(mi));
  }
  InstanceMetricsParams params;
  params.voxel = map.resolution;
  params.min_observed_points = 0;  // every object, however little the map saw of it
  const InstanceMetrics metrics = computeInstanceMetrics(objects, confirmed, params);
  std::map<int32_t, ObjectHolders> out;
  for (const InstanceMetrics::ObjectCoverage& c :
       computeInstanceMetrics(objects, tentative, params).evaluated) {
    if (c.covering.empty()) continue;
    ObjectHolders& h = out[c.gt_id];
    for (int64_t id : c.covering) {
      const InstanceInfo& info = *tentative_info.at(id);
      h.tentative.push_back({id, info.points_seen, info.frames_seen});
    }
    std::sort(h.tentative.begin(), h.tentative.end(),
              [](const ObjectHolders::Tentative& a, const ObjectHolders::Tentative& b) {
                return a.points_seen != b.points_seen ? a.points_seen > b.points_seen : a.id < b.id;
              });
  }
  for (const InstanceMetrics::ObjectCoverage& c : metrics.evaluated) {
    ObjectHolders& h = out[c.gt_id];
    h.covering = c.covering;
    std::sort(h.covering.begin(), h.covering.end());
    for (const auto& holder : c.holders)
      h.partial.push_back({holder.id, holder.voxels_in, holder.voxels});
    std::sort(h.partial.begin(), h.partial.end(),
              [](const ObjectHolders::Partial& a, const ObjectHolders::Partial& b) {
                return a.voxels_in != b.voxels_in ? a.voxels_in > b.voxels_in : a.id < b.id;
              });
  }
  return out;
}

}  // namespace changemon::eval
