#pragma once
// Room presets of the simulator. Each is a generator: the seed varies sizes, furniture layout
// and the clutter on it, the preset fixes the kind of room.
//   office       desks along the walls with monitors, laptops, keyboards, phones, cups, books;
//                bookshelves; chairs; a plant
//   lab          free-standing benches with bottles, cups, laptops; shelves with bottles; stools
//   living_room  couch, coffee table, tv on a cabinet, bookshelf, dining table with chairs
//   dense_shelf  a small room lined with full bookshelves (books touching, bottles, cups)
//   random       any mix of the above furniture in a room of 4-8 m

#include <cstdint>
#include <string>
#include <vector>

#include "mapping/simulation/scene.h"

namespace changemon::sim {

const std::vector<std::string>& presetNames();
// Builds the reference scene (t0) of a preset; throws std::invalid_argument for an unknown name.
Scene buildPreset(const std::string& name, uint64_t seed);

}  // namespace changemon::sim
