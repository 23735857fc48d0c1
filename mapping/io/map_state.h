#pragma once
// The map as a StateStore snapshot: the labelled octree (section "tree", OctoMap's .ot bytes),
// the instance registry (section "registry", InstanceRegistry::writeTo), the view history
// (section "view_history", ViewHistory::writeTo; optional), the per-session pose corrections
// (section "alignment", SessionAligner::writeTo; optional) plus StateMeta.
// The daemon's snapshots, `changemon map --state` and `changemon export` all go through these
// two functions, so the section names and encodings live in one place. Other sections (e.g.
// "view_history" for the tree-and-registry form) are carried through in `extra_sections`.

#include <map>
#include <memory>
#include <string>

#include "mapping/core/mapping_config.h"
#include "mapping/instances/instance_registry.h"
#include "mapping/integration/labelled_map.h"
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

// Serializes the tree and registry into a snapshot, with the extra sections alongside (moved
// in: a caller with sections to spare passes them with std::move).
StateSnapshot mapStateSnapshot(const LabelledOcTree& tree, const InstanceRegistry& registry,
                               const StateMeta& meta,
                               std::map<std::string, std::string> extra_sections = {});

// Rebuilds tree and registry; throws std::runtime_error naming the missing or broken section.
MapState restoreMapState(const StateSnapshot& snapshot);

// The whole LabelledMap (tree, registry, view history). meta.next_instance_id is set from the
// registry (ids are never reused); the other meta fields are the caller's.
StateSnapshot labelledMapSnapshot(const LabelledMap& map, StateMeta meta);

// Rebuilds a LabelledMap for `config` (whose resolution must match the saved map's; a state
// without a view history starts an empty one). Throws std::runtime_error naming the section.
std::unique_ptr<LabelledMap> restoreLabelledMap(const MappingConfig& config,
                                                const StateSnapshot& snapshot);

}  // namespace changemon
