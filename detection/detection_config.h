#pragma once
// Parameters of the change decision, with documented defaults. visit() is the single list of
// fields used by the YAML loader and --print-config (see mapping/core/mapping_config.h).

#include <string>

namespace changemon {

struct DetectionConfig {
  std::string detector = "visibility";  // "visibility" (changemon) or "knn" (paper, §3.4)
  // --- paper, Table 2 (knn detector) ---
  int n_change = 5;       // fewer fresh points than this in the box: removed at once
  int k_change = 30;      // neighbours in the label-match ratio
  double r_change = 0.1;  // label-match ratio below this: removed
  // --- visibility detector ---
  double min_coverage = 0.5;    // share of the footprint that must be observed before REMOVED
  int min_evidence_frames = 3;  // frames with evidence before any decision

  template <class Visitor>
  void visit(Visitor& v) {
    v.choice("detector", detector, {"visibility", "knn"},
             "decision method: visibility (free-space evidence) or knn (the paper's classifier)");
    v.field("n_change", n_change, "knn: fewer fresh points than this in the box means removed",
            "points", 0, 1000000);
    v.field("k_change", k_change, "knn: neighbours compared per reference point", "", 1, 1000);
    v.field("r_change", r_change, "knn: label-match ratio below this means removed", "", 0.0, 1.0);
    v.field("min_coverage", min_coverage,
            "share of an instance's footprint observed before it may be reported removed", "", 0.0,
            1.0);
    v.field("min_evidence_frames", min_evidence_frames,
            "frames contributing evidence before any decision", "frames", 1, 100000);
  }
};

}  // namespace changemon
