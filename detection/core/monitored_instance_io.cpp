#include "detection/core/monitored_instance_io.h"

#include <stdexcept>

#include "mapping/io/binary_stream.h"

namespace changemon {

void writeMonitoredInstance(std::ostream& os, const MonitoredInstance& m) {
  binio::put(os, m.id);
  binio::putString(os, m.category);
  for (int a = 0; a < 3; ++a) binio::put(os, m.bbox.min()[a]);
  for (int a = 0; a < 3; ++a) binio::put(os, m.bbox.max()[a]);
  binio::put<uint64_t>(os, m.voxels.size());
  for (const auto& v : m.voxels)
    for (int a = 0; a < 3; ++a) binio::put(os, v[a]);
  binio::put(os, m.voxel_size);
  binio::put(os, m.first_seen_utime);
  binio::put(os, m.last_seen_utime);
  binio::putString(os, m.first_session);
}

MonitoredInstance readMonitoredInstance(std::istream& is, const std::string& what) {
  auto field = [&](const char* name) { return what + " " + name; };
  MonitoredInstance m;
  m.id = binio::get<int64_t>(is, field("id").c_str());
  m.category = binio::getString(is, field("category").c_str(), 4096);
  for (int a = 0; a < 3; ++a) m.bbox.min()[a] = binio::get<double>(is, field("box").c_str());
  for (int a = 0; a < 3; ++a) m.bbox.max()[a] = binio::get<double>(is, field("box").c_str());
  const uint64_t n = binio::get<uint64_t>(is, field("voxel count").c_str());
  if (n > (1u << 24)) throw std::runtime_error(what + ": implausible voxel count");
  m.voxels.resize(n);
  const std::string voxel = field("voxel");
  for (auto& v : m.voxels)
    for (int a = 0; a < 3; ++a) v[a] = binio::get<float>(is, voxel.c_str());
  m.voxel_size = binio::get<double>(is, field("voxel size").c_str());
  m.first_seen_utime = binio::get<int64_t>(is, field("first seen").c_str());
  m.last_seen_utime = binio::get<int64_t>(is, field("last seen").c_str());
  m.first_session = binio::getString(is, field("first session").c_str(), 4096);
  return m;
}

}  // namespace changemon
