// LabelledMap's association of a frame's monitored segments with the map's instances (the
// online form of the paper's label merge): a step a function, run in order by associate().
// Steps 1-5 see the footprints as they were before this frame: its own voxels join the tree
// and the registry only after association (labelled_map.cpp), and step 6 runs after that.
// The unions of steps 4 and 4b take effect at once, so the steps after them see the united
// instance.
#include "mapping/integration/labelled_map.h"
#include "mapping/integration/rendered_overlap.h"

#include <algorithm>
#include <cmath>

namespace changemon {

bool LabelledMap::AssociationRound::isClaimed(uint32_t root) const {
  return std::find(claimed.begin(), claimed.end(), root) != claimed.end();
}

void LabelledMap::associate(const DecodedFrame& frame, IntegrationResult* result) {
  AssociationRound round;
  selectSegments(frame, &round);
  voteAlongRays(frame, &round);
  renderInstancesInView(frame, round);
  if (oracle_) {
    associateByOracle(frame, round, result);
    return;
  }
  claimByVoxels(&round);
  abstainAmbiguous(&round);
  claimByView(&round);
  joinSplitPieces(&round);
  uniteBridged(frame, &round, result);
  uniteByView(frame, &round, result);
  if (audit_names_) auditAssociation(frame, round);
  createAndCannotLink(frame, round, result);
}

void LabelledMap::selectSegments(const DecodedFrame& frame, AssociationRound* round) {
  const size_t n_seg = frame.segments.size();
  segment_class_.assign(n_seg, 0);
  segment_monitored_.assign(n_seg, 0);
  segment_instance_.assign(n_seg, 0);
  std::vector<uint32_t>& order = round->order;
  for (size_t s = 0; s < n_seg; ++s) {
    const Segment& seg = frame.segments[s];
    // Also for segments without sampled points: the owner lookup wants every monitored one.
    const bool monitored =
        seg.is_thing &&
        std::find(config_.monitored_categories.begin(), config_.monitored_categories.end(),
                  seg.category) != config_.monitored_categories.end();
    segment_monitored_[s] = monitored ? 1 : 0;
    if (segment_points_[s] == 0 || seg.category.empty()) continue;
    segment_class_[s] = registry_.categoryId(seg.category, seg.is_thing);
    if (monitored && int(segment_voxels_[s].size()) >= config_.association_min_voxels)
      order.push_back(uint32_t(s));
  }
  // Largest segments first: they carry the most reliable overlap.
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    return segment_voxels_[a].size() > segment_voxels_[b].size();
  });
  // Where each segment's points are, grown by d_merge: the matches by view below (steps 2c, 4b)
  // take only instances there. A segment's pixels can show a far instance where its own points
  // are not: a small mask on a chair's edge, whose mixed pixels carry the depth of the books on
  // a shelf a metre behind, holds all of those books' few visible voxels in its pixels.
  segment_reach_.assign(n_seg, Eigen::AlignedBox3d());
  // Voxel centres grown by half a voxel (outer faces) plus the reach.
  const Eigen::Vector3d grow = Eigen::Vector3d::Constant(
      0.5 * config_.resolution + std::max(config_.d_merge, config_.resolution));
  for (uint32_t s : order) {
    Eigen::AlignedBox3d& box = segment_reach_[s];
    for (uint32_t v : segment_voxels_[s]) box.extend(registry_.voxelCenter(voxels_[v].key));
    if (box.isEmpty()) continue;
    box.min() -= grow;
    box.max() += grow;
  }
}

void LabelledMap::segmentVoxelCentres(size_t segment, std::vector<Eigen::Vector3d>* centres) const {
  centres->clear();
  for (uint32_t v : segment_voxels_[segment])
    centres->push_back(registry_.voxelCenter(voxels_[v].key));
}

// The instance's exact box (from its footprint), not its grow-only key box: that one is
// rebuilt tighter on load, and a decision must not change with a restart.
bool LabelledMap::withinReach(size_t segment, uint32_t root) const {
  Eigen::Vector3d lo, hi;
  return registry_.bbox(root, &lo, &hi) &&
         segment_reach_[segment].intersects(Eigen::AlignedBox3d(lo, hi));
}

void LabelledMap::ownersAround(const octomap::OcTreeKey& key, uint16_t class_id,
                               std::vector<uint32_t>* owners) const {
  owners->clear();
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz) {
        const int x = key[0] + dx, y = key[1] + dy, z = key[2] + dz;
        if (x < 0 || y < 0 || z < 0 || x > 65535 || y > 65535 || z > 65535) continue;
        const uint32_t owner =
            registry_.instanceAt(octomap::OcTreeKey(uint16_t(x), uint16_t(y), uint16_t(z)));
        if (owner == 0 || std::find(owners->begin(), owners->end(), owner) != owners->end())
          continue;
        const InstanceRecord* rec = registry_.instance(owner);
        if (rec && rec->class_id == class_id) owners->push_back(owner);
      }
}

// 1. Overlap of every segment with the map as it was before this frame. A segment voxel
// counts for an instance when the instance owns a voxel within d_merge of it along the
// camera ray: depth noise and mixed pixels scatter a surface along the ray, while the
// neighbour a few centimetres to the side (the next book on the shelf) lies across it, so
// looking along the ray tolerates the one without mistaking the other for the same object.
void LabelledMap::voteAlongRays(const DecodedFrame& frame, AssociationRound* round) {
  const int steps = std::max(1, int(std::lround(config_.d_merge / config_.resolution)));
  const double res = config_.resolution;
  const Eigen::Vector3d eye = frame.world_T_camera.translation();
  std::vector<AssociationVote>& votes = round->votes;
  std::vector<AssociationVote> segment_votes;
  std::vector<uint32_t> owners, around;
  for (uint32_t s : round->order) {
    const auto& vox = segment_voxels_[s];
    const uint16_t cls = segment_class_[s];
    const size_t samples =
        std::min(vox.size(), size_t(std::max(1, config_.association_max_samples)));
    segment_votes.clear();
    for (size_t k = 0; k < samples; ++k) {
      // Evenly strided, deterministic sample of the segment's voxels.
      const octomap::OcTreeKey& key = voxels_[vox[k * vox.size() / samples]].key;
      const Eigen::Vector3d c = registry_.voxelCenter(key);
      const Eigen::Vector3d step = (c - eye).normalized() * res;
      owners.clear();
      for (int t = -steps; t <= steps; ++t) {
        octomap::OcTreeKey along;
        if (!registry_.keyOf(c + double(t) * step, &along)) continue;
        const uint32_t owner = registry_.instanceAt(along);
        if (owner == 0 || std::find(owners.begin(), owners.end(), owner) != owners.end()) continue;
        const InstanceRecord* rec = registry_.instance(owner);
        if (!rec || rec->class_id != cls) continue;
        owners.push_back(owner);
      }
      // Also across the ray, for the fallback below.
      ownersAround(key, cls, &around);
      const auto voteFor = [&](uint32_t owner) -> AssociationVote& {
        auto it = std::find_if(segment_votes.begin(), segment_votes.end(),
                               [&](const AssociationVote& v) { return v.root == owner; });
        if (it != segment_votes.end()) return *it;
        segment_votes.push_back({s, owner, 0, 0.0, 0.0});
        return segment_votes.back();
      };
      for (uint32_t owner : owners) ++voteFor(owner).hits;
      for (uint32_t owner : around) voteFor(owner).around_share += 1.0;
    }
    for (AssociationVote& v : segment_votes) {
      v.share = double(v.hits) / double(samples);
      v.around_share /= double(samples);
      if ((v.hits >= 3 && v.share >= config_.association_min_overlap) ||
          v.around_share >= config_.association_fallback_overlap)
        votes.push_back(v);
    }
  }
  // Largest overlap first, for the greedy matching of step 2.
  std::sort(votes.begin(), votes.end(), [](const AssociationVote& a, const AssociationVote& b) {
    if (a.share != b.share) return a.share > b.share;
    if (a.hits != b.hits) return a.hits > b.hits;
    if (a.segment != b.segment) return a.segment < b.segment;
    return a.root < b.root;
  });
}

// The instances of the segments' classes rendered into this frame (rendered_overlap.h), for
// the veto of step 2 and the matches by view (2c, 4b).
void LabelledMap::renderInstancesInView(const DecodedFrame& frame, const AssociationRound& round) {
  std::vector<uint8_t> wanted_class(registry_.categoryCount(), 0);
  for (uint32_t s : round.order)
    if (segment_class_[s] < wanted_class.size()) wanted_class[segment_class_[s]] = 1;
  if (!round.order.empty()) {
    // Only the instances around the view can show in it (a map of many rooms holds thousands).
    registry_.rootsNear(renderedOverlapRegion(frame, render_params_), &render_candidates_);
    renderedOverlaps(frame, registry_, wanted_class, render_params_, &rendered_,
                     &render_candidates_);
  } else {
    rendered_.clear();
  }
  // Every instance the frame shows on labelled pixels was in view, found or not: the
  // registry's consistent-evidence confirmation compares the frames that found it with these.
  for (size_t k = 0; k < rendered_.size(); ++k)
    if ((k == 0 || rendered_[k].root != rendered_[k - 1].root) &&
        rendered_[k].visible >= render_params_.min_hits)
      registry_.recordInView(rendered_[k].root, frames_);
}

// Of an instance's visible voxels in this frame, how many lie in the segment's pixels; *visible
// is all of them (0 when not in view).
int LabelledMap::viewHits(uint32_t root, int16_t segment, int* visible) const {
  // rendered_ is ordered by root, then segment.
  auto it = std::lower_bound(rendered_.begin(), rendered_.end(), root,
                             [](const RenderedOverlap& r, uint32_t id) { return r.root < id; });
  *visible = it != rendered_.end() && it->root == root ? it->visible : 0;
  for (; it != rendered_.end() && it->root == root; ++it)
    if (it->segment == segment) return it->hits;
  return 0;
}

// The veto of a voxel match: the instance is in view (min_visible voxels) and almost none of
// what the camera sees of it lies in the segment (less than veto_share). The segment's voxels
// met the edge of an instance whose object is elsewhere in the image, typically a book's strip
// the neighbour's instance took over in an earlier frame while this book's mask was missed.
// Without the veto the segment joins that instance and hands it the rest of the book.
bool LabelledMap::seenElsewhere(uint32_t segment, uint32_t root) const {
  int visible = 0;
  const int hits = viewHits(root, int16_t(segment), &visible);
  if (visible == 0) return false;  // not in view: no evidence
  return visible >= render_params_.veto_min_visible &&
         double(hits) < render_params_.veto_share * double(visible);
}

// 2. Greedy one-to-one matching, largest overlap first: distinct segments of one frame are
// distinct objects (the paper's unpaired set S), so an instance claimed by one segment is not
// available to another (a new book next to a known one does not join it).
void LabelledMap::claimByVoxels(AssociationRound* round) {
  for (const AssociationVote& v : round->votes) {
    if (segment_instance_[v.segment] != 0 || round->isClaimed(v.root) ||
        v.share < config_.association_min_overlap || v.hits < 3 || seenElsewhere(v.segment, v.root))
      continue;
    segment_instance_[v.segment] = v.root;
    round->claimed.push_back(v.root);
  }
  // 2b. Fallback for a segment with no match along the ray: an instance it lies beside almost
  // everywhere (a flat object seen at a grazing angle, sparse samples that fall in neighbouring
  // voxels each frame), if no other segment of the frame claimed it.
  for (const AssociationVote& v : round->votes) {
    if (segment_instance_[v.segment] != 0 || round->isClaimed(v.root) ||
        v.around_share < config_.association_fallback_overlap || seenElsewhere(v.segment, v.root))
      continue;
    segment_instance_[v.segment] = v.root;
    round->claimed.push_back(v.root);
  }
}

// 2x (after 2 and 2b, before 2c). An ambiguous claim sits the frame out: the segment's voxels
// lie on two confirmed instances known to be distinct objects (cannot-linked), the other holding
// association_ambiguous_ratio or more of the claimed one's share (a book whose neighbour's
// instance took part of it earlier, a mask bled over the seam). The frame cannot tell which
// object the mask shows, and a wrong join is not a one-frame error: its votes relabel the
// other's voxels, so the next frame's shares lean further the same way (a denser pass, with
// more such frames, over-merged more). Sitting out costs one frame of evidence: the segment
// neither joins, nor starts an instance, nor votes on any voxel's label. Votes under
// association_min_overlap are not listed, so a strip of a neighbour never makes a claim
// ambiguous.
void LabelledMap::abstainAmbiguous(AssociationRound* round) {
  round->abstain.assign(segment_instance_.size(), 0);
  const double ratio = config_.association_ambiguous_ratio;
  if (ratio <= 0) return;
  for (uint32_t s : round->order) {
    const uint32_t mine = segment_instance_[s];
    if (mine == 0) continue;
    const uint32_t mine_root = registry_.find(mine);
    const InstanceRecord* claimed = registry_.instance(mine_root);
    if (!claimed || !claimed->confirmed()) continue;
    double my_share = 0;
    for (const AssociationVote& v : round->votes)
      if (v.segment == s && v.root == mine) my_share = v.share;
    for (const AssociationVote& v : round->votes) {
      if (v.segment != s || v.root == mine || v.hits < 3 || v.share < ratio * my_share) continue;
      const uint32_t other = registry_.find(v.root);
      const InstanceRecord* rival = registry_.instance(other);
      if (other == mine_root || !rival || !rival->confirmed() ||
          !registry_.cannotLink(mine_root, other))
        continue;
      round->abstain[s] = 1;
      segment_instance_[s] = 0;
      segment_class_[s] = 0;  // so its voxels cast no label vote (integrate())
      break;
    }
  }
}

// 2c. Rendered overlap: a segment still without a match whose pixels hold most of an
// unclaimed instance's visible surface in this frame is that instance, even when its sparse
// samples missed the instance's voxels.
void LabelledMap::claimByView(AssociationRound* round) {
  const size_t n_seg = segment_instance_.size();
  std::vector<uint8_t> unmatched(n_seg, 0);
  bool any_unmatched = false;
  for (uint32_t s : round->order) {
    if (segment_instance_[s] != 0 || round->abstain[s]) continue;
    unmatched[s] = 1;
    any_unmatched = true;
  }
  if (!any_unmatched) return;
  struct RenderVote {
    uint32_t segment, root;
    int hits;
    double share;  // hits / visible voxels of the instance
  };
  std::vector<RenderVote> render_votes;
  for (const RenderedOverlap& r : rendered_) {
    if (r.segment < 0 || size_t(r.segment) >= n_seg || !unmatched[size_t(r.segment)] ||
        round->isClaimed(r.root))
      continue;
    const InstanceRecord* rec = registry_.instance(r.root);
    if (!rec || rec->class_id != segment_class_[size_t(r.segment)]) continue;
    const double share = double(r.hits) / double(r.visible);
    if (r.hits >= render_params_.min_hits && share >= render_params_.min_share &&
        withinReach(size_t(r.segment), r.root))
      render_votes.push_back({uint32_t(r.segment), r.root, r.hits, share});
  }
  std::sort(render_votes.begin(), render_votes.end(), [](const RenderVote& a, const RenderVote& b) {
    if (a.share != b.share) return a.share > b.share;
    if (a.hits != b.hits) return a.hits > b.hits;
    if (a.segment != b.segment) return a.segment < b.segment;
    return a.root < b.root;
  });
  for (const RenderVote& v : render_votes) {
    if (segment_instance_[v.segment] != 0 || round->isClaimed(v.root)) continue;
    segment_instance_[v.segment] = v.root;
    round->claimed.push_back(v.root);
  }
}

// 3. A segment lying almost entirely on an instance is a piece of a split mask, not a second
// object: it joins that instance (and no cannot-link is added). The instance is usually one
// another segment claimed; it may also be one the rendered veto kept from this segment in
// step 2 (the rest of its object showing elsewhere in the image), and requiring a claim
// measured worse (README, "Instances": fragments only onto claimed instances).
void LabelledMap::joinSplitPieces(AssociationRound* round) {
  round->fragment.assign(segment_instance_.size(), 0);
  for (const AssociationVote& v : round->votes) {
    if (segment_instance_[v.segment] != 0 || round->abstain[v.segment] ||
        v.share < config_.association_fragment_overlap || v.hits < 3)
      continue;
    segment_instance_[v.segment] = v.root;
    round->fragment[v.segment] = 1;
  }
}

// 4. A matched segment that also overlaps other unclaimed, compatible instances substantially
// bridges them (two partial views of one object): union, oldest id kept. Cannot-links refuse
// the union of objects once seen apart.
void LabelledMap::uniteBridged(const DecodedFrame& frame, AssociationRound* round,
                               IntegrationResult* result) {
  for (const AssociationVote& v : round->votes) {
    const uint32_t mine = segment_instance_[v.segment];
    if (mine == 0 || round->fragment[v.segment] || v.share < config_.association_bridge_overlap ||
        seenElsewhere(v.segment, v.root))
      continue;
    const uint32_t mine_root = registry_.find(mine), other = registry_.find(v.root);
    if (other == mine_root || round->isClaimed(v.root)) continue;
    const uint32_t merged = registry_.merge(mine_root, other, frame.utime);
    if (merged != 0) {
      ++result->merges;
      round->claimed.push_back(v.root);
    }
  }
}

// 4b. Two instances whose surfaces, as this frame shows them, both lie almost all in one
// segment are one object (the seat and the back of a chair that got an instance each when
// first seen from different sides: the back is too small a share of the chair's segment to
// bridge by voxels above, but all of what the camera sees of either lies in it). Both must be
// in view: a known book whose mask was missed shows on unlabelled pixels, not in the segment
// of the new book beside it, even when that segment took the known book's instance.
// A neighbour that is a different object shows in its own segment (it is then claimed) and
// is cannot-linked once the two were seen apart. Each needs as many visible voxels as the
// veto of step 2 asks for (veto_min_visible): a share of a handful says nothing.
void LabelledMap::uniteByView(const DecodedFrame& frame, AssociationRound* round,
                              IntegrationResult* result) {
  if (config_.association_view_bridge_share <= 0) return;
  const size_t n_seg = segment_instance_.size();
  for (const RenderedOverlap& r : rendered_) {
    if (r.segment < 0 || size_t(r.segment) >= n_seg) continue;
    const uint32_t mine = segment_instance_[size_t(r.segment)];
    if (mine == 0 || round->fragment[size_t(r.segment)]) continue;
    const uint32_t mine_root = registry_.find(mine), other = registry_.find(r.root);
    if (other == mine_root || round->isClaimed(r.root) || round->isClaimed(other)) continue;
    const InstanceRecord* rec = registry_.instance(other);
    const double share = config_.association_view_bridge_share;
    if (!rec || rec->class_id != segment_class_[size_t(r.segment)] ||
        r.visible < render_params_.veto_min_visible || r.hits < render_params_.min_hits ||
        double(r.hits) < share * double(r.visible) || !withinReach(size_t(r.segment), other))
      continue;
    int mine_visible = 0;
    const int mine_hits = viewHits(mine, r.segment, &mine_visible);
    if (mine_visible < render_params_.veto_min_visible ||
        double(mine_hits) / double(mine_visible) < share)
      continue;
    if (registry_.merge(mine_root, other, frame.utime) != 0) {
      ++result->merges;
      round->claimed.push_back(other);
    }
  }
}

// 5. The rest are new objects; then every pair of this frame's instances is cannot-linked.
void LabelledMap::createAndCannotLink(const DecodedFrame& frame, const AssociationRound& round,
                                      IntegrationResult* result) {
  std::vector<uint32_t> frame_roots;
  for (uint32_t s : round.order) {
    if (!round.abstain.empty() && round.abstain[s]) continue;  // sat the frame out (2x)
    if (segment_instance_[s] == 0) {
      segment_instance_[s] =
          registry_.createInstance(segment_class_[s], frame.utime, frame.session_id);
      ++result->new_instances;
    }
    ++result->segments_associated;
    const uint32_t root = registry_.find(segment_instance_[s]);
    if (std::find(frame_roots.begin(), frame_roots.end(), root) != frame_roots.end()) continue;
    for (uint32_t r : frame_roots) registry_.addCannotLink(r, root);
    frame_roots.push_back(root);
  }
  for (auto& id : segment_instance_)
    if (id != 0) id = registry_.find(id);
}

// 6. After the frame's votes are in the footprints: a tentative instance a segment saw in this
// frame whose voxels lie beside those of one same-class instance it was never seen apart from
// (no cannot-link: no frame showed the two as separate segments), while that segment holds a
// fair share of the other's view, is a fragment of it. Such a fragment is what a mask started
// that matched nothing on a part of a known object (the layer of a thin book behind the one the
// instance has, a face seen from a new side, the strip a bled mask left): it stays too small
// to be confirmed, and its object is missed or split. A new object beside a known one was
// seen apart from it in the frame that created it, unless the segmenter missed the known one
// there; then the known one's view lies on unlabelled pixels, not in this segment.
void LabelledMap::uniteTouchingFragments(const DecodedFrame& frame, IntegrationResult* result) {
  const double touch_share = config_.association_fragment_touch_share;
  if (touch_share <= 0 || oracle_) return;
  std::vector<uint32_t> examined, beside;
  std::vector<std::pair<uint32_t, int>> touching;  // instance, voxels of the fragment beside it
  for (size_t s = 0; s < segment_instance_.size(); ++s) {
    if (segment_instance_[s] == 0) continue;
    const uint32_t root = registry_.find(segment_instance_[s]);
    if (std::find(examined.begin(), examined.end(), root) != examined.end()) continue;
    examined.push_back(root);
    const InstanceRecord* rec = registry_.instance(root);
    if (!rec || rec->confirmed() || rec->footprint.empty()) continue;
    // The counts do not depend on the footprint's order, and ties go to the older id below.
    touching.clear();
    for (const octomap::OcTreeKey& key : rec->footprint) {
      ownersAround(key, rec->class_id, &beside);
      for (uint32_t owner : beside) {
        if (owner == root) continue;
        auto it = std::find_if(touching.begin(), touching.end(),
                               [&](const std::pair<uint32_t, int>& t) { return t.first == owner; });
        if (it == touching.end())
          touching.push_back({owner, 1});
        else
          ++it->second;
      }
    }
    // The instance it lies beside most (the older on a tie).
    uint32_t best = 0;
    int best_voxels = 0;
    for (const auto& [owner, voxels] : touching)
      if (voxels > best_voxels || (voxels == best_voxels && owner < best)) {
        best = owner;
        best_voxels = voxels;
      }
    if (best == 0 || double(best_voxels) < touch_share * double(rec->footprint.size())) continue;
    int visible = 0;
    const int hits = viewHits(best, int16_t(s), &visible);
    if (visible < render_params_.min_hits ||
        double(hits) < config_.association_fragment_view_share * double(visible))
      continue;
    // The union-find refuses it if the two were ever seen apart (cannot-linked).
    if (registry_.merge(root, best, frame.utime) != 0) ++result->merges;
  }
  for (auto& id : segment_instance_)
    if (id != 0) id = registry_.find(id);
}

// Instead of steps 1-5 (setAssociationOracle): each segment takes the instance of its key, the
// first segment of a new key starts one, and step 5 cannot-links the frame's instances. The
// rendering above still ran, so confirmation on consistent evidence counts as always.
void LabelledMap::associateByOracle(const DecodedFrame& frame, const AssociationRound& round,
                                    IntegrationResult* result) {
  std::vector<Eigen::Vector3d> centres;
  std::vector<int64_t> keys(segment_instance_.size(), -1);
  for (uint32_t s : round.order) {
    segmentVoxelCentres(s, &centres);
    keys[s] = oracle_(frame, s, centres);
    if (keys[s] < 0) continue;
    auto it = oracle_instances_.find(keys[s]);
    if (it == oracle_instances_.end()) continue;
    // An instance the map forgot (a stale tentative one) no longer stands for its key.
    const uint32_t root = registry_.find(it->second);
    if (registry_.instance(root)) segment_instance_[s] = root;
  }
  // New keys: the first segment with the key starts the instance, the others of the frame (a
  // split mask) join it.
  for (uint32_t s : round.order) {
    if (segment_instance_[s] != 0 || keys[s] < 0) continue;
    const uint32_t id = registry_.createInstance(segment_class_[s], frame.utime, frame.session_id);
    ++result->new_instances;
    oracle_instances_[keys[s]] = id;
    for (uint32_t t : round.order)
      if (keys[t] == keys[s] && segment_instance_[t] == 0) segment_instance_[t] = id;
  }
  createAndCannotLink(frame, round, result);
}

}  // namespace changemon
