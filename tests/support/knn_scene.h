#pragma once
// Hand-made sessions for the k-NN classifier's tests: frames whose points carry two segments
// (0 = cup, a thing; 1 = table, stuff), and cup instances 10 cm wide at a given x.

#include <string>

#include "detection/core/monitored_instance.h"
#include "mapping/core/frame.h"

namespace changemon::test {

inline DecodedFrame frameOf(const std::string& session, int64_t utime) {
  DecodedFrame f;
  f.session_id = session;
  f.rig_id = "rig";
  f.utime = utime;
  f.seq = utime / 1000;
  Segment cup, table;
  cup.id = 1, cup.category = "cup", cup.is_thing = true;
  table.id = 2, table.category = "table";
  f.segments = {cup, table};
  return f;
}

inline MonitoredInstance cupAt(int64_t id, float x) {
  MonitoredInstance m;
  m.id = id;
  m.category = "cup";
  m.bbox = Eigen::AlignedBox3d(Eigen::Vector3d(x, 0, 0), Eigen::Vector3d(x + 0.1, 0.1, 0.1));
  m.voxels = {{x + 0.05f, 0.05f, 0.05f}};
  m.first_session = "t0";
  return m;
}

}  // namespace changemon::test
