#include "mapping/io/map_state.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "mapping/io/string_sink.h"

namespace changemon {
namespace {
constexpr const char* kViewHistory = "view_history";
constexpr const char* kAlignment = "alignment";
// How many frames the map has integrated: the registry's frame indices (frames seen, idle
// tentative instances) count on from it after a restart. Text: "frames_integrated N".
constexpr const char* kProgress = "map_progress";
}  // namespace

StateSnapshot mapStateSnapshot(const LabelledOcTree& tree, const InstanceRegistry& registry,
                               const StateMeta& meta,
                               std::map<std::string, std::string> extra_sections) {
  StateSnapshot snap;
  snap.meta = meta;
  snap.sections = std::move(extra_sections);
  StringSink t;
  if (!tree.write(t)) throw std::runtime_error("octree serialization failed");
  snap.sections[kTreeSection] = t.take();
  StringSink r;
  registry.writeTo(r);
  if (!r) throw std::runtime_error("instance registry serialization failed");
  snap.sections[kRegistrySection] = r.take();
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

StateSnapshot labelledMapSnapshot(const LabelledMap& map, StateMeta meta) {
  meta.next_instance_id = map.registry().unionFind().nextId();
  std::map<std::string, std::string> sections;
  StringSink v;
  map.viewHistory().writeTo(v);
  if (!v) throw std::runtime_error("view history serialization failed");
  sections[kViewHistory] = v.take();
  StringSink a;
  map.aligner().writeTo(a);
  if (!a) throw std::runtime_error("alignment serialization failed");
  sections[kAlignment] = a.take();
  sections[kProgress] = "frames_integrated " + std::to_string(map.framesIntegrated()) + "\n";
  return mapStateSnapshot(map.tree(), map.registry(), meta, std::move(sections));
}

std::unique_ptr<LabelledMap> restoreLabelledMap(const MappingConfig& config,
                                                const StateSnapshot& snapshot) {
  MapState state = restoreMapState(snapshot);
  if (std::abs(state.tree->getResolution() - config.resolution) > 1e-9) {
    throw std::runtime_error(
        "saved map has resolution " + std::to_string(state.tree->getResolution()) +
        " m, the configuration asks for " + std::to_string(config.resolution) + " m");
  }
  const ViewHistoryParams params = LabelledMap::viewHistoryParams(config);
  ViewHistory views(params);
  auto it = state.extra_sections.find(kViewHistory);
  if (it != state.extra_sections.end()) {
    try {
      std::istringstream v(it->second, std::ios::binary);
      views = ViewHistory::readFrom(v, params);
    } catch (const std::exception& e) {
      throw std::runtime_error(std::string("section 'view_history': ") + e.what());
    }
  }
  SessionAligner::State alignment;
  auto al = state.extra_sections.find(kAlignment);
  if (al != state.extra_sections.end()) {
    try {
      std::istringstream a(al->second, std::ios::binary);
      alignment = SessionAligner::readState(a);
    } catch (const std::exception& e) {
      throw std::runtime_error(std::string("section 'alignment': ") + e.what());
    }
  }
  // The constructor applies the configuration's registry parameters.
  auto map = std::make_unique<LabelledMap>(config, std::move(state.tree),
                                           std::move(*state.registry), std::move(views));
  map->aligner().restore(std::move(alignment));
  // Without the section (older snapshots): the newest frame index an instance was seen at.
  int64_t frames = 0;
  for (const auto& [id, record] : map->registry().records())
    frames = std::max(frames, record.last_frame_index);
  if (auto pr = state.extra_sections.find(kProgress); pr != state.extra_sections.end()) {
    std::istringstream is(pr->second);
    std::string key;
    long long n = -1;
    if (!(is >> key >> n) || key != "frames_integrated" || n < frames)
      throw std::runtime_error(std::string("section '") + kProgress +
                               "': expected 'frames_integrated N' with N at least the registry's "
                               "newest frame index " +
                               std::to_string(frames) + ", got '" + pr->second + "'");
    frames = n;
  }
  map->restoreFramesIntegrated(frames);
  return map;
}

}  // namespace changemon
