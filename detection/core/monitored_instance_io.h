#pragma once
// MonitoredInstance in the binary state blobs of the detectors (mapping/io/binary_stream.h), so
// the visibility detector and the k-NN classifier persist an instance the same way.

#include <istream>
#include <ostream>
#include <string>

#include "detection/core/monitored_instance.h"

namespace changemon {

void writeMonitoredInstance(std::ostream& os, const MonitoredInstance& m);
// Throws std::runtime_error naming the field, each prefixed with `what` ("tracked instance").
MonitoredInstance readMonitoredInstance(std::istream& is, const std::string& what);

}  // namespace changemon
