#pragma once
// What `changemon export` draws, taken from a loaded map: occupied voxel centres coloured by
// instance (or by the instance's change state), instance boxes, and the instance table.

#include <vector>

#include "mapping/instances/instance_info.h"
#include "mapping/instances/instance_registry.h"
#include "mapping/io/map_export.h"
#include "mapping/octree/labelled_octree.h"

namespace changemon {

enum class ExportColoring {
  kInstance,     // fixed palette by instance id (instanceColor), stuff grey
  kChangeState,  // by the instance's state (changeStateColor), stuff grey
};

struct ExportContent {
  std::vector<ExportPoint> points;      // one per occupied finest-resolution voxel
  std::vector<ExportBox> boxes;         // one per listed instance with a footprint
  std::vector<InstanceInfo> instances;  // ascending id
};

// Pruned occupied leaves expand into their finest voxels. Voxels of stuff classes, of no
// instance, or (unless include_tentative) of tentative instances are grey.
ExportContent collectExportContent(const LabelledOcTree& tree, const InstanceRegistry& registry,
                                   ExportColoring coloring, bool include_tentative);

}  // namespace changemon
