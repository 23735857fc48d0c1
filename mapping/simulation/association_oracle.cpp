#include "mapping/simulation/association_oracle.h"

#include <memory>

namespace changemon {

AssociationOracle groundTruthAssociationOracle(std::vector<MetricObject> objects, double voxel) {
  auto shared = std::make_shared<const std::vector<MetricObject>>(std::move(objects));
  const double grow = 0.5 * voxel;
  return [shared, grow](const DecodedFrame& frame, size_t segment,
                        const std::vector<Eigen::Vector3d>& centres) -> int64_t {
    if (segment >= frame.segments.size()) return -1;
    const std::string& category = frame.segments[segment].category;
    int64_t best = -1;
    size_t best_count = 0;
    for (size_t i = 0; i < shared->size(); ++i) {
      const MetricObject& o = (*shared)[i];
      if (o.category != category || !o.presentIn(frame.session_id)) continue;
      const Eigen::Array3d lo = o.min.array() - grow, hi = o.max.array() + grow;
      size_t count = 0;
      for (const Eigen::Vector3d& c : centres)
        if ((c.array() >= lo).all() && (c.array() <= hi).all()) ++count;
      if (count > best_count) {
        best_count = count;
        best = int64_t(i);
      }
    }
    return best;
  };
}

}  // namespace changemon
