#pragma once
// The ground truth as association oracle (LabelledMap::setAssociationOracle), for diagnosis:
// `changemon map --association-oracle` scores the map the association would give if it always
// knew which object a segment shows, with the same masks, voxel votes and confirmation.
//
// A segment shows the object of its category, in the scene in the frame's pass and at its place
// in that pass (a moved object is two objects, metricObjects), whose box grown by half a voxel
// holds more of the segment's voxel centres than any other's; ties go to the object listed
// first. A segment with no centre in such a box names no object (-1: it starts an instance of
// its own, as a spurious detection does).

#include <vector>

#include "mapping/integration/labelled_map.h"
#include "mapping/simulation/instance_metrics.h"

namespace changemon {

// Keys are indices into `objects`, which the oracle keeps a copy of.
AssociationOracle groundTruthAssociationOracle(std::vector<MetricObject> objects, double voxel);

}  // namespace changemon
