#pragma once
// Queries on an instance registry that several mapping tests share.

#include <cstdint>
#include <string>
#include <vector>

#include "mapping/instances/instance_registry.h"

namespace changemon::test {

// The instance roots of one category, in ascending id order.
inline std::vector<uint32_t> rootsOfCategory(const InstanceRegistry& reg, const std::string& cat) {
  std::vector<uint32_t> out;
  for (const auto& [id, r] : reg.records())
    if (reg.category(r.class_id).name == cat) out.push_back(id);
  return out;
}

}  // namespace changemon::test
