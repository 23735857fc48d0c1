#include "detection/io/event_json.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

#include "mapping/io/json_fields.h"
#include "mapping/io/json_reader.h"
#include "mapping/io/json_writer.h"

namespace changemon {

namespace {

// The shortest decimal that reads back as `f`, as a double (so JsonWriter prints "0.9", not
// the double nearest to 0.9f, "0.89999997615814209").
double shortestDecimal(float f) {
  char buf[32];
  for (int prec = 1; prec <= 9; ++prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, static_cast<double>(f));
    if (std::strtof(buf, nullptr) == f) return std::strtod(buf, nullptr);
  }
  return static_cast<double>(f);
}

void writeVec3(JsonWriter& w, const char* key, const std::array<double, 3>& v) {
  w.key(key).beginArray().value(v[0]).value(v[1]).value(v[2]).endArray();
}

float readFraction(const YAML::Node& n, const std::string& key) {
  double d = json::getDouble(n, "", key);
  if (d < 0 || d > 1) json::fail(key, "expected a value in [0, 1]");
  return static_cast<float>(d);
}

int32_t readCount(const YAML::Node& n, const std::string& key) {
  int32_t v = json::getInt32(n, "", key);
  if (v < 0) json::fail(key, "negative");
  return v;
}

}  // namespace

std::string eventToJsonLine(const ChangeEvent& e) {
  JsonWriter w(/*pretty=*/false);
  w.beginObject();
  w.field("utime", e.utime);
  w.field("event_seq", e.event_seq);
  w.field("rig_id", e.rig_id);
  w.field("session_id", e.session_id);
  w.field("instance_id", e.instance_id);
  w.field("category", e.category);
  w.field("kind", changeKindName(e.kind));
  w.field("confidence", shortestDecimal(e.confidence));
  w.field("observed_fraction", shortestDecimal(e.observed_fraction));
  w.field("contradicted_fraction", shortestDecimal(e.contradicted_fraction));
  w.field("evidence_frames", e.evidence_frames);
  w.field("voxel_count", e.voxel_count);
  writeVec3(w, "bbox_min", e.bbox_min);
  writeVec3(w, "bbox_max", e.bbox_max);
  w.field("last_seen_utime", e.last_seen_utime);
  w.field("first_evidence_utime", e.first_evidence_utime);
  w.endObject();
  return w.str();
}

ChangeEvent eventFromJson(const YAML::Node& n) {
  json::expectObject(n, "");
  ChangeEvent e;
  e.utime = json::getInt64(n, "", "utime");
  e.event_seq = json::getInt64(n, "", "event_seq");
  e.rig_id = json::getString(n, "", "rig_id");
  e.session_id = json::getString(n, "", "session_id");
  e.instance_id = json::getInt64(n, "", "instance_id");
  e.category = json::getString(n, "", "category");
  const std::string kind = json::getString(n, "", "kind");
  std::optional<ChangeKind> k = parseChangeKind(kind);
  if (!k) json::fail("kind", "expected removed, added or returned, got '" + kind + "'");
  e.kind = *k;
  e.confidence = readFraction(n, "confidence");
  e.observed_fraction = readFraction(n, "observed_fraction");
  e.contradicted_fraction = readFraction(n, "contradicted_fraction");
  e.evidence_frames = readCount(n, "evidence_frames");
  e.voxel_count = readCount(n, "voxel_count");
  e.bbox_min = json::getVec3(n, "", "bbox_min");
  e.bbox_max = json::getVec3(n, "", "bbox_max");
  for (int i = 0; i < 3; ++i)
    if (e.bbox_min[i] > e.bbox_max[i]) json::fail("bbox_min", "exceeds bbox_max");
  e.last_seen_utime = json::getInt64(n, "", "last_seen_utime");
  e.first_evidence_utime = json::getInt64(n, "", "first_evidence_utime");
  return e;
}

ChangeEvent eventFromJsonLine(const std::string& line) { return eventFromJson(parseJson(line)); }

std::vector<ChangeEvent> readEventsJsonl(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::vector<ChangeEvent> events;
  std::string line;
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    try {
      events.push_back(eventFromJsonLine(line));
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(path + ":" + std::to_string(line_no) + ": " + e.what());
    }
  }
  if (in.bad()) throw std::runtime_error(path + ": read failed");
  return events;
}

}  // namespace changemon
