#pragma once
// Positions linked when they lie within a distance of each other, transitively: the pieces of an
// instance's evidence (the part of it a pass saw gone, the stray positions an event's box leaves
// out). Pairs are compared, so it is for the few hundred positions of a footprint subsample, not
// for a map.

#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace changemon {

// The components in the order of their first position, each listing its positions' indices in
// ascending order (deterministic for the same input).
std::vector<std::vector<size_t>> linkedComponents(const std::vector<Eigen::Vector3f>& positions,
                                                  double link_distance);

}  // namespace changemon
