#pragma once
// The classes the simulated segmenter knows, named and numbered as Detectron2's COCO panoptic
// FPN model reports them: things with their contiguous thing index (book 73, bottle 39, ...),
// stuff with its contiguous stuff index of the panoptic FPN semantic head (wall 52, floor 43,
// table 42, shelf 25, ceiling 39, cabinet 41). Tables, desks and shelves are labelled as the
// stuff classes "table" and "shelf" (not the thing "dining table"), so they are never monitored.

#include <string>
#include <vector>

namespace changemon::sim {

struct CategoryInfo {
  std::string name;
  int category_id = 0;
  bool is_thing = false;
  bool monitored = false;  // one of the paper's monitored classes
};

// Info for a known category name; throws std::invalid_argument for an unknown one.
const CategoryInfo& categoryInfo(const std::string& name);
// All categories the simulator uses.
const std::vector<CategoryInfo>& allCategories();
// Plausible confusions of a thing class (what a segmenter mislabels it as), never empty for a
// thing class that appears in the scenes.
const std::vector<std::string>& confusionsOf(const std::string& name);

}  // namespace changemon::sim
