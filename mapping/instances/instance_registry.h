#pragma once
// The map's object instances: one record per union-find root, with its voxel footprint (the
// octree keys currently labelled with it, kept incrementally as voxels are relabelled), point
// counts, a reservoir sample of its points, when and in which session it was seen, and its
// state. Also holds the category table (class ids of the octree) and the union-find with its
// cannot-links, so writeTo()/readFrom() carry everything of the map except the octree itself.
//
// Confirmation rule (documented for the config too): an instance stays tentative until
//   (a) its points, counted as the paper's 5000-sample frames would have counted them, reach
//       n_discard: each frame adds  segment_points * 5000 / pixels_used_in_frame,
//       so at n_sample 5000 this is exactly the paper's rule and at n_sample 0 (every pixel,
//       ~30k-49k used) n_discard is in effect scaled by pixels_used / 5000; and
//   (b) it was seen in at least min_frames frames.
// Default n_discard is 100, not the paper's 1000: the paper's objects were whole-room scans
// where an object collects 10^4 sampled points; a 300-frame pass over a small object here
// collects 10^2 to 10^3, and about half of what falls in its box (the box grown by a voxel
// also holds the support under it; masks are eroded, missed or split). 100 points over at least
// min_frames 6 frames still rejects the segmenter's one-frame spurious blobs, and the fragments
// a split or bled mask starts, which the segmenter repeats for a few frames at most (6 rather
// than 5: 4 fewer split objects on the benchmark's default scenes, see the README).
// Or, with less evidence, when the segmenter finds the object consistently where the map
// expects it: at least consistent_points_share * n_discard points over min_frames frames, and
// found (segment associated) in at least consistent_frames_share of the frames that showed it
// (its rendered footprint on labelled pixels of a frame with a segment of its class, see
// recordInView). A small object (a phone, a thin spine: a few points a frame, a quarter of its
// pixels lost to eroded or missed masks) collects 50-100 points in a pass; the fragments that
// collect as many (a split mask's piece, a neighbour's bleed) are found in a fifth of the
// frames that show them, the rest of the time their pixels belong to their object's segment.
// Defaults 0.7 and 0.5: on the benchmark's default scenes 0.5 and 0.3 found as many objects,
// but on the heavy-noise scenes confirmed more fragments that later read as removed.
// Or, found as consistently, with fresh_points_share * n_discard points when earlier sessions
// saw its place empty (mapping/core/fresh_space.h; LabelledMap asks the view history, since the
// registry holds none): fragments lie on or beside objects that earlier passes saw there, so a
// place they saw empty and the segmenter's consistent masks are evidence the points need not
// repeat (random-default's phone 155, put on a shelf: 59 points in the 6 frames that found it).
// Or, found as consistently, at the end of the pass that last saw it (confirmApartAtPassEnd):
// seen in apart_frames frames with apart_points_share * n_discard points, and lying apart from
// the confirmed instances of its class (at most apart_max_inside of its voxels inside any one's
// box). A pass that sweeps a shelf shows a thin book in 4-6 frames with a few points each, too
// few for the rules above. The fragments that collect as many lie inside the box of their
// object's instance, which the rest of the pass confirmed; asked during the pass, before that
// instance is confirmed, a fragment lies apart too (session 34's route, README "Instances").
// The box leaves out the confirmed instance's stray voxels, those with no other of its voxels
// within apart_stray_voxels: one stray label vote 12 cm off a book's spine stretched its box
// over the two books beside it and kept the removed one's instance tentative (dense_shelf
// book 42, README "Instances", session 40).
// A large object the pass showed briefly (a chair passed in 3 frames: some 300 points a frame)
// collects in fewer frames what a thin book does in a pass: apart_large_frames frames with
// apart_large_points_share * n_discard points confirm it too. A wrong class found consistently
// (the error min_frames guards against) collects fewer: a phantom "laptop" of 84 voxels, 380
// points over 3 frames, in the validation scenes (README "Instances", session 40).
// Only confirmed instances (state != tentative) are monitored and reported.

// OcTreeKey.h uses uint16_t and std::vector without including their headers.
#include <cstddef>
#include <cstdint>
#include <vector>

#include <octomap/OcTreeKey.h>

#include <Eigen/Core>
#include <cstdint>
#include <istream>
#include <map>
#include <ostream>
#include <string>
#include <unordered_map>
#include <vector>

#include "mapping/core/box_grid_index.h"
#include "mapping/instances/instance_info.h"
#include "mapping/instances/instance_union_find.h"
#include "mapping/instances/point_reservoir.h"

namespace changemon {

struct CategoryInfo {
  std::string name;
  bool is_thing = false;
};

struct RegistryParams {
  double n_discard = 100;       // sample-equivalent points before confirmation (see above)
  int min_frames = 6;           // frames seen before confirmation
  uint32_t sample_size = 2000;  // reservoir capacity per instance
  // Confirmation on consistent evidence (see above); consistent_frames_share 0 disables it.
  double consistent_points_share = 0.7;
  double consistent_frames_share = 0.5;
  // Confirmation on consistent evidence in a place earlier sessions saw empty (see above); 0
  // disables it, and so does consistent_frames_share 0.
  double fresh_points_share = 0.5;
  // Confirmation at the end of a pass of an instance lying apart (see above); apart_points_share
  // 0 disables it, and so does consistent_frames_share 0.
  int apart_frames = 4;
  double apart_points_share = 0.4;
  double apart_max_inside = 0.7;
  int apart_stray_voxels = 4;  // 0: the exact box
  // ... or seen in fewer frames with many points (see above); apart_large_points_share 0
  // disables this part.
  int apart_large_frames = 3;
  double apart_large_points_share = 5.0;
};

// Packs an octree key into one integer (hash-map key, sort key).
inline uint64_t packKey(const octomap::OcTreeKey& k) {
  return uint64_t(k[0]) | (uint64_t(k[1]) << 16) | (uint64_t(k[2]) << 32);
}
inline octomap::OcTreeKey unpackKey(uint64_t p) {
  return octomap::OcTreeKey(static_cast<uint16_t>(p), static_cast<uint16_t>(p >> 16),
                            static_cast<uint16_t>(p >> 32));
}

struct InstanceRecord {
  uint32_t id = 0;  // the union-find root
  uint16_t class_id = 0;
  InstanceState state = InstanceState::kTentative;
  std::vector<octomap::OcTreeKey> footprint;  // unordered; see InstanceRegistry::footprint()
  // Key box holding every voxel the footprint ever had: grows with it, never shrinks, so it is
  // a cheap superset for culling (the exact box is bbox()). Empty when lo > hi. Not saved:
  // rebuilt from the footprint on load.
  octomap::OcTreeKey bounds_lo{65535, 65535, 65535}, bounds_hi{0, 0, 0};
  int64_t points_seen = 0;
  double equivalent_points = 0;  // points at the paper's 5000 samples per frame (confirmation)
  int32_t frames_seen = 0;
  int64_t last_frame_index = -1;  // integration counter of the last frame that saw it
  // Frames whose labelled pixels showed its footprint (recordInView); kUnknownFramesInView for
  // a record saved before this was counted (the consistent-evidence rule then stays off).
  int32_t frames_in_view = 0;
  int64_t last_view_frame_index = -1;
  int64_t first_seen_utime = 0, last_seen_utime = 0;
  std::string first_session, last_session;
  PointReservoir sample;

  bool confirmed() const { return state != InstanceState::kTentative; }
  // Returns whether the key box grew.
  bool extendBounds(const octomap::OcTreeKey& k) {
    bool grew = false;
    for (int a = 0; a < 3; ++a) {
      if (k[a] < bounds_lo[a]) bounds_lo[a] = k[a], grew = true;
      if (k[a] > bounds_hi[a]) bounds_hi[a] = k[a], grew = true;
    }
    return grew;
  }
};

class InstanceRegistry {
 public:
  explicit InstanceRegistry(double resolution, RegistryParams params = {});

  double resolution() const { return resolution_; }
  const RegistryParams& params() const { return params_; }
  void setParams(const RegistryParams& params) { params_ = params; }

  // --- categories (class id 0 is "unlabelled") ---
  // Id of a category, added on first use; throws when the table would exceed 65535 entries.
  uint16_t categoryId(const std::string& name, bool is_thing);
  int findCategory(const std::string& name) const;  // -1 if unknown
  const CategoryInfo& category(uint16_t id) const { return categories_.at(id); }
  size_t categoryCount() const { return categories_.size(); }

  // --- ids ---
  uint32_t find(uint32_t id) { return uf_.find(id); }
  uint32_t root(uint32_t id) const { return uf_.root(id); }
  const InstanceUnionFind& unionFind() const { return uf_; }
  bool cannotLink(uint32_t a, uint32_t b) const { return uf_.cannotLink(a, b); }
  bool addCannotLink(uint32_t a, uint32_t b) { return uf_.addCannotLink(a, b); }
  // A new tentative instance with the next id.
  uint32_t createInstance(uint16_t class_id, int64_t utime, const std::string& session);
  // Unites the instances of a and b unless cannot-linked (returns the surviving, older root,
  // or 0 when refused); the absorbed record's footprint, counts and sample move to the root.
  uint32_t merge(uint32_t a, uint32_t b, int64_t utime);
  // Moves the voxels `keys` of instance `id` (those it owns) to a new instance with the next id,
  // cannot-linked with it and with every instance it is cannot-linked with: an object that left
  // while the instance also held its neighbour (two books under one instance, one of them taken
  // away) becomes an instance of its own. The new record has the class, state, first and last
  // sightings and frame count of the old one, a share of its point counts by voxels, and the sample
  // points in the moved voxels. Returns the new id, or 0 (nothing changed) when `id` is no instance
  // or owns none of `keys`, or owns nothing else.
  uint32_t splitOff(uint32_t id, const std::vector<octomap::OcTreeKey>& keys);

  // --- footprint ---
  uint32_t instanceAt(const octomap::OcTreeKey& key) const;      // root owning the voxel, 0 if none
  void assignVoxel(const octomap::OcTreeKey& key, uint32_t id);  // id 0 releases the voxel
  size_t footprintVoxels() const { return voxel_owner_.size(); }

  // --- observations ---
  // The instance's footprint was in view on labelled pixels of a frame with a segment of its
  // class (whether or not a segment was associated with it); each frame_index counts once.
  void recordInView(uint32_t id, int64_t frame_index);
  static constexpr int32_t kUnknownFramesInView = 1 << 30;
  // One frame's observation of an instance; frames_seen counts each frame_index once.
  void recordObservation(uint32_t id, int64_t frame_index, int64_t points, double equivalent_points,
                         int64_t utime, const std::string& session);
  PointReservoir* sampleOf(uint32_t id);
  // Forgets tentative instances no frame has seen for more than max_idle_frames integrated
  // frames (spurious detections, fragments that never grew): their records, voxels and
  // cannot-links go, so a long-running map does not accumulate them. Ids are not reused.
  // Returns how many went.
  size_t discardStaleTentative(int64_t frame_index, int64_t max_idle_frames);
  // For the detection loop's decisions, and LabelledMap's fresh-space confirmation.
  void setState(uint32_t id, InstanceState state);
  // A tentative instance that the fresh-space rule confirms if earlier sessions saw its place
  // empty (see above; the caller asks the view history and then sets the state).
  bool awaitsFreshSpace(uint32_t id) const;
  // The end of a pass (LabelledMap calls it when a frame of the same rig with another session
  // arrives, and changemon map at the end of its input): confirms the tentative instances last seen
  // in `session` that lie apart (see above), judged against the instances confirmed before it, so
  // the order they are asked in does not matter. Returns their ids, ascending.
  std::vector<uint32_t> confirmApartAtPassEnd(const std::string& session);
  // Of the instance's voxels, the largest share inside the footprint box (stray voxels left
  // out, see above) of one other confirmed instance of its class (0 when none is near).
  double largestShareInConfirmedBox(uint32_t id);

  // --- reading ---
  const InstanceRecord* instance(uint32_t id) const;  // resolves id to its root; null if none
  const std::map<uint32_t, InstanceRecord>& records() const { return records_; }  // by root id
  // The roots whose key box (bounds_lo/hi, outer voxel faces) meets `region` (world, m),
  // ascending: a grid index kept in step with the records, so a frame's culls cost the
  // instances around its view, not all of them (mapping/core/box_grid_index.h).
  void rootsNear(const Eigen::AlignedBox3d& region, std::vector<uint32_t>* roots);
  // World box of a record's key box (empty for a record without voxels).
  Eigen::AlignedBox3d keyBoundsBox(const InstanceRecord& r) const;
  // Records erased so far (merged into another, or discarded): a reader holding ids checks
  // its ids only when this changed.
  uint64_t recordsErased() const { return records_erased_; }
  // Footprint box (outer voxel faces); false when the footprint is empty.
  bool bbox(uint32_t id, Eigen::Vector3d* min, Eigen::Vector3d* max) const;
  Eigen::Vector3d voxelCenter(const octomap::OcTreeKey& key) const;
  // The voxel holding a world point (false outside the key range), as the map computes it.
  bool keyOf(const Eigen::Vector3d& p, octomap::OcTreeKey* key) const;
  InstanceInfo info(uint32_t id) const;
  std::vector<InstanceInfo> infos(bool confirmed_only) const;  // ascending id
  size_t confirmedCount() const;

  // Serialization of everything but the octree (categories, union-find with cannot-links and
  // merge history and next id, records with footprints and samples). readFrom throws
  // std::runtime_error naming the broken part; it drops the cannot-links of discarded
  // instances that a state saved before discards dropped them still holds.
  void writeTo(std::ostream& os) const;
  static InstanceRegistry readFrom(std::istream& is);

 private:
  InstanceRecord* mutableRecord(uint32_t id);
  void maybeConfirm(InstanceRecord& r) const;
  // The footprint's exact box in keys (inclusive); false when it is empty.
  static bool footprintKeyBox(const InstanceRecord& r, octomap::OcTreeKey* lo,
                              octomap::OcTreeKey* hi);
  // The same without its stray voxels: those with no other voxel of the instance within
  // `radius` keys (Chebyshev). False when every voxel is stray.
  bool coreKeyBox(const InstanceRecord& r, int radius, octomap::OcTreeKey* lo,
                  octomap::OcTreeKey* hi) const;
  // Whether the instance `root` owns a voxel other than `key` within `radius` keys of it.
  bool ownsVoxelNear(const octomap::OcTreeKey& key, uint32_t root, int radius) const;
  // Found (a segment associated) in consistent_frames_share of the frames that showed it.
  bool foundConsistently(const InstanceRecord& r) const;
  // Tentative, seen in min_frames frames with points_share * n_discard points, and found
  // consistently: what each rule that confirms on less than n_discard asks first.
  bool consistentWith(const InstanceRecord& r, int min_frames, double points_share) const;

  struct Slot {
    uint32_t root = 0;
    uint32_t pos = 0;  // index in the owner's footprint vector
  };
  void removeFromFootprint(uint64_t packed, const Slot& slot);
  // The index follows the records lazily: ids whose key box grew or whose record went are
  // noted here and brought up to date by the next rootsNear.
  void syncIndex();

  double resolution_;
  RegistryParams params_;
  std::vector<CategoryInfo> categories_;
  InstanceUnionFind uf_;
  std::map<uint32_t, InstanceRecord> records_;
  std::unordered_map<uint64_t, Slot> voxel_owner_;  // packKey -> owner
  BoxGridIndex index_;                              // roots by key box (not saved: rebuilt)
  std::vector<uint32_t> index_stale_;               // roots to bring up to date in index_
  std::vector<int64_t> index_ids_;                  // scratch of rootsNear
  uint64_t records_erased_ = 0;
};

}  // namespace changemon
