#include "mapping/registration/session_aligner.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <iterator>
#include <set>
#include <stdexcept>

#include "mapping/core/frame_decoder.h"
#include "mapping/core/point_kdtree.h"
#include "mapping/core/pose_motion.h"
#include "mapping/io/binary_stream.h"

namespace changemon {

namespace {

constexpr int kNormalNeighbours = 40;  // a surface is 1-3 voxels thick: look wide enough
constexpr double kHuberDelta = 0.01;   // m

}  // namespace

struct SessionAligner::Reference {
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;
  std::vector<Eigen::Vector3f> centroids;  // of the neighbourhood: a point of the surface
  std::vector<uint8_t> normal_state;       // 0 not computed, 1 planar, 2 not planar
  PointCloudAdaptor adaptor{&points};
  std::unique_ptr<PointKdTree> index;

  void build() {
    normals.assign(points.size(), Eigen::Vector3f::Zero());
    centroids.assign(points.size(), Eigen::Vector3f::Zero());
    normal_state.assign(points.size(), 0);
    index =
        std::make_unique<PointKdTree>(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    index->buildIndex();
  }

  // Normal of the surface at reference point i (PCA of its neighbours), computed once. The
  // plane goes through the neighbourhood's centroid, not the voxel centre: a surface lies
  // anywhere inside its voxels, and aligning to centres would pull every point onto the
  // nearest layer of centres (a half-voxel error that fits perfectly).
  const Eigen::Vector3f* normal(uint32_t i) {
    if (normal_state[i] == 0) {
      uint32_t idx[kNormalNeighbours];
      float dist[kNormalNeighbours];
      const size_t found = index->knnSearch(points[i].data(), kNormalNeighbours, idx, dist);
      normal_state[i] = 2;
      if (found >= 12) {
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        for (size_t k = 0; k < found; ++k) mean += points[idx[k]].cast<double>();
        mean /= double(found);
        Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
        for (size_t k = 0; k < found; ++k) {
          const Eigen::Vector3d d = points[idx[k]].cast<double>() - mean;
          cov += d * d.transpose();
        }
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
        const Eigen::Vector3d ev = eig.eigenvalues();  // ascending
        // Planar: the smallest spread well below the middle one (edges and corners give no
        // reliable normal). A surface on a voxel boundary is two voxel layers thick, which is
        // why the neighbourhood is wide and the bound loose.
        if (ev(1) > 0 && ev(0) < 0.5 * ev(1)) {
          normals[i] = eig.eigenvectors().col(0).cast<float>();
          centroids[i] = mean.cast<float>();
          normal_state[i] = 1;
        }
      }
    }
    return normal_state[i] == 1 ? &normals[i] : nullptr;
  }
};

SessionAligner::SessionAligner(SessionAlignerParams params) : params_(params) {}
SessionAligner::~SessionAligner() = default;
SessionAligner::SessionAligner(SessionAligner&&) noexcept = default;
SessionAligner& SessionAligner::operator=(SessionAligner&&) noexcept = default;

std::string SessionAligner::keyOf(const DecodedFrame& frame) {
  return frame.rig_id + "/" + frame.session_id;
}

Eigen::Isometry3d SessionAligner::correction(const std::string& rig_id,
                                             const std::string& session_id) const {
  auto it = sessions_.find(rig_id + "/" + session_id);
  return it == sessions_.end() ? Eigen::Isometry3d::Identity() : it->second.pose;
}

constexpr uint32_t kStateVersion = 7;           // 7: each rig's session now
constexpr uint32_t kOldestReadableVersion = 3;  // before the session's points were kept
constexpr uint32_t kMaxReferencePoints = 10000000;
constexpr uint32_t kMaxSessionPoints = 10000000;
constexpr uint32_t kMaxSessionStride = 1u << 20;
constexpr uint32_t kMaxAligning = 4096;  // sessions aligned at once: one per rig

void SessionAligner::writeTo(std::ostream& os) const {
  binio::put<uint32_t>(os, kStateVersion);
  binio::put<uint32_t>(os, uint32_t(sessions_.size()));
  for (const auto& [key, c] : sessions_) {
    binio::putString(os, key);
    binio::put<int64_t>(os, c.frames);
    binio::put<uint8_t>(os, c.converged ? 1 : 0);
    binio::put<uint8_t>(os, c.solved ? 1 : 0);
    binio::put<int64_t>(os, c.unsettled_until);
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 4; ++k) binio::put<double>(os, c.pose.matrix()(r, k));
  }
  // The sessions still aligning, with their references: afterwards a reference is never used
  // again. A session's key also without points: the first pass had nothing to align to, and a
  // restart must not build a reference from the map it has since made itself. Version 4: the
  // session's points, exactly (doubles), with their matches, so the next solve is the same.
  std::vector<const std::pair<const std::string, Context>*> aligning;
  for (const auto& entry : aligning_) {
    auto it = sessions_.find(entry.first);
    if (it != sessions_.end() && !it->second.converged) aligning.push_back(&entry);
  }
  binio::put<uint32_t>(os, uint32_t(aligning.size()));
  for (const auto* entry : aligning) {
    const Context& ctx = entry->second;
    binio::putString(os, entry->first);
    binio::putString(os, ctx.rig);
    const uint32_t points = ctx.reference ? uint32_t(ctx.reference->points.size()) : 0u;
    binio::put<uint32_t>(os, points);
    if (points > 0)
      for (const Eigen::Vector3f& p : ctx.reference->points)
        for (int k = 0; k < 3; ++k) binio::put<float>(os, p[k]);
    const uint32_t kept = ctx.reference ? uint32_t(ctx.points.size()) : 0u;
    binio::put<uint32_t>(os, uint32_t(ctx.stride));
    binio::put<uint32_t>(os, kept);
    if (kept > 0)
      for (const SessionPoint& p : ctx.points) {
        for (int k = 0; k < 3; ++k) binio::put<double>(os, p.position[k]);
        binio::put<uint32_t>(os, p.match);
      }
  }
  binio::put<uint32_t>(os, uint32_t(rig_sessions_.size()));
  for (const auto& [rig, key] : rig_sessions_) {
    binio::putString(os, rig);
    binio::putString(os, key);
  }
}

SessionAligner::State SessionAligner::readState(std::istream& is) {
  const uint32_t version = binio::get<uint32_t>(is, "alignment version");
  if (version < kOldestReadableVersion || version > kStateVersion)
    throw std::runtime_error("alignment version " + std::to_string(version) + " is not " +
                             std::to_string(kOldestReadableVersion) + " to " +
                             std::to_string(kStateVersion));
  const uint32_t n = binio::get<uint32_t>(is, "alignment count");
  if (n > 1000000) throw std::runtime_error("alignment count " + std::to_string(n) + " too large");
  State state;
  for (uint32_t i = 0; i < n; ++i) {
    const std::string key = binio::getString(is, "alignment session key", 4096);
    const int64_t frames = binio::get<int64_t>(is, "alignment frame count");
    if (frames < 0) throw std::runtime_error("alignment of '" + key + "' has a negative count");
    const bool converged = binio::get<uint8_t>(is, "alignment converged flag") != 0;
    // Version 4 did not know: its sessions count as solved and settled, as it treated them.
    bool solved = true;
    int64_t unsettled_until = 0;
    if (version >= 5) {
      solved = binio::get<uint8_t>(is, "alignment solved flag") != 0;
      unsettled_until = binio::get<int64_t>(is, "alignment unsettled frame count");
      if (unsettled_until < 0 || unsettled_until > frames + 1000000)
        throw std::runtime_error("alignment of '" + key + "' is unsettled until frame " +
                                 std::to_string(unsettled_until) + " of " + std::to_string(frames));
    }
    Eigen::Isometry3d c = Eigen::Isometry3d::Identity();
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 4; ++k) c.matrix()(r, k) = binio::get<double>(is, "alignment pose");
    if (!c.matrix().allFinite() ||
        (c.linear().transpose() * c.linear() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() >
            1e-6)
      throw std::runtime_error("alignment of '" + key + "' is not a rigid transform");
    state.sessions[key] = {c, frames, converged, solved, unsettled_until};
  }
  // Before version 6 one session at most, without a count.
  const uint32_t count = version >= 6 ? binio::get<uint32_t>(is, "alignment aligning count") : 1;
  if (count > kMaxAligning)
    throw std::runtime_error("alignment of " + std::to_string(count) +
                             " sessions at once is too many");
  for (uint32_t a = 0; a < count; ++a) {
    SessionAligner::Aligning al;
    al.key = binio::getString(is, "alignment reference key", 4096);
    if (version >= 6) al.rig = binio::getString(is, "alignment reference rig", 4096);
    const uint32_t points = binio::get<uint32_t>(is, "alignment reference size");
    if (points > kMaxReferencePoints)
      throw std::runtime_error("alignment reference of " + std::to_string(points) +
                               " points is too large");
    if (al.key.empty() && version >= 6)
      throw std::runtime_error("alignment reference without a session key");
    if (!al.key.empty() && state.sessions.count(al.key) == 0)
      throw std::runtime_error("alignment reference belongs to unknown session '" + al.key + "'");
    for (const SessionAligner::Aligning& other : state.aligning)
      if (other.key == al.key || (!al.rig.empty() && other.rig == al.rig))
        throw std::runtime_error("alignment of '" + al.key + "' listed with '" + other.key +
                                 "': one session per rig");
    al.reference_points.resize(points);
    for (Eigen::Vector3f& p : al.reference_points)
      for (int k = 0; k < 3; ++k) {
        p[k] = binio::get<float>(is, "alignment reference point");
        if (!std::isfinite(p[k])) throw std::runtime_error("alignment reference point not finite");
      }
    if (version >= 4) {  // a version-3 restart solves over the frames it sees from now
      const uint32_t stride = binio::get<uint32_t>(is, "alignment session stride");
      if (stride < 1 || stride > kMaxSessionStride)
        throw std::runtime_error("alignment session stride " + std::to_string(stride) +
                                 " is not 1 to " + std::to_string(kMaxSessionStride));
      al.session_stride = int(stride);
      const uint32_t kept = binio::get<uint32_t>(is, "alignment session size");
      if (kept > kMaxSessionPoints)
        throw std::runtime_error("alignment session of " + std::to_string(kept) +
                                 " points is too large");
      if (kept > 0 && al.reference_points.empty())
        throw std::runtime_error("alignment session points without a reference");
      al.session_points.resize(kept);
      for (SessionPoint& p : al.session_points) {
        for (int k = 0; k < 3; ++k) {
          p.position[k] = binio::get<double>(is, "alignment session point");
          if (!std::isfinite(p.position[k]))
            throw std::runtime_error("alignment session point not finite");
        }
        p.match = binio::get<uint32_t>(is, "alignment session match");
        if (p.match != SessionPoint::kNoMatch && p.match >= al.reference_points.size())
          throw std::runtime_error(
              "alignment session match " + std::to_string(p.match) + " is not one of the " +
              std::to_string(al.reference_points.size()) + " reference points");
      }
    }
    if (!al.key.empty()) state.aligning.push_back(std::move(al));
  }
  if (version >= 7) {
    const uint32_t rigs = binio::getCount(is, "alignment rig count", kMaxAligning);
    for (uint32_t r = 0; r < rigs; ++r) {
      std::string rig = binio::getString(is, "alignment rig", 4096);
      std::string key = binio::getString(is, "alignment rig session", 4096);
      if (state.sessions.count(key) == 0)
        throw std::runtime_error("alignment rig '" + rig + "': unknown session '" + key + "'");
      if (!state.rig_sessions.emplace(rig, std::move(key)).second)
        throw std::runtime_error("alignment rig '" + rig + "': listed twice");
    }
  }
  return state;
}

void SessionAligner::restore(State state) {
  sessions_ = std::move(state.sessions);
  rig_sessions_ = std::move(state.rig_sessions);
  aligning_.clear();
  for (Aligning& al : state.aligning) {
    Context& ctx = aligning_[al.key];
    ctx.rig = std::move(al.rig);
    if (!al.reference_points.empty()) ctx.reference = makeReference(std::move(al.reference_points));
    ctx.points = std::move(al.session_points);
    ctx.stride = al.session_stride;
  }
}

std::unique_ptr<SessionAligner::Reference> SessionAligner::makeReference(
    std::vector<Eigen::Vector3f> points) {
  auto reference = std::make_unique<Reference>();
  reference->points = std::move(points);
  reference->build();
  return reference;
}

SessionAligner::Context& SessionAligner::startSession(const std::string& key,
                                                      const std::string& rig,
                                                      const LabelledOcTree& tree) {
  // The rig's earlier session is over; a section from before version 6 (no rig) had one
  // session at a time, which this one ends too.
  for (auto it = aligning_.begin(); it != aligning_.end();)
    it = it->second.rig == rig || it->second.rig.empty() ? aligning_.erase(it) : std::next(it);
  Context& ctx = aligning_[key];
  ctx.rig = rig;
  // Nor has a session that started before any pass ended: the map holds only passes still
  // under way (another rig's first pass).
  if (!passEnded()) return ctx;
  const double res = tree.getResolution();
  std::vector<Eigen::Vector3f> centres;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const double size = it.getSize();
    const int n = std::max(1, int(std::lround(size / res)));
    if (n == 1) {
      centres.emplace_back(float(it.getX()), float(it.getY()), float(it.getZ()));
      continue;
    }
    if (n > 8) continue;  // a pruned block this large is no surface
    const double lo = -0.5 * size + 0.5 * res;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int k = 0; k < n; ++k)
          centres.emplace_back(float(it.getX() + lo + i * res), float(it.getY() + lo + j * res),
                               float(it.getZ() + lo + k * res));
  }
  // The first pass has nothing to align to: it is the reference of the others.
  if (centres.size() < size_t(std::max(1, params_.min_pairs)) * 4) return ctx;
  const size_t stride = std::max<size_t>(1, (centres.size() + params_.max_reference_points - 1) /
                                                std::max<size_t>(1, params_.max_reference_points));
  std::vector<Eigen::Vector3f> points;
  points.reserve(centres.size() / stride + 1);
  for (size_t i = 0; i < centres.size(); i += stride) points.push_back(centres[i]);
  ctx.reference = makeReference(std::move(points));
  return ctx;
}

void SessionAligner::remember(const DecodedFrame& frame, size_t offset, Context* ctx) const {
  // A regular pixel grid of about max_points valid depths, of which every stride-th is
  // kept, in the world frame of the rig's own (uncorrected) pose: the correction is what the
  // solves estimate.
  const int w = frame.width(), h = frame.height();
  const double cells = double(w) * double(h) / double(std::max(1, params_.max_points));
  const int grid = std::max(1, int(std::floor(std::sqrt(cells))));
  const bool has_conf = frame.confidence.size() == frame.depth_m.size();
  const size_t stride = size_t(ctx->stride), first = offset % stride;
  size_t valid = 0;
  for (int v = grid / 2; v < h; v += grid)
    for (int u = grid / 2; u < w; u += grid) {
      const size_t i = size_t(v) * size_t(w) + size_t(u);
      const double d = frame.depth_m[i];
      if (!(d >= params_.min_range && d <= params_.max_range)) continue;
      if (has_conf && frame.confidence[i] < params_.min_confidence) continue;
      if (valid++ % stride == first)
        ctx->points.push_back(
            {frame.world_T_camera * pixelToCamera(frame.camera, u, v, d), SessionPoint::kNoMatch});
    }
  if (ctx->points.size() <= params_.max_session_points) return;
  // Full: keep every other point, and from now on take half as many of each frame, so every
  // frame seen so far keeps about the same weight. Once a frame gives a single point the stride
  // stops growing: in a pass of hours the older frames then fade, half at each thinning.
  size_t kept = 0;
  for (size_t i = 0; i < ctx->points.size(); i += 2) ctx->points[kept++] = ctx->points[i];
  ctx->points.resize(kept);
  if (ctx->stride < std::max(1, params_.max_points)) ctx->stride *= 2;
}

AlignmentStep SessionAligner::solve(size_t offset, Context* ctx,
                                    Eigen::Isometry3d* correction) const {
  AlignmentStep step;
  std::vector<SessionPoint>& points = ctx->points;
  Reference& reference = *ctx->reference;
  if (int(points.size()) < params_.min_pairs) return step;
  // Looking a point up in the reference is what costs, so each solve looks up at most
  // solve_points of them, evenly over the pass and a different share each time (offset); the
  // others keep the reference point they were last matched to (a plane through it: a match a
  // few millimetres stale is still the same surface, and the distance gate drops the rest). So
  // every solve fits all the pass's points at the cost of aligning one frame, and none stalls
  // the frame it runs on.
  const size_t budget = std::max<size_t>(1, size_t(params_.solve_points));
  const size_t stride = (points.size() + budget - 1) / budget;
  const size_t first = offset % stride;
  const Eigen::Isometry3d before = *correction;
  Eigen::Isometry3d c = *correction;
  for (int iter = 0; iter < params_.iterations; ++iter) {
    const double max_d = iter == 0 ? params_.max_distance : 0.6 * params_.max_distance;
    Eigen::Matrix<double, 6, 6> hessian = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> gradient = Eigen::Matrix<double, 6, 1>::Zero();
    int pairs = 0;
    double sum_r2 = 0;
    for (size_t k = 0; k < points.size(); ++k) {
      SessionPoint& sp = points[k];
      const Eigen::Vector3d p = c * sp.position;
      if (k % stride == first) {
        const Eigen::Vector3f pf = p.cast<float>();
        uint32_t idx;
        float dist2;
        sp.match = reference.index->knnSearch(pf.data(), 1, &idx, &dist2) == 1
                       ? idx
                       : SessionPoint::kNoMatch;
      }
      if (sp.match == SessionPoint::kNoMatch) continue;
      if ((p - reference.points[sp.match].cast<double>()).squaredNorm() > max_d * max_d) continue;
      const Eigen::Vector3f* nf = reference.normal(sp.match);
      if (!nf) continue;
      const Eigen::Vector3d n = nf->cast<double>();
      const double r = n.dot(p - reference.centroids[sp.match].cast<double>());
      const double weight = std::abs(r) <= kHuberDelta ? 1.0 : kHuberDelta / std::abs(r);
      Eigen::Matrix<double, 6, 1> j;
      j << p.cross(n), n;
      hessian += weight * j * j.transpose();
      gradient += weight * j * r;
      ++pairs;
      sum_r2 += r * r;
    }
    step.pairs = pairs;
    step.rms = pairs ? std::sqrt(sum_r2 / pairs) : 0;
    if (pairs < params_.min_pairs) break;
    // Damped: a direction the view does not constrain (a single wall) stays where it was.
    hessian.diagonal().array() += 1e-6 * double(pairs);
    const Eigen::Matrix<double, 6, 1> xi = -hessian.ldlt().solve(gradient);
    if (!xi.allFinite()) break;
    const Eigen::Vector3d omega = xi.head<3>();
    Eigen::Isometry3d delta = Eigen::Isometry3d::Identity();
    const double angle = omega.norm();
    if (angle > 0) delta.linear() = Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix();
    delta.translation() = xi.tail<3>();
    c = delta * c;
    step.aligned = true;
    if (angle < 1e-5 && xi.tail<3>().norm() < 1e-5) break;
  }
  if (!step.aligned) return step;
  if (c.translation().norm() > params_.max_translation ||
      rotationDeg(c) > params_.max_rotation_deg) {
    *correction = before;  // implausible: keep what we had
    step.aligned = false;
    return step;
  }
  *correction = c;
  return step;
}

bool SessionAligner::passEnded() const {
  std::set<std::string> now;
  for (const auto& [rig, key] : rig_sessions_) now.insert(key);
  for (const auto& [key, c] : sessions_)
    if (now.count(key) == 0) return true;
  return false;
}

bool SessionAligner::settled(const DecodedFrame& frame) const {
  const std::string key = keyOf(frame);
  const auto it = sessions_.find(key);
  const auto ctx = aligning_.find(key);
  if (!params_.enabled || params_.settle_step <= 0 || it == sessions_.end() ||
      ctx == aligning_.end() || !ctx->second.reference)
    return true;
  const SessionCorrection& s = it->second;
  // A pass the aligner could not solve in its first frames keeps the rig's pose: no better one
  // is coming, so its evidence counts.
  if (!s.solved && s.frames > params_.full_frames) return true;
  return s.frames > s.unsettled_until;
}

AlignmentStep SessionAligner::align(DecodedFrame* frame, const LabelledOcTree& tree) {
  AlignmentStep step;
  if (!params_.enabled) return step;
  const std::string key = keyOf(*frame);
  SessionCorrection& session = sessions_[key];
  const int64_t seen = ++session.frames;
  rig_sessions_[frame->rig_id] = key;
  // A new session builds its reference from the map as it is now (within its first frames: a
  // session met later, whose alignment a restart from before version 6 dropped, keeps its
  // correction).
  auto found = aligning_.find(key);
  Context* ctx = found != aligning_.end()      ? &found->second
                 : seen <= params_.full_frames ? &startSession(key, frame->rig_id, tree)
                                               : nullptr;
  Eigen::Isometry3d c = session.pose;
  if (ctx && ctx->reference && !session.converged) {
    // Every frame adds its points, so the periodic solves see all of the room seen so far.
    remember(*frame, size_t(seen), ctx);
    const bool due = seen <= params_.full_frames ||
                     (params_.every_frames > 0 && seen % params_.every_frames == 0);
    // Before its first solve a pass is where the rig's tracking put it.
    bool moved = !session.solved;
    if (due) {
      step = solve(size_t(seen), ctx, &c);
      if (step.aligned) {
        // How far this solve moved what the camera sees, 2 m in front of it (raw pose here).
        const Eigen::Vector3d ahead = frame->world_T_camera * Eigen::Vector3d(0, 0, 2.0);
        moved = (c * ahead - session.pose * ahead).norm() > params_.settle_step;
        session.pose = c;
        session.solved = true;
      }
    }
    if (moved) session.unsettled_until = seen + std::max(1, params_.settle_frames) - 1;
    // Without periodic solves the schedule ends after `full_frames`: the correction is fixed,
    // and the reference and points are dropped from snapshots.
    if (seen >= params_.full_frames && params_.every_frames == 0) session.converged = true;
  }
  frame->world_T_camera = c * frame->world_T_camera;
  return step;
}

}  // namespace changemon
