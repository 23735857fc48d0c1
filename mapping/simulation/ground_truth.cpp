// ground_truth.json: written with JsonWriter, read with yaml-cpp through json_fields.h so every
// error names the field ("objects[3].bbox_min: expected 3 numbers") and, from a file, the file.
#include "mapping/simulation/ground_truth.h"

#include <algorithm>
#include <set>
#include <stdexcept>

#include "mapping/io/atomic_file.h"
#include "mapping/io/json_fields.h"
#include "mapping/io/json_reader.h"
#include "mapping/io/json_writer.h"

namespace changemon {

namespace {

const char* const kChanges[] = {"no_change", "removed", "added", "moved"};

void writeVec3(JsonWriter& w, const std::string& key, const Eigen::Vector3d& v) {
  w.key(key).beginArray().value(v.x()).value(v.y()).value(v.z()).endArray();
}

template <class T>
void writeSessionMap(JsonWriter& w, const std::string& key, const std::map<std::string, T>& m) {
  w.key(key).beginObject();
  for (const auto& [session, v] : m) w.field(session, v);
  w.endObject();
}

Eigen::Vector3d readVec3(const YAML::Node& obj, const std::string& path, const std::string& key) {
  std::array<double, 3> a = json::getVec3(obj, path, key);
  return Eigen::Vector3d(a[0], a[1], a[2]);
}

void checkBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const std::string& path) {
  if ((lo.array() > hi.array()).any()) json::fail(path, "bbox_min exceeds bbox_max");
}

// An object keyed by session id; each key must name a session of the file.
template <class T, class Read>
std::map<std::string, T> readSessionMap(const YAML::Node& obj, const std::string& path,
                                        const std::string& key,
                                        const std::set<std::string>& sessions, Read read) {
  std::map<std::string, T> m;
  if (!json::hasMember(obj, key)) return m;
  const std::string mpath = json::childPath(path, key);
  YAML::Node node = obj[key];
  json::expectObject(node, mpath);
  for (const auto& kv : node) {
    const std::string session = kv.first.Scalar();
    const std::string vpath = json::childPath(mpath, session);
    if (!sessions.count(session)) json::fail(vpath, "unknown session '" + session + "'");
    m[session] = read(kv.second, vpath);
  }
  return m;
}

double readFraction(const YAML::Node& v, const std::string& path) {
  const double f = json::asDouble(v, path);
  if (f < 0 || f > 1) json::fail(path, "expected a fraction in [0, 1]");
  return f;
}

GroundTruthSession readSession(const YAML::Node& n, const std::string& path) {
  json::expectObject(n, path);
  GroundTruthSession s;
  s.session_id = json::getString(n, path, "session_id");
  if (s.session_id.empty()) json::fail(json::childPath(path, "session_id"), "empty");
  s.first_utime = json::getInt64(n, path, "first_utime");
  s.frame_period_us = json::getInt64(n, path, "frame_period_us");
  if (s.frame_period_us < 0) json::fail(json::childPath(path, "frame_period_us"), "negative");
  s.frame_count = json::getInt32(n, path, "frame_count");
  if (s.frame_count < 0) json::fail(json::childPath(path, "frame_count"), "negative");
  return s;
}

GroundTruthObject readObject(const YAML::Node& n, const std::string& path,
                             const std::set<std::string>& sessions) {
  json::expectObject(n, path);
  GroundTruthObject o;
  o.gt_id = json::getInt32(n, path, "gt_id");
  o.category = json::getString(n, path, "category");
  o.monitored = json::getBool(n, path, "monitored");
  o.is_thing = json::getBool(n, path, "is_thing");
  o.bbox_min = readVec3(n, path, "bbox_min");
  o.bbox_max = readVec3(n, path, "bbox_max");
  checkBox(o.bbox_min, o.bbox_max, path);

  const std::string ppath = json::childPath(path, "present_in");
  YAML::Node present = json::member(n, path, "present_in");
  json::expectArray(present, ppath);
  for (size_t i = 0; i < present.size(); ++i) {
    std::string s = json::asString(present[i], json::indexPath(ppath, i));
    if (!sessions.count(s)) json::fail(json::indexPath(ppath, i), "unknown session '" + s + "'");
    o.present_in.push_back(s);
  }

  o.change = json::getString(n, path, "change");
  if (std::find(std::begin(kChanges), std::end(kChanges), o.change) == std::end(kChanges))
    json::fail(json::childPath(path, "change"),
               "expected no_change, removed, added or moved, got '" + o.change + "'");
  const bool has_moved_to = json::hasMember(n, "moved_to");
  if (o.change == "moved" && !has_moved_to)
    json::fail(json::childPath(path, "moved_to"), "missing (change is moved)");
  if (o.change != "moved" && has_moved_to)
    json::fail(json::childPath(path, "moved_to"), "only allowed when change is moved");
  if (has_moved_to) {
    const std::string mpath = json::childPath(path, "moved_to");
    YAML::Node m = n["moved_to"];
    json::expectObject(m, mpath);
    o.moved_to_min = readVec3(m, mpath, "bbox_min");
    o.moved_to_max = readVec3(m, mpath, "bbox_max");
    checkBox(*o.moved_to_min, *o.moved_to_max, mpath);
    o.moved_to_visible_fraction =
        readSessionMap<double>(m, mpath, "visible_fraction", sessions, readFraction);
    o.moved_to_first_observed_utime =
        readSessionMap<int64_t>(m, mpath, "first_observed_utime", sessions, json::asInt64);
    o.moved_to_first_observed_frame =
        readSessionMap<int32_t>(m, mpath, "first_observed_frame", sessions, json::asInt32);
  }
  if (json::hasMember(n, "moved_in")) {
    const std::string mpath = json::childPath(path, "moved_in");
    if (o.change != "moved") json::fail(mpath, "only allowed when change is moved");
    o.moved_in = json::asString(n["moved_in"], mpath);
    if (std::find(o.present_in.begin(), o.present_in.end(), o.moved_in) == o.present_in.end())
      json::fail(mpath, "'" + o.moved_in + "' is not in present_in");
  }

  o.visible_fraction = readSessionMap<double>(n, path, "visible_fraction", sessions, readFraction);
  o.first_observed_utime =
      readSessionMap<int64_t>(n, path, "first_observed_utime", sessions, json::asInt64);
  o.first_observed_frame =
      readSessionMap<int32_t>(n, path, "first_observed_frame", sessions, json::asInt32);
  return o;
}

GroundTruth readGroundTruth(const YAML::Node& root) {
  json::expectObject(root, "");
  GroundTruth gt;
  gt.scene = json::getString(root, "", "scene");
  if (json::hasMember(root, "preset")) gt.preset = json::getString(root, "", "preset");
  if (json::hasMember(root, "seed")) gt.seed = json::asUint64(root["seed"], "seed");

  YAML::Node sessions = json::member(root, "", "sessions");
  json::expectArray(sessions, "sessions");
  if (sessions.size() == 0) json::fail("sessions", "expected at least one session");
  std::set<std::string> ids;
  for (size_t i = 0; i < sessions.size(); ++i) {
    const std::string path = json::indexPath("sessions", i);
    gt.sessions.push_back(readSession(sessions[i], path));
    if (!ids.insert(gt.sessions.back().session_id).second)
      json::fail(json::childPath(path, "session_id"),
                 "duplicate session '" + gt.sessions.back().session_id + "'");
  }

  YAML::Node objects = json::member(root, "", "objects");
  json::expectArray(objects, "objects");
  std::set<int32_t> gt_ids;
  for (size_t i = 0; i < objects.size(); ++i) {
    const std::string path = json::indexPath("objects", i);
    gt.objects.push_back(readObject(objects[i], path, ids));
    if (!gt_ids.insert(gt.objects.back().gt_id).second)
      json::fail(json::childPath(path, "gt_id"),
                 "duplicate gt_id " + std::to_string(gt.objects.back().gt_id));
  }
  return gt;
}

}  // namespace

std::string groundTruthToJson(const GroundTruth& gt) {
  JsonWriter w(/*pretty=*/true);
  w.beginObject();
  w.field("scene", gt.scene).field("preset", gt.preset).field("seed", gt.seed);
  w.key("sessions").beginArray();
  for (const auto& s : gt.sessions) {
    w.beginObject()
        .field("session_id", s.session_id)
        .field("first_utime", s.first_utime)
        .field("frame_period_us", s.frame_period_us)
        .field("frame_count", s.frame_count)
        .endObject();
  }
  w.endArray();
  w.key("objects").beginArray();
  for (const auto& o : gt.objects) {
    w.beginObject();
    w.field("gt_id", o.gt_id).field("category", o.category);
    w.field("monitored", o.monitored).field("is_thing", o.is_thing);
    writeVec3(w, "bbox_min", o.bbox_min);
    writeVec3(w, "bbox_max", o.bbox_max);
    w.key("present_in").array(o.present_in);
    w.field("change", o.change);
    if (o.change == "moved" && o.moved_to_min && o.moved_to_max) {
      w.key("moved_to").beginObject();
      writeVec3(w, "bbox_min", *o.moved_to_min);
      writeVec3(w, "bbox_max", *o.moved_to_max);
      writeSessionMap(w, "visible_fraction", o.moved_to_visible_fraction);
      writeSessionMap(w, "first_observed_utime", o.moved_to_first_observed_utime);
      writeSessionMap(w, "first_observed_frame", o.moved_to_first_observed_frame);
      w.endObject();
      if (!o.moved_in.empty()) w.field("moved_in", o.moved_in);
    }
    writeSessionMap(w, "visible_fraction", o.visible_fraction);
    writeSessionMap(w, "first_observed_utime", o.first_observed_utime);
    writeSessionMap(w, "first_observed_frame", o.first_observed_frame);
    w.endObject();
  }
  w.endArray();
  w.endObject();
  return w.str() + "\n";
}

GroundTruth groundTruthFromJson(const std::string& text) {
  return readGroundTruth(parseJson(text));
}

GroundTruth loadGroundTruth(const std::string& path) {
  YAML::Node root = loadJsonFile(path);  // names the file itself
  try {
    return readGroundTruth(root);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}

void saveGroundTruth(const GroundTruth& gt, const std::string& path) {
  writeFileAtomic(path, groundTruthToJson(gt));  // throws FileError naming the path
}

}  // namespace changemon
