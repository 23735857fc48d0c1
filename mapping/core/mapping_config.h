#pragma once
// Parameters of frame-to-map integration and instance association, with documented defaults.
// visit() lists every field once with its documentation, unit and range; the YAML loader
// (daemon/config) and --print-config are driven by it, so the two cannot drift apart.

#include <string>
#include <vector>

namespace changemon {

struct MappingConfig {
  // --- paper, Table 2 ---
  int n_sample = 5000;    // pixels drawn per frame (seeded by the frame); 0 keeps every pixel
  int k_merge = 30;       // neighbours examined per point in the label merge
  double d_merge = 0.02;  // m: a segment joins an instance with voxels closer than this
  int n_discard = 1000;   // points an instance needs before it is confirmed (at n_sample 5000)
  // --- reconstruction ---
  double resolution = 0.02;  // m: voxel edge length of the labelled octree
  int min_confidence = 2;    // lowest ARKit confidence level kept (0 low, 1 medium, 2 high)
  double min_range = 0.1;    // m: depth below this is ignored
  double max_range = 5.0;    // m: depth beyond this is ignored
  int min_frames = 3;        // frames an instance must be seen in before it is confirmed
  std::vector<std::string> monitored_categories = {"book",     "bottle", "cup",       "chair",
                                                   "keyboard", "laptop", "cell phone"};

  template <class Visitor>
  void visit(Visitor& v) {
    v.field("n_sample", n_sample, "pixels sampled per frame (paper: 5000); 0 keeps every pixel",
            "pixels", 0, 1 << 24);
    v.field("k_merge", k_merge, "nearest neighbours examined per point in the label merge", "", 1,
            1000);
    v.field("d_merge", d_merge, "distance under which a segment's point joins an instance", "m",
            0.0, 1.0);
    v.field("n_discard", n_discard,
            "points an instance needs before it is confirmed, at n_sample 5000 (scaled for other "
            "sample sizes, see README)",
            "points", 0, 100000000);
    v.field("resolution", resolution, "voxel edge length of the labelled octree", "m", 0.005, 1.0);
    v.field("min_confidence", min_confidence,
            "lowest ARKit depth confidence kept: 0 low, 1 medium, 2 high", "", 0, 2);
    v.field("min_range", min_range, "depth below this is ignored", "m", 0.0, 100.0);
    v.field("max_range", max_range, "depth beyond this is ignored", "m", 0.0, 100.0);
    v.field("min_frames", min_frames, "frames an instance must be seen in to be confirmed",
            "frames", 1, 100000);
    v.field("monitored_categories", monitored_categories,
            "thing classes that become monitored instances");
  }
};

}  // namespace changemon
