#pragma once
// The map as a StateStore snapshot: the labelled octree (section "tree", OctoMap's .ot bytes)
// and the instance registry (section "registry", InstanceRegistry::writeTo) plus StateMeta.
// The daemon's snapshots, `changemon map --state` and `changemon export` all go through these
// two functions, so the section names and encodings live in one place. Other sections (e.g.
// "view_history") are carried through untouched in `extra_sections`.

#include <map>
#include <memory>
#include <string>

#include "mapping/instances/instance_registry.h"
#include "mapping/io/state_store.h"
#include "mapping/octree/labelled_octree.h"

namespace changemon {

inline constexpr const char* kTreeSection = "tree";
inline constexpr const char* kRegistrySection = "registry";

struct MapState {
  std::unique_ptr<LabelledOcTree> tree;
  std::unique_ptr<InstanceRegistry> registry;
  StateMeta meta;
  std::map<std::string, std::string> extra_sections;
};

// Serializes the tree and registry into a snapshot (extra sections copied alongside).
StateSnapshot mapStateSnapshot(const LabelledOcTree& tree, const InstanceRegistry& registry,
                               const StateMeta& meta,
                               const std::map<std::string, std::string>& extra_sections = {});

// Rebuilds tree and registry; throws std::runtime_error naming the missing or broken section.
MapState restoreMapState(const StateSnapshot& snapshot);

}  // namespace changemon
