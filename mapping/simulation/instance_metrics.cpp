#include "mapping/simulation/instance_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "mapping/io/json_writer.h"

namespace changemon {

bool MetricObject::presentIn(const std::string& session) const {
  return present_in.empty() ||
         std::find(present_in.begin(), present_in.end(), session) != present_in.end();
}

std::vector<MetricObject> metricObjects(const GroundTruth& gt) {
  std::vector<MetricObject> out;
  for (const auto& o : gt.objects) {
    if (!o.monitored) continue;
    MetricObject at{o.gt_id, o.category, o.bbox_min, o.bbox_max, 0, o.present_in, {}};
    if (!(o.moved_to_min && o.moved_to_max)) {
      out.push_back(std::move(at));
      continue;
    }
    // Moved: at the old box before moved_in (default: the second session it is in), at the new
    // one from then on.
    const std::string moved_in =
        !o.moved_in.empty() ? o.moved_in : (o.present_in.size() > 1 ? o.present_in[1] : "");
    MetricObject to{o.gt_id, o.category, *o.moved_to_min, *o.moved_to_max, 0, {}, {}};
    at.present_in.clear();
    bool moved = false;
    for (const std::string& session : o.present_in) {
      moved = moved || session == moved_in;
      (moved ? to : at).present_in.push_back(session);
    }
    out.push_back(std::move(at));
    out.push_back(std::move(to));
  }
  return out;
}

namespace {
bool inside(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
            double grow) {
  return (p.array() >= lo.array() - grow).all() && (p.array() <= hi.array() + grow).all();
}
// Of sorted values; 0 when there are none.
double median(const std::vector<double>& sorted) {
  const size_t k = sorted.size();
  if (k == 0) return 0.0;
  return k % 2 ? sorted[k / 2] : 0.5 * (sorted[k / 2 - 1] + sorted[k / 2]);
}
double distanceToBox(const Eigen::Vector3d& p, const Eigen::Vector3d& lo,
                     const Eigen::Vector3d& hi) {
  const Eigen::Vector3d d = (lo - p).cwiseMax(p - hi).cwiseMax(Eigen::Vector3d::Zero());
  return d.norm();
}
// Volume of the cube of edge 2 * half around c that lies inside the box [lo, hi].
double cubeVolumeInBox(const Eigen::Vector3d& c, double half, const Eigen::Vector3d& lo,
                       const Eigen::Vector3d& hi) {
  const Eigen::Vector3d h = Eigen::Vector3d::Constant(half);
  return ((c + h).cwiseMin(hi) - (c - h).cwiseMax(lo)).cwiseMax(Eigen::Vector3d::Zero()).prod();
}
}  // namespace

ObservedPointCounter::ObservedPointCounter(std::vector<MetricObject>* objects, double voxel)
    : objects_(objects), grow_(voxel) {
  for (uint32_t i = 0; i < objects_->size(); ++i) {
    const auto& o = (*objects_)[i];
    const Eigen::Vector3d lo = o.min.array() - grow_, hi = o.max.array() + grow_;
    for (double x = std::floor(lo.x() / cell_); x <= std::floor(hi.x() / cell_); ++x)
      for (double y = std::floor(lo.y() / cell_); y <= std::floor(hi.y() / cell_); ++y)
        for (double z = std::floor(lo.z() / cell_); z <= std::floor(hi.z() / cell_); ++z)
          grid_[cellOf(Eigen::Vector3d((x + 0.5) * cell_, (y + 0.5) * cell_, (z + 0.5) * cell_))]
              .push_back(i);
  }
}

uint64_t ObservedPointCounter::cellOf(const Eigen::Vector3d& p) const {
  const auto c = [&](double v) { return uint64_t(int64_t(std::floor(v / cell_)) + (1 << 20)); };
  return c(p.x()) | (c(p.y()) << 21) | (c(p.z()) << 42);
}

void ObservedPointCounter::add(const Eigen::Vector3f& pf, double weight,
                               const std::string& session) {
  const Eigen::Vector3d p = pf.cast<double>();
  auto it = grid_.find(cellOf(p));
  if (it == grid_.end()) return;
  // A point is one surface sample of one object: of the boxes (grown by one voxel) that hold
  // it, the nearest box gets it, and among boxes holding it, the one holding it deepest. So a
  // thin book between two touching neighbours is not credited with their spines' points.
  MetricObject* owner = nullptr;
  double owner_score = std::numeric_limits<double>::infinity();
  for (uint32_t i : it->second) {
    auto& o = (*objects_)[i];
    if (!inside(p, o.min, o.max, grow_) || (!session.empty() && !o.presentIn(session))) continue;
    const double outside = distanceToBox(p, o.min, o.max);
    const double depth = std::min((p - o.min).minCoeff(), (o.max - p).minCoeff());
    const double score = outside > 0 ? outside : -depth;
    if (score < owner_score) {
      owner_score = score;
      owner = &o;
    }
  }
  if (!owner) return;
  owner->observed_points += weight;
  if (!session.empty()) owner->observed_in[session] += weight;
}

namespace {
struct VoxelCandidates {
  // Per voxel: the same-category objects whose box its cube intersects (a voxel straddling two
  // touching books holds surface of either), else the nearest one within one voxel.
  std::vector<std::vector<size_t>> candidates;
  // Voxels outside every box (grown by half a voxel): the objects within one voxel, which is
  // the purity's tolerance (depth noise in front of a spine recessed behind its neighbour's).
  std::vector<std::vector<size_t>> near;
  // The instance's own object: the one its voxels lie in most, a voxel counting for each of its
  // candidates by the share of its cube inside that object's box (objects.size() when none).
  // A straddling voxel counts for it when it is among the voxel's candidates, else for the
  // candidate whose box holds the centre deepest, so only voxels the own object cannot explain
  // make a second object covered. By shares, not by voxels with one candidate only: a book
  // under two voxels thick has hardly such voxels, and a few stray ones on its neighbour would
  // make that neighbour its own object.
  size_t own = 0;
};

VoxelCandidates voxelCandidates(const MetricInstance& inst,
                                const std::vector<MetricObject>& objects, double g) {
  VoxelCandidates vc;
  vc.candidates.resize(inst.voxel_centers.size());
  vc.near.resize(inst.voxel_centers.size());
  std::map<size_t, double> share;  // object index -> voxels' cube shares in its box
  for (size_t v = 0; v < inst.voxel_centers.size(); ++v) {
    const Eigen::Vector3d& c = inst.voxel_centers[v];
    size_t nearest = objects.size();
    double nearest_d = std::numeric_limits<double>::max();
    for (size_t o = 0; o < objects.size(); ++o) {
      if (objects[o].category != inst.category) continue;
      if (inside(c, objects[o].min, objects[o].max, 0.5 * g)) {
        vc.candidates[v].push_back(o);
      } else if (inside(c, objects[o].min, objects[o].max, g)) {
        vc.near[v].push_back(o);
        const double d = distanceToBox(c, objects[o].min, objects[o].max);
        if (d < nearest_d) {
          nearest_d = d;
          nearest = o;
        }
      }
    }
    if (vc.candidates[v].empty() && nearest < objects.size()) {
      vc.candidates[v].push_back(nearest);
    } else {
      vc.near[v].clear();
    }
    const auto& cand = vc.candidates[v];
    if (cand.size() == 1) {
      share[cand[0]] += 1;
      continue;
    }
    const auto inBox = [&](size_t o) {
      return cubeVolumeInBox(c, 0.5 * g, objects[o].min, objects[o].max);
    };
    double total = 0;
    for (size_t o : cand) total += inBox(o);
    for (size_t o : cand) share[o] += total > 0 ? inBox(o) / total : 1.0 / double(cand.size());
  }
  vc.own = objects.size();
  double own_share = 0;
  for (const auto& [o, s] : share)
    if (s > own_share) {
      own_share = s;
      vc.own = o;
    }
  return vc;
}
}  // namespace

InstanceMetrics computeInstanceMetrics(const std::vector<MetricObject>& objects,
                                       const std::vector<MetricInstance>& confirmed,
                                       const InstanceMetricsParams& params) {
  InstanceMetrics m;
  m.instances_confirmed = int(std::count_if(confirmed.begin(), confirmed.end(),
                                            [](const MetricInstance& i) { return i.evaluate; }));
  const double g = params.voxel;
  std::vector<int> covering(objects.size(), 0);
  std::vector<std::vector<int64_t>> covering_ids(objects.size());
  std::vector<std::vector<InstanceMetrics::ObjectCoverage::Holder>> holders(objects.size());
  std::vector<double> purities;
  for (const auto& inst : confirmed) {
    const VoxelCandidates vc = voxelCandidates(inst, objects, g);
    const auto& candidates = vc.candidates;
    const auto& near = vc.near;
    const size_t own = vc.own;
    std::map<size_t, int> assigned;  // object index -> voxels
    for (size_t v = 0; v < candidates.size(); ++v) {
      const auto& cand = candidates[v];
      if (cand.empty()) continue;
      if (std::find(near[v].begin(), near[v].end(), own) != near[v].end()) {
        ++assigned[own];
        continue;
      }
      if (cand.size() == 1 || std::find(cand.begin(), cand.end(), own) != cand.end()) {
        ++assigned[cand.size() == 1 ? cand[0] : own];
        continue;
      }
      const Eigen::Vector3d& c = inst.voxel_centers[v];
      size_t deepest = cand[0];
      double depth = -std::numeric_limits<double>::max();
      for (size_t o : cand) {
        const Eigen::Vector3d in = (c - objects[o].min).cwiseMin(objects[o].max - c);
        if (in.minCoeff() > depth) {
          depth = in.minCoeff();
          deepest = o;
        }
      }
      ++assigned[deepest];
    }
    const double n = double(inst.voxel_centers.size());
    const double need = std::max(double(params.cover_min_voxels), params.cover_share * n);
    int covers = 0;
    size_t dominant = objects.size();
    int dominant_count = 0;
    for (const auto& [o, count] : assigned) {
      if (count >= need) {
        ++covering[o];
        covering_ids[o].push_back(inst.id);
        ++covers;
      } else {
        holders[o].push_back({inst.id, count, int(inst.voxel_centers.size())});
      }
      if (count > dominant_count) {
        dominant_count = count;
        dominant = o;
      }
    }
    if (!inst.evaluate) continue;  // covers objects, is scored in another snapshot
    if (covers >= 2) {
      ++m.instances_over_merged;
      InstanceMetrics::MergedInstance merged{inst.id, {}, {}, int(n)};
      for (const auto& [o, count] : assigned)
        if (count >= need) {
          merged.gt_ids.push_back(objects[o].gt_id);
          merged.voxels_in.push_back(count);
        }
      m.over_merged.push_back(std::move(merged));
    }
    double purity = 0;
    if (dominant < objects.size() && n > 0) {
      int in = 0;
      for (const auto& c : inst.voxel_centers)
        in += inside(c, objects[dominant].min, objects[dominant].max, g) ? 1 : 0;
      purity = in / n;
    }
    purities.push_back(purity);
  }
  int split_free = 0;
  for (size_t o = 0; o < objects.size(); ++o) {
    if (!objects[o].evaluate || objects[o].observed_points < params.min_observed_points) continue;
    ++m.objects_evaluated;
    m.evaluated.push_back({objects[o].gt_id, objects[o].category, objects[o].observed_points,
                           covering_ids[o], holders[o], o});
    if (covering[o] == 1) ++split_free;
    if (covering[o] == 0) ++m.objects_missed;
    if (covering[o] >= 2) ++m.objects_split;
  }
  m.split_free_fraction = m.objects_evaluated ? double(split_free) / m.objects_evaluated : 0.0;
  m.over_merge_fraction =
      m.instances_confirmed ? double(m.instances_over_merged) / m.instances_confirmed : 0.0;
  std::sort(purities.begin(), purities.end());
  m.purity_median = median(purities);
  m.purities = std::move(purities);
  return m;
}

InstanceMetrics computeSessionInstanceMetrics(const std::vector<MetricObject>& objects,
                                              const std::vector<SessionSnapshot>& snapshots,
                                              const InstanceMetricsParams& params) {
  // Each object is scored in the snapshot of the last session that observed it, while it was
  // there, with at least min_observed_points; when no session did alone, of the session that
  // observed it most (none observed it: not evaluated). A pass that glimpsed it in a few points
  // could not have found its instance again.
  std::vector<int> object_at(objects.size(), -1);
  for (size_t o = 0; o < objects.size(); ++o) {
    double most = 0;
    for (size_t k = 0; k < snapshots.size(); ++k) {
      const auto seen = objects[o].observed_in.find(snapshots[k].session);
      if (!objects[o].presentIn(snapshots[k].session) || seen == objects[o].observed_in.end() ||
          seen->second <= 0)
        continue;
      const bool enough = seen->second >= params.min_observed_points;
      const bool had_enough = object_at[o] >= 0 && most >= params.min_observed_points;
      if (enough || (!had_enough && seen->second > most)) {
        object_at[o] = int(k);
        most = std::max(most, seen->second);
      }
    }
  }

  // The objects each snapshot is scored against: those of its session.
  std::vector<std::vector<MetricObject>> present(snapshots.size());
  std::vector<std::vector<size_t>> present_index(snapshots.size());  // into `objects`
  // With, after them, the objects of earlier sessions that are not in it (a removed book, a
  // moved one's old box), whose instances the map keeps with their old voxels.
  std::vector<std::vector<MetricObject>> with_gone(snapshots.size());
  for (size_t k = 0; k < snapshots.size(); ++k) {
    for (size_t o = 0; o < objects.size(); ++o)
      if (objects[o].presentIn(snapshots[k].session)) {
        present[k].push_back(objects[o]);
        present[k].back().evaluate = objects[o].evaluate && object_at[o] == int(k);
        present_index[k].push_back(o);
      }
    with_gone[k] = present[k];
    for (const MetricObject& o : objects) {
      bool earlier = false;
      for (size_t j = 0; j < k && !earlier; ++j) earlier = o.presentIn(snapshots[j].session);
      if (earlier && !o.presentIn(snapshots[k].session)) with_gone[k].push_back(o);
    }
  }
  // The instances each snapshot scores: those its session saw (one it did not see says nothing
  // about its objects), except the gone objects' own: an instance whose voxels lie where a
  // gone object was, with fewer than cover_min_voxels that only present objects explain. A
  // removed book's instance that one segment of its neighbour joined in the later pass is the
  // removed book's, not a second instance on the neighbour (its column beside the neighbour's
  // box would make it one). A new object where a gone one stood shares its voxels with the
  // gone box, so its instance is not taken for the gone object's.
  const auto takesPart = [&](const MetricInstance& i, size_t k) {
    if (i.last_session != snapshots[k].session) return false;
    const size_t n_present = present[k].size();
    int only_gone = 0, only_present = 0;
    for (const auto& cand : voxelCandidates(i, with_gone[k], params.voxel).candidates) {
      if (cand.empty()) continue;
      const bool gone = cand.front() >= n_present;  // candidates are in list order
      if (gone)
        only_gone += 1;
      else
        only_present += cand.back() < n_present ? 1 : 0;
    }
    return only_present >= params.cover_min_voxels || only_gone < params.cover_min_voxels;
  };
  // Decided once per snapshot: takes_part[k][n] for snapshots[k].confirmed[n].
  std::vector<std::vector<uint8_t>> takes_part(snapshots.size());
  for (size_t k = 0; k < snapshots.size(); ++k)
    for (const MetricInstance& i : snapshots[k].confirmed)
      takes_part[k].push_back(takesPart(i, k) ? 1 : 0);
  // Each instance is scored once, at the end of the last session in which it takes part.
  std::map<int64_t, std::string> scored_in;
  for (size_t k = 0; k < snapshots.size(); ++k)
    for (size_t n = 0; n < snapshots[k].confirmed.size(); ++n)
      if (takes_part[k][n]) scored_in[snapshots[k].confirmed[n].id] = snapshots[k].session;

  InstanceMetrics m;
  int split_free = 0;
  for (size_t k = 0; k < snapshots.size(); ++k) {
    std::vector<MetricInstance> instances;
    for (size_t n = 0; n < snapshots[k].confirmed.size(); ++n)
      if (takes_part[k][n]) {
        const MetricInstance& i = snapshots[k].confirmed[n];
        instances.push_back(i);
        instances.back().evaluate = scored_in[i.id] == snapshots[k].session;
      }
    InstanceMetrics part = computeInstanceMetrics(present[k], instances, params);
    for (auto& e : part.evaluated) e.object = present_index[k][e.object];
    m.instances_confirmed += part.instances_confirmed;
    m.objects_evaluated += part.objects_evaluated;
    m.objects_split += part.objects_split;
    m.objects_missed += part.objects_missed;
    m.instances_over_merged += part.instances_over_merged;
    split_free += part.objects_evaluated - part.objects_split - part.objects_missed;
    m.evaluated.insert(m.evaluated.end(), part.evaluated.begin(), part.evaluated.end());
    m.over_merged.insert(m.over_merged.end(), part.over_merged.begin(), part.over_merged.end());
    m.purities.insert(m.purities.end(), part.purities.begin(), part.purities.end());
  }
  m.split_free_fraction = m.objects_evaluated ? double(split_free) / m.objects_evaluated : 0.0;
  m.over_merge_fraction =
      m.instances_confirmed ? double(m.instances_over_merged) / m.instances_confirmed : 0.0;
  std::sort(m.purities.begin(), m.purities.end());
  m.purity_median = median(m.purities);
  return m;
}

std::string instanceMetricsJson(const InstanceMetrics& m, bool pretty, const std::string& scoring,
                                const std::string& association,
                                const std::function<void(JsonWriter&)>& extra) {
  JsonWriter w(pretty);
  w.beginObject();
  if (!scoring.empty()) w.field("scoring", scoring);
  if (!association.empty()) w.field("association", association);
  w.field("split_free_fraction", m.split_free_fraction);
  w.field("over_merge_fraction", m.over_merge_fraction);
  w.field("purity_median", m.purity_median);
  w.field("instances_confirmed", m.instances_confirmed);
  w.field("objects_evaluated", m.objects_evaluated);
  w.field("objects_split", m.objects_split);
  w.field("objects_missed", m.objects_missed);
  w.field("instances_over_merged", m.instances_over_merged);
  // Every scored instance's purity (ascending), so scores of several scenes pool exactly: the
  // median of per-scene medians is not the median over all instances.
  w.key("purities").array(m.purities);
  if (extra) extra(w);
  w.endObject();
  return w.str();
}

}  // namespace changemon
