#include "mapping/simulation/sim_categories.h"

#include <map>
#include <stdexcept>

namespace changemon::sim {

const std::vector<CategoryInfo>& allCategories() {
  static const std::vector<CategoryInfo> categories = {
      {"book", 73, true, true},          {"bottle", 39, true, true},
      {"cup", 41, true, true},           {"chair", 56, true, true},
      {"keyboard", 66, true, true},      {"laptop", 63, true, true},
      {"cell phone", 67, true, true},    {"tv", 62, true, false},
      {"potted plant", 58, true, false}, {"mouse", 64, true, false},
      {"remote", 65, true, false},       {"couch", 57, true, false},
      {"vase", 75, true, false},         {"wall", 52, false, false},
      {"floor", 43, false, false},       {"ceiling", 39, false, false},
      {"table", 42, false, false},       {"shelf", 25, false, false},
      {"cabinet", 41, false, false},
  };
  return categories;
}

const CategoryInfo& categoryInfo(const std::string& name) {
  for (const auto& c : allCategories())
    if (c.name == name) return c;
  throw std::invalid_argument("unknown simulator category '" + name + "'");
}

const std::vector<std::string>& confusionsOf(const std::string& name) {
  static const std::map<std::string, std::vector<std::string>> confusions = {
      {"book", {"cell phone", "remote", "laptop"}},
      {"bottle", {"cup", "vase"}},
      {"cup", {"bottle", "vase"}},
      {"chair", {"couch"}},
      {"keyboard", {"laptop", "remote"}},
      {"laptop", {"keyboard", "tv"}},
      {"cell phone", {"remote", "book"}},
      {"tv", {"laptop"}},
      {"potted plant", {"vase"}},
      {"mouse", {"remote", "cell phone"}},
      {"remote", {"cell phone"}},
      {"couch", {"chair"}},
      {"vase", {"bottle", "cup"}},
  };
  static const std::vector<std::string> none;
  auto it = confusions.find(name);
  return it == confusions.end() ? none : it->second;
}

}  // namespace changemon::sim
