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
  int n_discard = 100;    // points an instance needs before it is confirmed (at n_sample 5000)
  // --- reconstruction ---
  double resolution = 0.02;  // m: voxel edge length of the labelled octree
  int min_confidence = 2;    // lowest ARKit confidence level kept (0 low, 1 medium, 2 high)
  double min_range = 0.1;    // m: depth below this is ignored
  double max_range = 5.0;    // m: depth beyond this is ignored
  int min_frames = 6;        // frames an instance must be seen in before it is confirmed
  // ... or, found consistently, this share of n_discard (mapping/instances/instance_registry.h)
  double confirm_consistent_points_share = 0.7;
  double confirm_consistent_frames_share = 0.5;  // found in this share of the frames showing it
  double confirm_fresh_points_share = 0.5;  // ... this share, where earlier sessions saw it empty
  // ... or, found as consistently, at the end of its pass: seen in this many frames, with this
  // share of n_discard, and at most this share of its voxels in a confirmed same-class box
  int confirm_apart_frames = 4;
  double confirm_apart_points_share = 0.4;
  double confirm_apart_max_inside = 0.7;
  int confirm_apart_stray_voxels = 4;  // voxels: a box leaves out voxels this far from the rest
  // ... or seen in this many frames with this share (above 1) of n_discard: a large object
  int confirm_apart_large_frames = 3;
  double confirm_apart_large_points_share = 5.0;
  std::vector<std::string> monitored_categories = {"book",     "bottle", "cup",       "chair",
                                                   "keyboard", "laptop", "cell phone"};
  int tentative_max_idle_frames = 900;  // a tentative instance unseen this long is forgotten
  // --- instance association (mapping/integration/segment_association.cpp) ---
  int label_edge_guard_px = 2;     // thing labels bleeding this far over an occluding edge: dropped
  int label_seam_guard_px = 1;     // thing pixels this near a same-class mask: no voxel label vote
  int association_min_voxels = 3;  // smaller segments are not associated (no instance)
  double association_min_overlap = 0.3;        // share of a segment on an instance to join it
  double association_fragment_overlap = 0.6;   // ... to join one another segment claimed
  double association_bridge_overlap = 0.3;     // ... to unite a second instance with its own
  double association_fallback_overlap = 0.8;   // ... beside it, when nothing matches on the ray
  double association_rendered_share = 0.8;     // of an instance's view in a segment, to join it
  double association_view_bridge_share = 0.8;  // ... of two instances' views, to unite them
  // A segment's claim on a confirmed instance sits the frame out when a confirmed instance it
  // can never join holds this many times as many of its voxels (0: off; segment_association.cpp)
  double association_ambiguous_ratio = 0.7;
  // A tentative instance next to one it was never seen apart from (step 6) joins it with ...
  double association_fragment_touch_share = 0.3;  // ... this share of its voxels beside it
  double association_fragment_view_share = 0.5;   // ... and this share of its view in the segment
  int association_max_samples = 256;              // segment voxels examined per segment and frame
  int label_weight_cap = 16;                      // votes at which a voxel's label saturates
  int instance_sample_size = 2000;                // reservoir of points kept per instance (k-NN)
  // --- registration of later passes to the map (mapping/registration/session_aligner.h) ---
  int registration_points = 800;            // depth points per frame used (0: no registration)
  int registration_full_frames = 20;        // first frames of a session: a solve after each
  int registration_every_frames = 10;       // then one solve every this many frames (0: fixed)
  double registration_max_distance = 0.05;  // m: point pairs farther apart are outliers
  double registration_settle_step = 0.005;  // m: a solve moving the view more unsettles (0: off)
  int registration_settle_frames = 3;       // frames such a solve leaves without evidence
  // --- view history: keyframes for "seen empty" (mapping/core/view_history.h) ---
  int keyframe_capacity = 1500;             // keyframes kept (about 12 KB each at 256x192)
  double keyframe_min_translation = 0.15;   // m the camera moves before a new keyframe
  double keyframe_min_rotation_deg = 10.0;  // degrees it turns before a new keyframe
  int keyframe_max_interval_frames = 60;    // a keyframe at least this often

  template <class Visitor>
  void visit(Visitor& v) {
    v.field("n_sample", n_sample, "pixels sampled per frame (paper: 5000); 0 keeps every pixel",
            "pixels", 0, 1 << 24);
    v.field("k_merge", k_merge, "nearest neighbours examined per point in the label merge", "", 1,
            1000);
    v.field("d_merge", d_merge,
            "distance along the camera ray under which a segment's voxel lies on an instance", "m",
            0.0, 1.0);
    v.field("n_discard", n_discard,
            "points an instance needs before it is confirmed, at n_sample 5000: each frame adds "
            "segment points x 5000 / pixels used in the frame, so other sample sizes and "
            "n_sample 0 scale it (paper: 1000, for whole-room scans; 100 suits objects that "
            "collect hundreds of points in a pass)",
            "points", 0, 100000000);
    v.field("resolution", resolution, "voxel edge length of the labelled octree", "m", 0.005, 1.0);
    v.field("min_confidence", min_confidence,
            "lowest ARKit depth confidence kept: 0 low, 1 medium, 2 high", "", 0, 2);
    v.field("min_range", min_range, "depth below this is ignored", "m", 0.0, 100.0);
    v.field("max_range", max_range, "depth beyond this is ignored", "m", 0.0, 100.0);
    v.field("min_frames", min_frames, "frames an instance must be seen in to be confirmed",
            "frames", 1, 100000);
    v.field("confirm_consistent_points_share", confirm_consistent_points_share,
            "share of n_discard that confirms an instance (seen in min_frames frames) which the "
            "segmenter found in at least confirm_consistent_frames_share of the frames showing "
            "it: small objects collect few points, fragments are found in few of their frames",
            "", 0.0, 1.0);
    v.field("confirm_consistent_frames_share", confirm_consistent_frames_share,
            "share of the frames showing an instance (its rendered footprint on labelled pixels "
            "of a frame with a segment of its class) in which a segment was associated with it, "
            "for confirmation with confirm_consistent_points_share of n_discard (0: off)",
            "", 0.0, 1.0);
    v.field("confirm_fresh_points_share", confirm_fresh_points_share,
            "share of n_discard that confirms an instance found as consistently, when keyframes "
            "of earlier sessions saw its place empty of its class (seen through, or another "
            "class's surface there: a desk top where a phone now lies): fragments lie where "
            "earlier passes saw objects, new objects where they saw none (0: off; "
            "mapping/core/fresh_space.h)",
            "", 0.0, 1.0);
    v.field("confirm_apart_frames", confirm_apart_frames,
            "frames an instance found as consistently must be seen in to be confirmed at the end "
            "of its pass when it lies apart from the confirmed instances of its class (a small "
            "object the pass showed briefly: a thin book passed in a few frames)",
            "frames", 1, 100000);
    v.field("confirm_apart_points_share", confirm_apart_points_share,
            "share of n_discard such an instance needs (0: no confirmation at the pass end)", "",
            0.0, 1.0);
    v.field("confirm_apart_max_inside", confirm_apart_max_inside,
            "largest share of its voxels inside the box of one confirmed instance of its class "
            "for it to lie apart: a fragment lies inside its object's box, a missed neighbour "
            "beside it",
            "", 0.0, 1.0);
    v.field("confirm_apart_stray_voxels", confirm_apart_stray_voxels,
            "that box leaves out the confirmed instance's stray voxels, those with no other of "
            "its voxels within this many voxels: one stray label vote must not stretch a book's "
            "box over its neighbours (0: the exact box)",
            "voxels", 0, 64);
    v.field("confirm_apart_large_frames", confirm_apart_large_frames,
            "frames in which an instance found as consistently and lying apart, with "
            "confirm_apart_large_points_share of n_discard, is confirmed at the end of its pass: "
            "a large object the pass showed briefly (a chair in 3 frames) collects many points "
            "in each, a wrong class found consistently few",
            "frames", 1, 100000);
    v.field("confirm_apart_large_points_share", confirm_apart_large_points_share,
            "share of n_discard such a large instance needs (0: this part off)", "", 0.0, 1000.0);
    v.field("tentative_max_idle_frames", tentative_max_idle_frames,
            "integrated frames after which a tentative instance no frame has seen again is "
            "forgotten (spurious detections, fragments), so a long-running map does not "
            "accumulate them",
            "frames", 1, 100000000);
    v.field("monitored_categories", monitored_categories,
            "thing classes that become monitored instances");
    v.field("label_edge_guard_px", label_edge_guard_px,
            "a thing pixel with a clearly nearer pixel of the same segment within this many "
            "pixels is mask bleed onto the background behind an object: its depth is kept and "
            "its label dropped (0: off; mapping/core/occlusion_edge.h)",
            "px", 0, 16);
    v.field("label_seam_guard_px", label_seam_guard_px,
            "a thing pixel with another segment of the same class within this many pixels (a "
            "mask bleeding onto the touching neighbour: books in a row) keeps its segment for "
            "association and evidence but casts no vote on its voxel's label (0: off; "
            "mapping/core/label_seam.h)",
            "px", 0, 16);
    v.field("association_min_voxels", association_min_voxels,
            "segments with fewer distinct voxels than this are not associated with an instance",
            "voxels", 1, 1000000);
    v.field("association_min_overlap", association_min_overlap,
            "share of a segment's sampled voxels (at least 3) with an instance's voxel within "
            "d_merge along the camera ray for the segment to join it; rejects mask bleed onto "
            "touching objects",
            "", 0.0, 1.0);
    v.field("association_fragment_overlap", association_fragment_overlap,
            "share of a segment's voxels on an instance another segment of the frame claimed "
            "for it to join that instance as a piece of a split mask",
            "", 0.0, 1.0);
    v.field("association_bridge_overlap", association_bridge_overlap,
            "share of a matched segment's voxels on a second instance for the two instances to "
            "be united (two partial views of one object), unless cannot-linked",
            "", 0.0, 1.0);
    v.field("association_fallback_overlap", association_fallback_overlap,
            "share of a segment's voxels next to an instance (one voxel in any direction) for "
            "the segment to join it when no instance matches along the ray and no other "
            "segment of the frame claimed it",
            "", 0.0, 1.0);
    v.field("association_rendered_share", association_rendered_share,
            "share of an unclaimed instance's visible surface in this frame (its footprint "
            "rendered into the image) lying in a segment without a match by voxels for the "
            "segment to take that instance (sparse samples that missed its voxels); below "
            "almost all, the mask of a neighbour takes an instance whose own object the "
            "segmenter missed in the frame",
            "", 0.0, 1.0);
    v.field("association_view_bridge_share", association_view_bridge_share,
            "share of each of two instances' visible surface in this frame (footprints rendered "
            "into the image, mapping/integration/rendered_overlap.h) lying in one segment for "
            "the two to be united, unless cannot-linked or one is claimed by a segment of its "
            "own: the part of a chair that got a second instance when seen from another side is "
            "too small a share of the chair's segment to bridge by voxels (0: off)",
            "", 0.0, 1.0);
    v.field("association_ambiguous_ratio", association_ambiguous_ratio,
            "a segment whose claim by voxels is on a confirmed instance sits the frame out (no "
            "instance, no label votes) when another confirmed instance, cannot-linked with the "
            "claimed one, holds at least this many times the claimed one's share of the "
            "segment's sampled voxels (and association_min_overlap): the frame cannot tell "
            "which of two objects known to be distinct the mask shows (a book whose neighbour's "
            "instance took part of it), and a wrong join relabels the other's voxels, so the "
            "next frame leans further the same way (0: off)",
            "", 0.0, 1.0);
    v.field("association_fragment_touch_share", association_fragment_touch_share,
            "share of a tentative instance's voxels with a voxel of one same-class instance in "
            "their 26-neighbourhood for the two to be united after the frame that saw it, unless "
            "cannot-linked (seen apart in some frame): the fragment an unmatched mask started on a "
            "part of a known object (a thin book's other layer, a face seen from a new side) "
            "stays too small to confirm and leaves its object missed (0: off)",
            "", 0.0, 1.0);
    v.field("association_fragment_view_share", association_fragment_view_share,
            "with association_fragment_touch_share: share of that instance's visible surface in "
            "this frame lying in the segment that saw the tentative one; a neighbour whose "
            "object the segmenter missed shows on other pixels",
            "", 0.0, 1.0);
    v.field("association_max_samples", association_max_samples,
            "segment voxels examined per segment and frame in the association", "voxels", 1,
            1000000);
    v.field("registration_points", registration_points,
            "depth points per frame used to align a later pass (session) to the map built "
            "before it, correcting the rig's relocalisation error (0: no registration)",
            "points", 0, 100000);
    v.field("registration_full_frames", registration_full_frames,
            "first frames of a session after each of which the correction is solved again, over "
            "the points of all the session's frames so far",
            "frames", 0, 100000);
    v.field("registration_every_frames", registration_every_frames,
            "after those, one solve every this many frames, so the correction follows the pass "
            "around the room (0: fixed after the first frames)",
            "frames", 0, 1000000);
    v.field("registration_max_distance", registration_max_distance,
            "point pairs farther apart than this are outliers in the alignment", "m", 0.005, 1.0);
    v.field("registration_settle_step", registration_settle_step,
            "a solve that moves a point 2 m in front of the camera by more than this leaves the "
            "pass unsettled for registration_settle_frames frames, as are its frames before the "
            "first solve: the detector takes no evidence from them, since a present object seen "
            "through a pose still centimetres off reads as gone (0: off)",
            "m", 0.0, 1.0);
    v.field("registration_settle_frames", registration_settle_frames,
            "frames (the solve's own and the next) that such a solve leaves unsettled", "frames", 1,
            100000);
    v.field("label_weight_cap", label_weight_cap,
            "votes at which a voxel's label saturates (contrary votes needed to relabel it)",
            "votes", 1, 65535);
    v.field("instance_sample_size", instance_sample_size,
            "points kept per instance in its reservoir sample (the k-NN classifier's P_t)",
            "points", 1, 10000000);
    v.field("keyframe_capacity", keyframe_capacity,
            "keyframes kept for free-space queries (oldest-in-crowded-place evicted first)",
            "keyframes", 1, 1000000);
    v.field("keyframe_min_translation", keyframe_min_translation,
            "camera motion since the last keyframe that makes a new one", "m", 0.0, 100.0);
    v.field("keyframe_min_rotation_deg", keyframe_min_rotation_deg,
            "camera rotation since the last keyframe that makes a new one", "deg", 0.0, 360.0);
    v.field("keyframe_max_interval_frames", keyframe_max_interval_frames,
            "a keyframe is taken at least every this many frames", "frames", 1, 1000000);
  }
};

}  // namespace changemon
