#pragma once
// Parameters of the change decision, with documented defaults. visit() is the single list of
// fields used by the YAML loader and --print-config (see mapping/core/mapping_config.h).

#include <string>
#include <vector>

namespace changemon {

struct DetectionConfig {
  std::string detector = "visibility";  // "visibility" (changemon) or "knn" (paper, §3.4)
  // --- paper, Table 2 (knn detector) ---
  int n_change = 5;                  // fewer fresh points than this in the box: removed at once
  int k_change = 30;                 // neighbours in the label-match ratio
  double r_change = 0.1;             // label-match ratio below this: removed
  int knn_every_frames = 0;          // 0: decide at the end of each session only
  int knn_max_fresh_points = 20000;  // per instance and session (reservoir beyond that)
  // --- visibility detector: decision ---
  double min_coverage = 0.5;    // share of the footprint that must be observed before REMOVED
  int min_evidence_frames = 3;  // frames with evidence before any decision
  // A frame gives evidence only when its rig moved or turned this much since the rig's last
  // frame that gave evidence in the pass (0 and 0: every frame). The evidence counts frames as
  // independent views; a frame taken a few millimetres on repeats the last one's rays.
  double evidence_min_step = 0.03;     // m
  double evidence_min_turn_deg = 3.0;  // degrees
  double removed_confidence = 0.95;    // P(absent) that decides REMOVED
  // A tentative instance of the pass that just ended, seen in at least this many frames with at
  // least this many points (sample-equivalent, as n_discard counts them), is watched by the next
  // passes for REMOVED only (0 frames: off). A pass that shows a book in a few frames leaves too
  // little to confirm it; the next pass, seeing it gone, reports it. The map is not sure such an
  // instance is an object of its class, so its REMOVED asks more (below).
  int watch_tentative_min_frames = 3;
  double watch_tentative_min_points = 25;
  // ... at most this share of what its contradicted frames showed at its footprint may be the
  // surface of another object of its class (a halo of mask bleed in front of a bottle) ...
  double watch_tentative_max_other_object = 0.25;
  // ... and at least this share of their contradiction must be seen through: where an object
  // was, the camera now sees past it; a surface still there under another class is a wrong
  // label the map never confirmed (a present object the segmenter called a laptop in three
  // frames).
  double watch_tentative_min_seen_through = 0.5;
  // Share of what the absent episode revealed at the footprint (support, contradiction and
  // surface without a usable label, voxels summed over its frames) that must be contradiction
  // before REMOVED (see InstanceEvidenceParams).
  double removed_min_contradicted_share = 0.55;
  double returned_support = 0.6;      // support share of a frame's evidence that means "present"
  double logodds_seen_through = 1.0;  // per frame, times the seen-through share of the evidence
  double logodds_other_class = 0.6;   // per frame, times the other-class share (segmenter noise)
  double logodds_support = 1.0;       // per frame, times the support share
  double logodds_min = -2.0;          // clamp: how "sure present" an instance can get
  double logodds_max = 4.0;           // clamp: how "sure absent" a removed instance can get
  int min_frame_voxels = 4;           // observed voxels a frame needs to count as evidence
  int max_footprint_voxels = 256;     // footprint subsample per instance (bounds the work)
  double added_min_empty_fraction = 0.5;  // share of a new instance's footprint seen empty before
  // A footprint position the earlier passes saw gone this often is no evidence of absence now.
  double earlier_gone_share = 0.25;  // share of the frames that saw it (0: off)
  int earlier_gone_min_frames = 4;   // and at least this many frames
  // --- visibility detector: a part of an instance gone (ray_change_memory.h) ---
  // Classes whose instances may lose a part: objects that stand in touching rows (books).
  std::vector<std::string> part_categories = {"book"};
  int part_min_positions = 5;         // evidence positions of the smallest part split off (0: off)
  int part_min_gone_frames = 2;       // frames that saw each of them gone
  int part_min_voxels = 3;            // voxels they lie in, at least (fewer: a sliver)
  double part_min_kept_share = 0.25;  // the rest seen present, per position of the part
  double part_max_angle_deg = 30;     // along rays this close to the earlier passes' support
  // A support judged at a depth tolerance wider than this is coarse (ray_change_memory.h): it
  // does not cancel a position's gone frames; the position needs part_gone_per_coarse_support
  // gone frames per coarse support instead. 0.055 m: beyond about 2.1 m at the default noise.
  double part_coarse_support_tolerance = 0.055;  // m (0: every support counts in full)
  int part_gone_per_coarse_support = 4;
  double part_decision_delay_s = 1.0;  // decided this long after the last frame that saw it
  double visit_end_confidence = 0.8;   // P(absent) that removes an instance a short visit saw gone
  // --- visibility detector: sensor and registration tolerances ---
  double depth_noise_sigmas = 2.5;          // tolerance in sigmas of the sensor's depth noise:
  double depth_noise_base = 0.001;          // m: sigma(d) = base + quadratic * d^2
  double depth_noise_quadratic = 0.0025;    // m per m^2
  double registration_tolerance = 0.015;    // m
  int evidence_min_confidence = 2;          // lowest ARKit confidence used as evidence
  double evidence_min_range = 0.1;          // m
  double evidence_max_range = 5.0;          // m
  int mask_bleed_px = 1;                    // pixel radius searched for the instance's class
  double other_class_max_tolerance = 0.12;  // m: beyond, another class at a voxel is no evidence
  double other_class_front_share = 0.3;     // of the tolerance: farther in front, it occludes
  double other_class_edge_share = 0.5;      // nearer pixels per other-class one: an edge, occluded
  double support_behind_shift = 0.015;      // m: support this far behind is the layer below
  double support_behind_sigmas = 1.0;       // or this many sigmas of depth noise, if more
  double support_behind_share = 0.5;        // of a frame's support, for it to count so

  template <class Visitor>
  void visit(Visitor& v) {
    v.choice("detector", detector, {"visibility", "knn"},
             "decision method: visibility (free-space evidence) or knn (the paper's classifier)");
    v.field("n_change", n_change, "knn: fewer fresh points than this in the box means removed",
            "points", 0, 1000000);
    v.field("k_change", k_change, "knn: neighbours compared per reference point", "", 1, 1000);
    v.field("r_change", r_change, "knn: label-match ratio below this means removed", "", 0.0, 1.0);
    v.field("knn_every_frames", knn_every_frames,
            "knn: also decide every this many frames of a session (0: only at the session's end)",
            "frames", 0, 100000000);
    v.field("knn_max_fresh_points", knn_max_fresh_points,
            "knn: fresh points kept per instance and session (a seeded reservoir beyond that)",
            "points", 1, 10000000);
    v.field("min_coverage", min_coverage,
            "share of an instance's footprint observed before it may be reported removed", "", 0.0,
            1.0);
    v.field("min_evidence_frames", min_evidence_frames,
            "frames contributing evidence before any decision", "frames", 1, 100000);
    v.field("evidence_min_step", evidence_min_step,
            "a frame gives evidence only when its rig's camera moved at least this far, or turned "
            "evidence_min_turn_deg, since the rig's last frame that gave evidence in the pass: the "
            "evidence counts frames as independent views, and a frame from nearly the same view "
            "repeats that frame's rays through the same voxels (a rig at 60 Hz moves millimetres "
            "a frame; on the benchmark's default scenes at 600 frames a pass, 3 cm and 3 degrees "
            "raised removed precision from 0.853 to 0.884; 0 and 0: every frame)",
            "m", 0.0, 1.0);
    v.field("evidence_min_turn_deg", evidence_min_turn_deg,
            "or turned at least this much (see evidence_min_step)", "degrees", 0.0, 180.0);
    v.field("removed_min_contradicted_share", removed_min_contradicted_share,
            "share of what the frames since an instance was last seen revealed at its footprint "
            "(support, seen-through or other-class, and surface without a usable label, voxels "
            "summed over the frames) that must be seen-through or other-class before it is "
            "reported removed: a present object the segmenter keeps missing shows its surface "
            "unlabelled, and the few positions seen through beside it must not add up to a removal "
            "over many frames (0: off)",
            "", 0.0, 1.0);
    v.field("removed_confidence", removed_confidence,
            "probability of absence at which an instance is reported removed", "", 0.5, 0.9999);
    v.field("watch_tentative_min_frames", watch_tentative_min_frames,
            "frames a tentative instance of the pass that ended must have been seen in for the "
            "next passes to watch it for REMOVED (0: off)",
            "frames", 0, 100000);
    v.field("watch_tentative_min_points", watch_tentative_min_points,
            "points (sample-equivalent, as n_discard) such an instance must have", "", 0.0, 1e9);
    v.field("watch_tentative_max_other_object", watch_tentative_max_other_object,
            "largest share of what the frames that contradicted a watched instance showed at its "
            "footprint that may be another object of its class, for its REMOVED",
            "", 0.0, 1.0);
    v.field("watch_tentative_min_seen_through", watch_tentative_min_seen_through,
            "smallest share of a watched instance's contradiction that must be seen through, for "
            "its REMOVED",
            "", 0.0, 1.0);
    v.field("returned_support", returned_support,
            "share of a frame's evidence that must be support to count the instance as seen "
            "(a removed instance seen that way is reported returned)",
            "", 0.0, 1.0);
    v.field("logodds_seen_through", logodds_seen_through,
            "log-odds of absence added per frame whose evidence is all seen-through voxels", "",
            0.0, 20.0);
    v.field("logodds_other_class", logodds_other_class,
            "log-odds of absence added per frame whose evidence is all another class (lower than "
            "seen-through: segmenters mislabel)",
            "", 0.0, 20.0);
    v.field("logodds_support", logodds_support,
            "log-odds of absence removed per frame whose evidence is all support", "", 0.0, 20.0);
    v.field("logodds_min", logodds_min,
            "lower clamp of the log-odds of absence (bounds how long a long-present instance "
            "takes to flip)",
            "", -20.0, 0.0);
    v.field("logodds_max", logodds_max, "upper clamp of the log-odds of absence", "", 0.0, 20.0);
    v.field("min_frame_voxels", min_frame_voxels,
            "observed footprint voxels a frame needs before it counts as evidence", "voxels", 1,
            100000);
    v.field("max_footprint_voxels", max_footprint_voxels,
            "footprint voxels checked per instance and frame (a fixed subsample beyond that)",
            "voxels", 8, 100000);
    v.field("added_min_empty_fraction", added_min_empty_fraction,
            "share of a new instance's footprint that earlier views saw empty (seen through, or a "
            "stuff surface such as the desk where it now lies) before it is reported added; half, "
            "so that the voxels where an object touches its support do not make it new",
            "", 0.0, 1.0);
    v.field("earlier_gone_share", earlier_gone_share,
            "a footprint position that the earlier passes saw gone (seen through, or another class "
            "there) in at least this share of the frames that saw it gives no evidence of absence "
            "when this pass sees it gone: it was like that before (mask bleed onto the shelf under "
            "a book, a strip of the wall an instance took in); forgotten when the instance is seen "
            "back after a REMOVED (0: off)",
            "", 0.0, 1.0);
    v.field("earlier_gone_min_frames", earlier_gone_min_frames,
            "frames of the earlier passes that must have seen such a position gone", "frames", 1,
            100000);
    v.field("part_min_positions", part_min_positions,
            "evidence positions (surface points) of the smallest part of a present instance, seen "
            "gone along the rays an earlier pass saw it present on, that is split off into an "
            "instance of its own and reported removed (a book taken from a row its instance also "
            "covers) (0: off)",
            "positions", 0, 100000);
    v.field("part_categories", part_categories,
            "classes whose instances can hold several objects that stand touching in a row, one "
            "of which can leave (books on a shelf): only their instances lose a part seen gone. "
            "Of another class, a part seen gone was a sliver along the object's outline where "
            "the passes' registration differs (4 of the 5 such parts on the benchmark scenes)");
    v.field("part_min_gone_frames", part_min_gone_frames,
            "frames of the pass that must see each position of such a part gone", "frames", 1,
            100000);
    v.field("part_min_voxels", part_min_voxels,
            "map voxels such a part's positions must lie in, at least: one or two are a sliver "
            "along an edge (a shelf's front seen a few millimetres off), smaller than any "
            "monitored object's face",
            "voxels", 1, 100000);
    v.field("part_min_kept_share", part_min_kept_share,
            "positions of the rest of the instance the pass saw present, per position of such a "
            "part, at least: a part is split off only from an instance that is still there, and "
            "an instance holding a removed book and a strip of its neighbour is mostly the part "
            "(1: the rest no smaller than the part)",
            "", 0.0, 100.0);
    v.field("part_max_angle_deg", part_max_angle_deg,
            "rays within this angle of a ray on which an earlier pass saw a position present look "
            "at the same side of it: only evidence along them compares the passes",
            "deg", 1.0, 90.0);
    v.field("part_coarse_support_tolerance", part_coarse_support_tolerance,
            "a support of a footprint position judged at a depth tolerance wider than this (far "
            "away: the side of the book beside a removed one lies within it) is coarse: it does "
            "not cancel the frames that saw the position gone; instead the position needs "
            "part_gone_per_coarse_support such frames per coarse support of the pass (0: every "
            "support counts in full)",
            "m", 0.0, 1.0);
    v.field("part_gone_per_coarse_support", part_gone_per_coarse_support,
            "frames of the pass that must see a position gone per frame that saw it coarsely "
            "present, for it to count in a part",
            "frames", 0, 1000);
    v.field("part_decision_delay_s", part_decision_delay_s,
            "a part is decided once its instance has been out of view this long (or the pass "
            "ended), on all the evidence of the visit: the rays that show it present after all "
            "often come later, from the side",
            "s", 0.0, 3600.0);
    v.field("visit_end_confidence", visit_end_confidence,
            "when a visit to an instance is over (out of view part_decision_delay_s; not cut "
            "short by the end of the input), the instance is reported removed at this P(absent) "
            "if every frame of its absent episode, at least part_min_gone_frames of them (doubled "
            "after each RETURNED), saw it gone over min_coverage of its footprint: a visit of two "
            "or three frames (a cup passed at the edge of the view) never reaches "
            "removed_confidence (0: off)",
            "", 0.0, 1.0);
    v.field("depth_noise_sigmas", depth_noise_sigmas,
            "depth tolerance in sigmas of the sensor noise sigma(d) = depth_noise_base + "
            "depth_noise_quadratic * d^2",
            "", 0.0, 100.0);
    v.field("depth_noise_base", depth_noise_base,
            "the depth sensor's noise sigma at zero range; set it and depth_noise_quadratic to "
            "the rig's sensor (a tolerance too tight for it reads a surface's spread as seen "
            "through)",
            "m", 0.0, 0.1);
    v.field("depth_noise_quadratic", depth_noise_quadratic,
            "growth of the depth sensor's noise sigma with the square of the range", "m/m^2", 0.0,
            0.1);
    v.field("registration_tolerance", registration_tolerance,
            "pose error between passes added to every depth tolerance", "m", 0.0, 1.0);
    v.field("evidence_min_confidence", evidence_min_confidence,
            "lowest ARKit depth confidence used as evidence: 0 low, 1 medium, 2 high (high, as "
            "the map: an instance is removed only on depth as trusted as the depth that mapped it)",
            "", 0, 2);
    v.field("evidence_min_range", evidence_min_range, "voxels nearer than this give no evidence",
            "m", 0.0, 100.0);
    v.field("evidence_max_range", evidence_max_range, "voxels farther than this give no evidence",
            "m", 0.0, 100.0);
    v.field("mask_bleed_px", mask_bleed_px,
            "pixel radius searched for the instance's class (segmenter masks bleed 1-2 px)", "px",
            0, 8);
    v.field("other_class_max_tolerance", other_class_max_tolerance,
            "another class's surface at a voxel contradicts the instance only where the depth "
            "tolerance is at most this (3.8 m away with the defaults): farther, the wall or shelf "
            "a few centimetres behind an object is within the tolerance too",
            "m", 0.0, 1.0);
    v.field("other_class_front_share", other_class_front_share,
            "another class's surface in front of a voxel by more than this share of the depth "
            "tolerance occludes it rather than contradicting it: where an object stood, what is "
            "seen is what was behind or under it (1: the whole tolerance, as support)",
            "", 0.0, 1.0);
    v.field(
        "other_class_edge_share", other_class_edge_share,
        "another class's surface at a voxel whose pixel neighbourhood also holds pixels clearly "
        "in front of it, at least this many per pixel of that class, occludes it rather than "
        "contradicting it: it lies at an occluder's edge, where mixed pixels and the "
        "occluder's bleeding mask put its depth and label at the voxel (0: off)",
        "", 0.0, 100.0);
    v.field("support_behind_shift", support_behind_shift,
            "a voxel whose pixels of the instance's class lie on average more than this "
            "behind it sees the layer under or behind the instance within the depth tolerance "
            "(the next book of a stack under the one taken): when more than support_behind_share "
            "of a frame's supported voxels are so, they count as seen through (0: off)",
            "m", 0.0, 1.0);
    v.field("support_behind_sigmas", support_behind_sigmas,
            "or this many sigmas of the depth noise at the voxel, where that is more: a noisier "
            "sensor's systematic depth error is not averaged away over a few pixels",
            "", 0.0, 100.0);
    v.field("support_behind_share", support_behind_share,
            "share of a frame's supported voxels that must lie so far behind for the frame to "
            "show the layer below; fewer are mixed pixels and noise along the instance's edges",
            "", 0.0, 1.0);
  }
};

}  // namespace changemon
