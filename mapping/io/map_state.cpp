#include "mapping/io/map_state.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace changemon {

StateSnapshot mapStateSnapshot(const LabelledOcTree& tree, const InstanceRegistry& registry,
                               const StateMeta& meta,
                               const std::map<std::string, std::string>& extra_sections) {
  StateSnapshot snap;
  snap.meta = meta;
  snap.sections = extra_sections;
  std::ostringstream t(std::ios::binary);
  if (!tree.write(t)) throw std::runtime_error("octree serialization failed");
  snap.sections[kTreeSection] = t.str();
  std::ostringstream r(std::ios::binary);
  registry.writeTo(r);
  if (!r) throw std::runtime_error("instance registry serialization failed");
  snap.sections[kRegistrySection] = r.str();
  return snap;
}

MapState restoreMapState(const StateSnapshot& snapshot) {
  MapState state;
  state.meta = snapshot.meta;
  auto tree_it = snapshot.sections.find(kTreeSection);
  if (tree_it == snapshot.sections.end()) throw std::runtime_error("state has no 'tree' section");
  auto reg_it = snapshot.sections.find(kRegistrySection);
  if (reg_it == snapshot.sections.end()) {
    throw std::runtime_error("state has no 'registry' section");
  }
  try {
    std::istringstream t(tree_it->second, std::ios::binary);
    state.tree = readLabelledOcTree(t);
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("section 'tree': ") + e.what());
  }
  try {
    std::istringstream r(reg_it->second, std::ios::binary);
    state.registry = std::make_unique<InstanceRegistry>(InstanceRegistry::readFrom(r));
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("section 'registry': ") + e.what());
  }
  if (std::abs(state.registry->resolution() - state.tree->getResolution()) > 1e-9) {
    throw std::runtime_error("registry resolution " + std::to_string(state.registry->resolution()) +
                             " m does not match the octree's " +
                             std::to_string(state.tree->getResolution()) + " m");
  }
  for (const auto& [name, bytes] : snapshot.sections)
    if (name != kTreeSection && name != kRegistrySection) state.extra_sections[name] = bytes;
  return state;
}

}  // namespace changemon
