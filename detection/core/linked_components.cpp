#include "detection/core/linked_components.h"

#include <algorithm>

namespace changemon {

std::vector<std::vector<size_t>> linkedComponents(const std::vector<Eigen::Vector3f>& positions,
                                                  double link_distance) {
  const double link2 = link_distance * link_distance;
  std::vector<std::vector<size_t>> components;
  std::vector<char> taken(positions.size(), 0);
  std::vector<size_t> stack;
  for (size_t start = 0; start < positions.size(); ++start) {
    if (taken[start]) continue;
    taken[start] = 1;
    std::vector<size_t> component;
    stack.assign(1, start);
    while (!stack.empty()) {
      const size_t i = stack.back();
      stack.pop_back();
      component.push_back(i);
      for (size_t j = 0; j < positions.size(); ++j) {
        if (taken[j] || double((positions[i] - positions[j]).squaredNorm()) > link2) continue;
        taken[j] = 1;
        stack.push_back(j);
      }
    }
    std::sort(component.begin(), component.end());
    components.push_back(std::move(component));
  }
  return components;
}

}  // namespace changemon
