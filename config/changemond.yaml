# changemond configuration (YAML); the documented default is config/changemond.yaml.
# Every key is optional: a key left out keeps the default shown here. Override any key
# on the command line with --set key.path=value (e.g. --set mapping.resolution=0.05);
# `changemond --print-config` prints the effective configuration in this form.

# Frame-to-map integration and instance association (paper, Table 2)
mapping:
  # pixels sampled per frame (paper: 5000); 0 keeps every pixel (pixels, 0 .. 16777216)
  n_sample: 5000
  # nearest neighbours examined per point in the label merge (1 .. 1000)
  k_merge: 30
  # distance along the camera ray under which a segment's voxel lies on an instance (m, 0 .. 1)
  d_merge: 0.02
  # points an instance needs before it is confirmed, at n_sample 5000: each frame adds segment
  # points x 5000 / pixels used in the frame, so other sample sizes and n_sample 0 scale it (paper:
  # 1000, for whole-room scans; 100 suits objects that collect hundreds of points in a pass)
  # (points, 0 .. 100000000)
  n_discard: 100
  # voxel edge length of the labelled octree (m, 0.005 .. 1)
  resolution: 0.02
  # lowest ARKit depth confidence kept: 0 low, 1 medium, 2 high (0 .. 2)
  min_confidence: 2
  # depth below this is ignored (m, 0 .. 100)
  min_range: 0.1
  # depth beyond this is ignored (m, 0 .. 100)
  max_range: 5.0
  # frames an instance must be seen in to be confirmed (frames, 1 .. 100000)
  min_frames: 6
  # share of n_discard that confirms an instance (seen in min_frames frames) which the segmenter
  # found in at least confirm_consistent_frames_share of the frames showing it: small objects
  # collect few points, fragments are found in few of their frames (0 .. 1)
  confirm_consistent_points_share: 0.7
  # share of the frames showing an instance (its rendered footprint on labelled pixels of a frame
  # with a segment of its class) in which a segment was associated with it, for confirmation with
  # confirm_consistent_points_share of n_discard (0: off) (0 .. 1)
  confirm_consistent_frames_share: 0.5
  # share of n_discard that confirms an instance found as consistently, when keyframes of earlier
  # sessions saw its place empty of its class (seen through, or another class's surface there: a
  # desk top where a phone now lies): fragments lie where earlier passes saw objects, new objects
  # where they saw none (0: off; mapping/core/fresh_space.h) (0 .. 1)
  confirm_fresh_points_share: 0.5
  # frames an instance found as consistently must be seen in to be confirmed at the end of its pass
  # when it lies apart from the confirmed instances of its class (a small object the pass showed
  # briefly: a thin book passed in a few frames) (frames, 1 .. 100000)
  confirm_apart_frames: 4
  # share of n_discard such an instance needs (0: no confirmation at the pass end) (0 .. 1)
  confirm_apart_points_share: 0.4
  # largest share of its voxels inside the box of one confirmed instance of its class for it to lie
  # apart: a fragment lies inside its object's box, a missed neighbour beside it (0 .. 1)
  confirm_apart_max_inside: 0.7
  # that box leaves out the confirmed instance's stray voxels, those with no other of its voxels
  # within this many voxels: one stray label vote must not stretch a book's box over its neighbours
  # (0: the exact box) (voxels, 0 .. 64)
  confirm_apart_stray_voxels: 4
  # frames in which an instance found as consistently and lying apart, with
  # confirm_apart_large_points_share of n_discard, is confirmed at the end of its pass: a large
  # object the pass showed briefly (a chair in 3 frames) collects many points in each, a wrong class
  # found consistently few (frames, 1 .. 100000)
  confirm_apart_large_frames: 3
  # share of n_discard such a large instance needs (0: this part off) (0 .. 1000)
  confirm_apart_large_points_share: 5.0
  # integrated frames after which a tentative instance no frame has seen again is forgotten
  # (spurious detections, fragments), so a long-running map does not accumulate them
  # (frames, 1 .. 100000000)
  tentative_max_idle_frames: 900
  # thing classes that become monitored instances (list)
  monitored_categories: [book, bottle, cup, chair, keyboard, laptop, cell phone]
  # a thing pixel with a clearly nearer pixel of the same segment within this many pixels is mask
  # bleed onto the background behind an object: its depth is kept and its label dropped (0: off;
  # mapping/core/occlusion_edge.h) (px, 0 .. 16)
  label_edge_guard_px: 2
  # a thing pixel with another segment of the same class within this many pixels (a mask bleeding
  # onto the touching neighbour: books in a row) keeps its segment for association and evidence but
  # casts no vote on its voxel's label (0: off; mapping/core/label_seam.h) (px, 0 .. 16)
  label_seam_guard_px: 1
  # segments with fewer distinct voxels than this are not associated with an instance
  # (voxels, 1 .. 1000000)
  association_min_voxels: 3
  # share of a segment's sampled voxels (at least 3) with an instance's voxel within d_merge along
  # the camera ray for the segment to join it; rejects mask bleed onto touching objects (0 .. 1)
  association_min_overlap: 0.3
  # share of a segment's voxels on an instance another segment of the frame claimed for it to join
  # that instance as a piece of a split mask (0 .. 1)
  association_fragment_overlap: 0.6
  # share of a matched segment's voxels on a second instance for the two instances to be united (two
  # partial views of one object), unless cannot-linked (0 .. 1)
  association_bridge_overlap: 0.3
  # share of a segment's voxels next to an instance (one voxel in any direction) for the segment to
  # join it when no instance matches along the ray and no other segment of the frame claimed it
  # (0 .. 1)
  association_fallback_overlap: 0.8
  # share of an unclaimed instance's visible surface in this frame (its footprint rendered into the
  # image) lying in a segment without a match by voxels for the segment to take that instance
  # (sparse samples that missed its voxels); below almost all, the mask of a neighbour takes an
  # instance whose own object the segmenter missed in the frame (0 .. 1)
  association_rendered_share: 0.8
  # share of each of two instances' visible surface in this frame (footprints rendered into the
  # image, mapping/integration/rendered_overlap.h) lying in one segment for the two to be united,
  # unless cannot-linked or one is claimed by a segment of its own: the part of a chair that got a
  # second instance when seen from another side is too small a share of the chair's segment to
  # bridge by voxels (0: off) (0 .. 1)
  association_view_bridge_share: 0.8
  # a segment whose claim by voxels is on a confirmed instance sits the frame out (no instance, no
  # label votes) when another confirmed instance, cannot-linked with the claimed one, holds at least
  # this many times the claimed one's share of the segment's sampled voxels (and
  # association_min_overlap): the frame cannot tell which of two objects known to be distinct the
  # mask shows (a book whose neighbour's instance took part of it), and a wrong join relabels the
  # other's voxels, so the next frame leans further the same way (0: off) (0 .. 1)
  association_ambiguous_ratio: 0.7
  # share of a tentative instance's voxels with a voxel of one same-class instance in their
  # 26-neighbourhood for the two to be united after the frame that saw it, unless cannot-linked
  # (seen apart in some frame): the fragment an unmatched mask started on a part of a known object
  # (a thin book's other layer, a face seen from a new side) stays too small to confirm and leaves
  # its object missed (0: off) (0 .. 1)
  association_fragment_touch_share: 0.3
  # with association_fragment_touch_share: share of that instance's visible surface in this frame
  # lying in the segment that saw the tentative one; a neighbour whose object the segmenter missed
  # shows on other pixels (0 .. 1)
  association_fragment_view_share: 0.5
  # segment voxels examined per segment and frame in the association (voxels, 1 .. 1000000)
  association_max_samples: 256
  # depth points per frame used to align a later pass (session) to the map built before it,
  # correcting the rig's relocalisation error (0: no registration) (points, 0 .. 100000)
  registration_points: 800
  # first frames of a session after each of which the correction is solved again, over the points of
  # all the session's frames so far (frames, 0 .. 100000)
  registration_full_frames: 20
  # after those, one solve every this many frames, so the correction follows the pass around the
  # room (0: fixed after the first frames) (frames, 0 .. 1000000)
  registration_every_frames: 10
  # point pairs farther apart than this are outliers in the alignment (m, 0.005 .. 1)
  registration_max_distance: 0.05
  # a solve that moves a point 2 m in front of the camera by more than this leaves the pass
  # unsettled for registration_settle_frames frames, as are its frames before the first solve: the
  # detector takes no evidence from them, since a present object seen through a pose still
  # centimetres off reads as gone (0: off) (m, 0 .. 1)
  registration_settle_step: 0.005
  # frames (the solve's own and the next) that such a solve leaves unsettled (frames, 1 .. 100000)
  registration_settle_frames: 3
  # votes at which a voxel's label saturates (contrary votes needed to relabel it)
  # (votes, 1 .. 65535)
  label_weight_cap: 16
  # points kept per instance in its reservoir sample (the k-NN classifier's P_t)
  # (points, 1 .. 10000000)
  instance_sample_size: 2000
  # keyframes kept for free-space queries (oldest-in-crowded-place evicted first)
  # (keyframes, 1 .. 1000000)
  keyframe_capacity: 1500
  # camera motion since the last keyframe that makes a new one (m, 0 .. 100)
  keyframe_min_translation: 0.15
  # camera rotation since the last keyframe that makes a new one (deg, 0 .. 360)
  keyframe_min_rotation_deg: 10.0
  # a keyframe is taken at least every this many frames (frames, 1 .. 1000000)
  keyframe_max_interval_frames: 60

# The change decision (paper, Table 2: knn detector)
detection:
  # decision method: visibility (free-space evidence) or knn (the paper's classifier)
  # (one of: visibility, knn)
  detector: visibility
  # knn: fewer fresh points than this in the box means removed (points, 0 .. 1000000)
  n_change: 5
  # knn: neighbours compared per reference point (1 .. 1000)
  k_change: 30
  # knn: label-match ratio below this means removed (0 .. 1)
  r_change: 0.1
  # knn: also decide every this many frames of a session (0: only at the session's end)
  # (frames, 0 .. 100000000)
  knn_every_frames: 0
  # knn: fresh points kept per instance and session (a seeded reservoir beyond that)
  # (points, 1 .. 10000000)
  knn_max_fresh_points: 20000
  # share of an instance's footprint observed before it may be reported removed (0 .. 1)
  min_coverage: 0.5
  # frames contributing evidence before any decision (frames, 1 .. 100000)
  min_evidence_frames: 3
  # a frame gives evidence only when its rig's camera moved at least this far, or turned
  # evidence_min_turn_deg, since the rig's last frame that gave evidence in the pass: the evidence
  # counts frames as independent views, and a frame from nearly the same view repeats that frame's
  # rays through the same voxels (a rig at 60 Hz moves millimetres a frame; on the benchmark's
  # default scenes at 600 frames a pass, 3 cm and 3 degrees raised removed precision from 0.853 to
  # 0.884; 0 and 0: every frame) (m, 0 .. 1)
  evidence_min_step: 0.03
  # or turned at least this much (see evidence_min_step) (degrees, 0 .. 180)
  evidence_min_turn_deg: 3.0
  # share of what the frames since an instance was last seen revealed at its footprint (support,
  # seen-through or other-class, and surface without a usable label, voxels summed over the frames)
  # that must be seen-through or other-class before it is reported removed: a present object the
  # segmenter keeps missing shows its surface unlabelled, and the few positions seen through beside
  # it must not add up to a removal over many frames (0: off) (0 .. 1)
  removed_min_contradicted_share: 0.55
  # probability of absence at which an instance is reported removed (0.5 .. 0.9999)
  removed_confidence: 0.95
  # frames a tentative instance of the pass that ended must have been seen in for the next passes to
  # watch it for REMOVED (0: off) (frames, 0 .. 100000)
  watch_tentative_min_frames: 3
  # points (sample-equivalent, as n_discard) such an instance must have (0 .. 1000000000)
  watch_tentative_min_points: 25.0
  # largest share of what the frames that contradicted a watched instance showed at its footprint
  # that may be another object of its class, for its REMOVED (0 .. 1)
  watch_tentative_max_other_object: 0.25
  # smallest share of a watched instance's contradiction that must be seen through, for its REMOVED
  # (0 .. 1)
  watch_tentative_min_seen_through: 0.5
  # share of a frame's evidence that must be support to count the instance as seen (a removed
  # instance seen that way is reported returned) (0 .. 1)
  returned_support: 0.6
  # log-odds of absence added per frame whose evidence is all seen-through voxels (0 .. 20)
  logodds_seen_through: 1.0
  # log-odds of absence added per frame whose evidence is all another class (lower than
  # seen-through: segmenters mislabel) (0 .. 20)
  logodds_other_class: 0.6
  # log-odds of absence removed per frame whose evidence is all support (0 .. 20)
  logodds_support: 1.0
  # lower clamp of the log-odds of absence (bounds how long a long-present instance takes to flip)
  # (-20 .. 0)
  logodds_min: -2.0
  # upper clamp of the log-odds of absence (0 .. 20)
  logodds_max: 4.0
  # observed footprint voxels a frame needs before it counts as evidence (voxels, 1 .. 100000)
  min_frame_voxels: 4
  # footprint voxels checked per instance and frame (a fixed subsample beyond that)
  # (voxels, 8 .. 100000)
  max_footprint_voxels: 256
  # share of a new instance's footprint that earlier views saw empty (seen through, or a stuff
  # surface such as the desk where it now lies) before it is reported added; half, so that the
  # voxels where an object touches its support do not make it new (0 .. 1)
  added_min_empty_fraction: 0.5
  # a footprint position that the earlier passes saw gone (seen through, or another class there) in
  # at least this share of the frames that saw it gives no evidence of absence when this pass sees
  # it gone: it was like that before (mask bleed onto the shelf under a book, a strip of the wall an
  # instance took in); forgotten when the instance is seen back after a REMOVED (0: off) (0 .. 1)
  earlier_gone_share: 0.25
  # frames of the earlier passes that must have seen such a position gone (frames, 1 .. 100000)
  earlier_gone_min_frames: 4
  # evidence positions (surface points) of the smallest part of a present instance, seen gone along
  # the rays an earlier pass saw it present on, that is split off into an instance of its own and
  # reported removed (a book taken from a row its instance also covers) (0: off)
  # (positions, 0 .. 100000)
  part_min_positions: 5
  # classes whose instances can hold several objects that stand touching in a row, one of which can
  # leave (books on a shelf): only their instances lose a part seen gone. Of another class, a part
  # seen gone was a sliver along the object's outline where the passes' registration differs (4 of
  # the 5 such parts on the benchmark scenes) (list)
  part_categories: [book]
  # frames of the pass that must see each position of such a part gone (frames, 1 .. 100000)
  part_min_gone_frames: 2
  # map voxels such a part's positions must lie in, at least: one or two are a sliver along an edge
  # (a shelf's front seen a few millimetres off), smaller than any monitored object's face
  # (voxels, 1 .. 100000)
  part_min_voxels: 3
  # positions of the rest of the instance the pass saw present, per position of such a part, at
  # least: a part is split off only from an instance that is still there, and an instance holding a
  # removed book and a strip of its neighbour is mostly the part (1: the rest no smaller than the
  # part) (0 .. 100)
  part_min_kept_share: 0.25
  # rays within this angle of a ray on which an earlier pass saw a position present look at the same
  # side of it: only evidence along them compares the passes (deg, 1 .. 90)
  part_max_angle_deg: 30.0
  # a support of a footprint position judged at a depth tolerance wider than this (far away: the
  # side of the book beside a removed one lies within it) is coarse: it does not cancel the frames
  # that saw the position gone; instead the position needs part_gone_per_coarse_support such frames
  # per coarse support of the pass (0: every support counts in full) (m, 0 .. 1)
  part_coarse_support_tolerance: 0.055
  # frames of the pass that must see a position gone per frame that saw it coarsely present, for it
  # to count in a part (frames, 0 .. 1000)
  part_gone_per_coarse_support: 4
  # a part is decided once its instance has been out of view this long (or the pass ended), on all
  # the evidence of the visit: the rays that show it present after all often come later, from the
  # side (s, 0 .. 3600)
  part_decision_delay_s: 1.0
  # when a visit to an instance is over (out of view part_decision_delay_s; not cut short by the end
  # of the input), the instance is reported removed at this P(absent) if every frame of its absent
  # episode, at least part_min_gone_frames of them (doubled after each RETURNED), saw it gone over
  # min_coverage of its footprint: a visit of two or three frames (a cup passed at the edge of the
  # view) never reaches removed_confidence (0: off) (0 .. 1)
  visit_end_confidence: 0.8
  # depth tolerance in sigmas of the sensor noise sigma(d) = depth_noise_base +
  # depth_noise_quadratic * d^2 (0 .. 100)
  depth_noise_sigmas: 2.5
  # the depth sensor's noise sigma at zero range; set it and depth_noise_quadratic to the rig's
  # sensor (a tolerance too tight for it reads a surface's spread as seen through) (m, 0 .. 0.1)
  depth_noise_base: 0.001
  # growth of the depth sensor's noise sigma with the square of the range (m/m^2, 0 .. 0.1)
  depth_noise_quadratic: 0.0025
  # pose error between passes added to every depth tolerance (m, 0 .. 1)
  registration_tolerance: 0.015
  # lowest ARKit depth confidence used as evidence: 0 low, 1 medium, 2 high (high, as the map: an
  # instance is removed only on depth as trusted as the depth that mapped it) (0 .. 2)
  evidence_min_confidence: 2
  # voxels nearer than this give no evidence (m, 0 .. 100)
  evidence_min_range: 0.1
  # voxels farther than this give no evidence (m, 0 .. 100)
  evidence_max_range: 5.0
  # pixel radius searched for the instance's class (segmenter masks bleed 1-2 px) (px, 0 .. 8)
  mask_bleed_px: 1
  # another class's surface at a voxel contradicts the instance only where the depth tolerance is at
  # most this (3.8 m away with the defaults): farther, the wall or shelf a few centimetres behind an
  # object is within the tolerance too (m, 0 .. 1)
  other_class_max_tolerance: 0.12
  # another class's surface in front of a voxel by more than this share of the depth tolerance
  # occludes it rather than contradicting it: where an object stood, what is seen is what was behind
  # or under it (1: the whole tolerance, as support) (0 .. 1)
  other_class_front_share: 0.3
  # another class's surface at a voxel whose pixel neighbourhood also holds pixels clearly in front
  # of it, at least this many per pixel of that class, occludes it rather than contradicting it: it
  # lies at an occluder's edge, where mixed pixels and the occluder's bleeding mask put its depth
  # and label at the voxel (0: off) (0 .. 100)
  other_class_edge_share: 0.5
  # a voxel whose pixels of the instance's class lie on average more than this behind it sees the
  # layer under or behind the instance within the depth tolerance (the next book of a stack under
  # the one taken): when more than support_behind_share of a frame's supported voxels are so, they
  # count as seen through (0: off) (m, 0 .. 1)
  support_behind_shift: 0.015
  # or this many sigmas of the depth noise at the voxel, where that is more: a noisier sensor's
  # systematic depth error is not averaged away over a few pixels (0 .. 100)
  support_behind_sigmas: 1.0
  # share of a frame's supported voxels that must lie so far behind for the frame to show the layer
  # below; fewer are mixed pixels and noise along the instance's edges (0 .. 1)
  support_behind_share: 0.5

# LCM transport: where frames come from and results go
lcm:
  # LCM URL frames and queries are received from (udpm://, file://LOG?mode=r, memq://)
  input_url: "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=8388608"
  # LCM URL events, status and instance lists are published to
  output_url: "udpm://239.255.76.67:7667?ttl=0"
  # channel of incoming rgbd_frame_t messages
  frames_channel: CHANGEMON_FRAMES
  # channel change_event_t messages are published on
  events_channel: CHANGEMON_EVENTS
  # channel status_t messages are published on
  status_channel: CHANGEMON_STATUS
  # channel instance_list_t messages are published on
  instances_channel: CHANGEMON_INSTANCES
  # channel of incoming query_t messages (each answered with an instance list)
  query_channel: CHANGEMON_QUERY

# The daemon's frame queue and periodic messages
service:
  # frames waiting for integration; a frame arriving at a full queue is dropped (and counted)
  # (frames, 1 .. 10000)
  queue_capacity: 128
  # time between status messages (s, 0.01 .. 3600)
  status_period_s: 1.0
  # time between unsolicited instance lists (a query is answered at once) (s, 0.1 .. 86400)
  instances_period_s: 10.0
  # on shutdown, time the queued frames may take to be integrated before the rest are dropped
  # (s, 0 .. 600)
  drain_timeout_s: 5.0
  # the end of a file:// input ends the pass: the parts of instances still in view and the k-NN
  # session are decided then (a stop never does); false for a log that is one piece of a longer
  # recording, continued by the next run on the same state (true or false)
  input_end_ends_pass: true

# Persistent state, so instances and event numbers survive restarts
state:
  # directory holding the persistent state (map, instances, event counter)
  directory: /var/lib/changemon
  # time between state snapshots (also written on shutdown) (s, 0.1 .. 86400)
  snapshot_period_s: 60.0
  # snapshots kept; older ones are deleted once a new one is complete (1 .. 100)
  keep_generations: 2

# Log output (stderr, optionally a rotating file)
logging:
  # lowest level logged (one of: trace, debug, info, warn, error)
  level: info
  # rotating log file, in addition to stderr; empty: none
  file: ""
  # size of a log file before it rotates (MiB, 1 .. 10000)
  file_max_mb: 10
  # rotated log files kept (files, 1 .. 100)
  file_count: 3
  # log one readable line per change event (true or false)
  event_lines: true
