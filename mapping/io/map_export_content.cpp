#include "mapping/io/map_export_content.h"

namespace changemon {

ExportContent collectExportContent(const LabelledOcTree& tree, const InstanceRegistry& registry,
                                   ExportColoring coloring, bool include_tentative) {
  ExportContent out;
  auto colorOf = [&](const InstanceRecord* r) -> Rgb {
    if (!r || !registry.category(r->class_id).is_thing) return kStuffGrey;
    if (!include_tentative && !r->confirmed()) return kStuffGrey;
    return coloring == ExportColoring::kInstance ? instanceColor(r->id)
                                                 : changeStateColor(static_cast<int8_t>(r->state));
  };

  const double res = tree.getResolution();
  const unsigned max_depth = tree.getTreeDepth();
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const uint32_t raw = it->instance();
    const InstanceRecord* record = raw ? registry.instance(raw) : nullptr;
    const Rgb rgb = colorOf(record);
    const octomap::point3d c = it.getCoordinate();
    const int n = 1 << (max_depth - it.getDepth());  // finest voxels per axis in this leaf
    const double first = -0.5 * it.getSize() + 0.5 * res;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int k = 0; k < n; ++k)
          out.points.push_back({{static_cast<float>(c.x() + first + i * res),
                                 static_cast<float>(c.y() + first + j * res),
                                 static_cast<float>(c.z() + first + k * res)},
                                rgb});
  }

  out.instances = registry.infos(!include_tentative);
  for (const auto& info : out.instances) {
    if (info.voxel_count == 0) continue;
    const InstanceRecord* record = registry.instance(static_cast<uint32_t>(info.id));
    ExportBox box;
    box.id = info.id;
    box.label = std::to_string(info.id) + " " + info.category;
    box.bbox_min = info.bbox_min;
    box.bbox_max = info.bbox_max;
    box.rgb = colorOf(record);
    if (box.rgb == kStuffGrey) box.rgb = {60, 60, 60};
    out.boxes.push_back(box);
  }
  return out;
}

}  // namespace changemon
