#pragma once
// Frame integration into the labelled map: back-projection, per-voxel de-duplication, instance
// association with persistent union-find ids, one octree update per voxel, the instance
// registry's bookkeeping and the view history (free space), in that order, once per frame.
//
// Hot path (no ray casting): valid pixels (confidence >= min_confidence, depth within
// [min_range, max_range]; with n_sample > 0 that many drawn with replacement by a generator
// seeded from the frame's rig, seq and utime, so replays repeat) become world points and keys;
// one radix sort of (Morton code, segment) gives the unique voxels in tree order, each voxel's
// majority segment and each segment's voxels; the octree is then updated in one descent that
// reuses the shared path between consecutive voxels.
//
// A thing pixel on the seam between two same-class masks (label_seam.h: books in a row, one
// mask bleeding onto the next) keeps its segment for association and the instance's counts
// but casts no vote on its voxel's label: sampled sparsely, a seam voxel often holds one or
// two points, and a bleeding neighbour's point then relabels it, frame after frame, until that
// neighbour's instance covers the book beside it.
//
// Association (segment_association.cpp), per monitored thing segment with at least
// association_min_voxels voxels, largest first, against the map as it was before the frame:
//  1. up to association_max_samples of its voxels are looked up along the camera ray within
//     d_merge; a same-class instance owning such a voxel gets a hit;
//  2. greedy one-to-one matching, largest share first: a segment takes an instance holding at
//     least association_min_overlap of its samples (and 3), unless the frame shows that
//     instance almost entirely elsewhere (the rendered veto: the segment met a strip of a
//     neighbour's instance); 2b, a fallback to an instance beside it almost everywhere; 2c, the
//     rendered match (rendered_overlap.h, panoptic_mapping's overlap test): an unclaimed
//     instance most of whose visible voxels project into the segment's pixels, since sparse
//     samples of a small or young object rarely touch its few voxels;
//  3. a segment still unmatched with association_fragment_overlap of its samples on one
//     instance (mostly one another segment claimed) is a piece of a split mask: it joins that
//     instance without a cannot-link;
//  4. a matched segment that also holds association_bridge_overlap of its samples on another
//     unclaimed instance unites the two; 4b, two instances whose rendered views both lie almost
//     all in the segment are united (a chair's seat and back seen first from different sides);
//     unions keep the older id as root and are recorded, and cannot-links refuse them;
//  5. the rest start new tentative instances, and the instances of the frame's segments are
//     cannot-linked pairwise, so two objects seen side by side in one frame never merge later.
// Every instance the rendering shows on labelled pixels counts the frame as one that showed it
// (InstanceRegistry::recordInView), for confirmation on consistent evidence.
//
// For diagnosis only, an association oracle (setAssociationOracle) replaces steps 1-5: an
// outside source names the object each segment shows, and the map keeps one instance per name.
// Everything else (voxel votes, confirmation, the detector) runs as always, so a map built with
// the ground truth as oracle says how far the association is what limits the map.
// Also for diagnosis, an association audit (setAssociationAudit) leaves steps 1-5 as they are
// and judges each segment's outcome by such names before step 5 (AssociationAudit). This is
// the tracking view of the map: which claims were right or wrong, and why each new instance
// was started while its object already had one.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <istream>
#include <map>
#include <memory>
#include <ostream>
#include <unordered_map>
#include <vector>

#include "mapping/core/frame.h"
#include "mapping/core/mapping_config.h"
#include "mapping/core/view_history.h"
#include "mapping/instances/instance_registry.h"
#include "mapping/integration/rendered_overlap.h"
#include "mapping/integration/segment_owners.h"
#include "mapping/octree/labelled_octree.h"
#include "mapping/registration/session_aligner.h"

namespace changemon {

struct IntegrationTiming {
  int64_t backproject_us = 0;  // pixel selection, back-projection, keys
  int64_t dedup_us = 0;        // radix sort and per-voxel runs
  int64_t associate_us = 0;    // segment -> instance
  int64_t tree_us = 0;         // octree update
  int64_t registry_us = 0;     // footprints, counts, samples
  int64_t views_us = 0;        // view history
  int64_t total_us = 0;
};

struct IntegrationResult {
  int64_t points = 0;  // pixels used
  size_t unique_voxels = 0;
  int segments_associated = 0;
  size_t tentative_discarded = 0;  // stale tentative instances forgotten with this frame
  int new_instances = 0;
  int merges = 0;
  size_t confirmed_at_pass_end = 0;  // instances the end of the previous pass confirmed
  size_t label_changes = 0;
  bool keyframe = false;
  IntegrationTiming timing;
};

// One used pixel of the last frame, in the world.
struct FramePoint {
  Eigen::Vector3f position;
  int16_t segment = -1;  // index into the frame's segments, -1 unlabelled
};

// Names the object a monitored segment shows: a key >= 0 (segments with one key are one object,
// in any frame) or -1 (none: the segment starts an instance of its own). Given the frame, the
// segment's index in frame.segments and the centres of its voxels in this frame.
using AssociationOracle = std::function<int64_t(const DecodedFrame& frame, size_t segment,
                                                const std::vector<Eigen::Vector3d>& voxel_centres)>;

// What the association of steps 1-4b did with each monitored segment, judged by an oracle's
// names (setAssociationAudit). A segment's object is the name of its voxels; an instance is
// named by its footprint, and is "its object's instance" when that name is the segment's.
// Only instances the frame shows on labelled pixels (rendered_overlap.h) count as in view.
// Each segment the association takes up (round.order) falls in exactly one count.
struct AssociationAudit {
  int64_t unnamed = 0;                    // the names give the segment no object
  int64_t joined_own = 0;                 // joined its object's instance (or piece of a split mask)
  int64_t joined_other_own_in_view = 0;   // joined another instance while its own was in view
  int64_t joined_other_none_in_view = 0;  // joined another instance; none of its object in view
  int64_t sat_out = 0;                    // an ambiguous claim: joined and started nothing
  int64_t new_none_in_view = 0;           // starts an instance; none of its object in view
  // Starts an instance while its object's instance is in view, because:
  int64_t new_own_taken_by_same = 0;   // a segment of the same object took it (a split mask)
  int64_t new_own_taken_by_other = 0;  // a segment of another object took it
  int64_t new_own_vetoed = 0;          // its vote for it met the rendered veto
  int64_t new_own_unmatched = 0;       // its votes and its view fell short of every step
};

class LabelledMap {
 public:
  explicit LabelledMap(const MappingConfig& config);
  // Restores a saved map (tree and registry must have the config's resolution).
  LabelledMap(const MappingConfig& config, std::unique_ptr<LabelledOcTree> tree,
              InstanceRegistry registry, ViewHistory views);

  IntegrationResult integrate(const DecodedFrame& frame);
  // Ends the passes being integrated (one per rig; a restored map not yet given a frame: the pass
  // it was saved in): confirms the instances they showed briefly that lie apart
  // (InstanceRegistry::confirmApartAtPassEnd). integrate() ends a rig's pass
  // when a frame of that rig with another session arrives; an offline run calls this at the end
  // of its input. Asking again confirms nothing the pass's frames since did not earn. Returns
  // the ids it confirmed, ascending.
  std::vector<uint32_t> finishPass();
  // The instances pass ends confirmed (finishPass(), or integrate() at a pass's first frame)
  // since the last call, ascending, and forgets them. They were not seen by the frame that
  // confirmed them, so the detection loop, which otherwise learns of instances from the frame's
  // segments, takes them here to start monitoring them.
  std::vector<uint32_t> takeConfirmedAtPassEnd();
  // Splits the voxels `keys` off instance `id` into a new instance (InstanceRegistry::splitOff),
  // relabelling them in the tree too. Returns the new id, 0 when nothing was split.
  uint32_t splitInstance(uint32_t id, const std::vector<octomap::OcTreeKey>& keys);
  // Corrects the frame's pose for its pass's registration error against the map as it is
  // (SessionAligner). Call before integrate() and before anything else uses the pose.
  AlignmentStep alignToMap(DecodedFrame* frame) { return aligner_.align(frame, *tree_); }
  const SessionAligner& aligner() const { return aligner_; }
  SessionAligner& aligner() { return aligner_; }
  // Diagnosis only (`changemon map|compare --association-oracle`): from the next frame on, each
  // monitored segment joins the instance of its oracle key (the first segment with a key starts
  // it), and nothing associates or unites by overlap. Segments of one frame are
  // cannot-linked as always. A part split off later (splitInstance) stands for no key: its
  // key's segments keep joining the first instance. The key-to-instance table is not saved.
  void setAssociationOracle(AssociationOracle oracle) { oracle_ = std::move(oracle); }
  // Diagnosis only (`changemon map --association-audit`): from the next frame on, counts what
  // the association does with each monitored segment against `names` (AssociationAudit). The
  // map itself is unchanged. Not with an oracle: its association is right by definition.
  void setAssociationAudit(AssociationOracle names) { audit_names_ = std::move(names); }
  const AssociationAudit& associationAudit() const { return audit_; }

  LabelledOcTree& tree() { return *tree_; }
  const LabelledOcTree& tree() const { return *tree_; }
  InstanceRegistry& registry() { return registry_; }
  const InstanceRegistry& registry() const { return registry_; }
  ViewHistory& viewHistory() { return views_; }
  const ViewHistory& viewHistory() const { return views_; }
  const MappingConfig& config() const { return config_; }
  int64_t framesIntegrated() const { return frames_; }
  // A restored map continues the count (mapping/io/map_state.cpp), so frame indices stay ordered.
  void restoreFramesIntegrated(int64_t frames) { frames_ = frames; }

  // The last integrated frame: its used points and, per segment, the instance root it was
  // associated with (0 = none). For evaluation and the detection loop.
  const std::vector<FramePoint>& lastPoints() const { return points_; }
  const std::vector<uint32_t>& lastSegmentInstances() const { return segment_instance_; }
  // Per segment, the instance it shows: its association, or for a monitored thing segment too
  // small to associate, the instance most of its pixels fall in (segment_owners.h). For the
  // detector's evidence; the map itself uses only the association.
  const std::vector<uint32_t>& lastSegmentOwners() const { return segment_owner_; }

  // The view-history parameters a MappingConfig implies.
  static ViewHistoryParams viewHistoryParams(const MappingConfig& config);
  static RegistryParams registryParams(const MappingConfig& config);
  static SessionAlignerParams alignerParams(const MappingConfig& config);
  static SegmentOwnerParams segmentOwnerParams(const MappingConfig& config);
  static RenderedOverlapParams renderedOverlapParams(const MappingConfig& config);

 private:
  void selectPixels(const DecodedFrame& frame);
  void backProject(const DecodedFrame& frame);
  void sortAndGroup(const DecodedFrame& frame);
  // Segment -> instance association (segment_association.cpp): the steps below, in order.
  struct AssociationVote {
    uint32_t segment, root;
    int hits;             // sampled segment voxels with the instance along the ray
    double share;         // hits / sampled voxels
    double around_share;  // share with the instance anywhere in the voxel's 26-neighbourhood
  };
  struct AssociationRound {
    std::vector<uint32_t> order;         // the segments to associate, largest first
    std::vector<AssociationVote> votes;  // largest overlap first
    std::vector<uint32_t> claimed;       // instances a segment of this frame took
    std::vector<uint8_t> fragment;       // per segment: joined as a piece of a split mask
    std::vector<uint8_t> abstain;        // per segment: ambiguous, sits this frame out
    bool isClaimed(uint32_t root) const;
  };
  void associate(const DecodedFrame& frame, IntegrationResult* result);
  void selectSegments(const DecodedFrame& frame, AssociationRound* round);
  void voteAlongRays(const DecodedFrame& frame, AssociationRound* round);  // step 1
  void renderInstancesInView(const DecodedFrame& frame, const AssociationRound& round);
  void claimByVoxels(AssociationRound* round);     // steps 2 and 2b
  void abstainAmbiguous(AssociationRound* round);  // step 2x
  void claimByView(AssociationRound* round);       // step 2c
  void joinSplitPieces(AssociationRound* round);   // step 3
  void uniteBridged(const DecodedFrame& frame, AssociationRound* round,
                    IntegrationResult* result);  // step 4
  void uniteByView(const DecodedFrame& frame, AssociationRound* round,
                   IntegrationResult* result);  // step 4b
  void createAndCannotLink(const DecodedFrame& frame, const AssociationRound& round,
                           IntegrationResult* result);  // step 5
  // The distinct roots of class_id owning the voxel `key` or one of its 26 neighbours.
  void ownersAround(const octomap::OcTreeKey& key, uint16_t class_id,
                    std::vector<uint32_t>* owners) const;
  // Step 6, after the frame's labels are in the footprints (integrate()).
  void uniteTouchingFragments(const DecodedFrame& frame, IntegrationResult* result);
  void associateByOracle(const DecodedFrame& frame, const AssociationRound& round,
                         IntegrationResult* result);  // instead of 1-5, see setAssociationOracle
  void auditAssociation(const DecodedFrame& frame, const AssociationRound& round);  // see above
  // The centres of the segment's voxels in this frame (what an oracle or an audit names).
  void segmentVoxelCentres(size_t segment, std::vector<Eigen::Vector3d>* centres) const;
  bool withinReach(size_t segment, uint32_t root) const;
  bool seenElsewhere(uint32_t segment, uint32_t root) const;
  int viewHits(uint32_t root, int16_t segment, int* visible) const;
  // The fresh-space rule (instance_registry.h) for the instances this frame saw, asked of the
  // view history before the frame joins it.
  void confirmOnFreshSpace(const DecodedFrame& frame);

  MappingConfig config_;
  std::unique_ptr<LabelledOcTree> tree_;
  InstanceRegistry registry_;
  ViewHistory views_;
  SessionAligner aligner_;
  SegmentOwnerParams owner_params_;
  RenderedOverlapParams render_params_;
  int64_t frames_ = 0;
  // Per rig, the session of its frames being integrated. A restored map's first rig starts in
  // the session its newest instance was last seen in (a saved map holds no rig per instance).
  std::map<std::string, std::string> pass_of_rig_;
  std::string& passOf(const std::string& rig);  // pass_of_rig_'s entry, added if new
  // The pass a restored map was in: the session its newest instance was last seen in (none for
  // a new map).
  std::string restoredPass() const;
  AssociationOracle oracle_;
  std::unordered_map<int64_t, uint32_t> oracle_instances_;  // oracle key -> first instance id
  AssociationOracle audit_names_;
  AssociationAudit audit_;

  // Per-frame scratch, kept to avoid allocations.
  std::vector<float> ray_x_, ray_y_;  // (u - cx) / fx, (v - cy) / fy
  CameraIntrinsics ray_camera_;
  std::vector<uint32_t> pixels_;  // used pixel indices
  std::vector<uint32_t> valid_;   // valid pixel indices (sampling)
  std::vector<FramePoint> points_;
  std::vector<uint64_t> codes_, codes_tmp_;  // (morton << 16) | (segment + 1)
  std::vector<VoxelObservation> voxels_;
  std::vector<int16_t> voxel_segment_;                 // majority segment per unique voxel
  std::vector<std::vector<uint32_t>> segment_voxels_;  // unique voxel indices per segment
  std::vector<Eigen::AlignedBox3d> segment_reach_;     // its voxels' box grown by d_merge
  std::vector<int64_t> segment_points_;
  std::vector<uint16_t> segment_class_;
  std::vector<uint8_t> segment_monitored_;  // monitored thing segments, sampled or not
  std::vector<uint32_t> segment_instance_;
  std::vector<uint32_t> confirmed_at_pass_end_;  // not yet taken (takeConfirmedAtPassEnd)
  std::vector<uint32_t> segment_owner_;
  std::vector<LabelChange> changes_;
  std::vector<RenderedOverlap> rendered_;
  std::vector<uint32_t> render_candidates_;  // roots near the view (InstanceRegistry::rootsNear)
};

}  // namespace changemon
