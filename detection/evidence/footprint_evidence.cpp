#include "detection/evidence/footprint_evidence.h"

#include <algorithm>
#include <cmath>

#include "mapping/core/depth_noise_estimate.h"
#include "mapping/core/frame_decoder.h"

namespace changemon {

FootprintEvidenceParams FootprintEvidenceParams::fromConfig(const DetectionConfig& config) {
  FootprintEvidenceParams p;
  p.depth_noise_sigmas = config.depth_noise_sigmas;
  p.depth_noise_base = config.depth_noise_base;
  p.depth_noise_quadratic = config.depth_noise_quadratic;
  p.registration_tolerance = config.registration_tolerance;
  p.min_confidence = config.evidence_min_confidence;
  p.min_range = config.evidence_min_range;
  p.max_range = config.evidence_max_range;
  p.max_neighbourhood_px = config.mask_bleed_px;
  p.other_class_max_tolerance = config.other_class_max_tolerance;
  p.other_class_front_share = config.other_class_front_share;
  p.other_class_edge_share = config.other_class_edge_share;
  p.support_behind_shift = config.support_behind_shift;
  p.support_behind_share = config.support_behind_share;
  p.support_behind_sigmas = config.support_behind_sigmas;
  return p;
}

EvidenceFrame::EvidenceFrame(const DecodedFrame& frame, const FootprintEvidenceParams& params,
                             const std::vector<uint32_t>* segment_instances,
                             std::function<bool(uint32_t, uint32_t)> distinct)
    : frame_(frame),
      params_(params),
      camera_T_world_(frame.world_T_camera.inverse()),
      segment_instances_(segment_instances),
      distinct_(std::move(distinct)) {
  // Pixel centres span u in [-0.5, width - 0.5]: x / z between these slopes, likewise y.
  const CameraIntrinsics& k = frame.camera;
  if (k.fx > 0 && k.fy > 0) {
    const double x_lo = (-0.5 - k.cx) / k.fx, x_hi = (k.width - 0.5 - k.cx) / k.fx;
    const double y_lo = (-0.5 - k.cy) / k.fy, y_hi = (k.height - 0.5 - k.cy) / k.fy;
    side_normals_ = {
        Eigen::Vector3d(1, 0, -x_lo).normalized(), Eigen::Vector3d(-1, 0, x_hi).normalized(),
        Eigen::Vector3d(0, 1, -y_lo).normalized(), Eigen::Vector3d(0, -1, y_hi).normalized()};
  }
}

const std::vector<uint8_t>& EvidenceFrame::categoryMask(const std::string& category) const {
  for (const auto& [name, mask] : masks_)
    if (name == category) return mask;
  std::vector<uint8_t> mask(frame_.segments.size(), 0);
  for (size_t i = 0; i < frame_.segments.size(); ++i)
    mask[i] = frame_.segments[i].category == category ? 1 : 0;
  masks_.emplace_back(category, std::move(mask));
  return masks_.back().second;
}

bool EvidenceFrame::sphereMayBeInView(const Eigen::Vector3d& world_centre, double radius) const {
  const Eigen::Vector3d p = camera_T_world_ * world_centre;
  if (p.z() + radius < params_.min_range || p.z() - radius > params_.max_range) return false;
  // The four side planes of the image's frustum through the camera centre, inward normals.
  for (const Eigen::Vector3d& n : side_normals_)
    if (n.dot(p) < -radius) return false;
  return true;
}

bool EvidenceFrame::boxMayBeInView(const Eigen::AlignedBox3d& world_box) const {
  if (world_box.isEmpty()) return false;
  // One transform rejects most boxes out of view (the cost per frame then grows with the
  // instances in view, not with all instances); the corners decide for the rest.
  if (!sphereMayBeInView(world_box.center(), 0.5 * world_box.diagonal().norm())) return false;
  const CameraIntrinsics& k = frame_.camera;
  double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
  int in_front = 0, too_far = 0;
  for (int c = 0; c < 8; ++c) {
    Eigen::Vector3d corner = world_box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c));
    Eigen::Vector3d p = camera_T_world_ * corner;
    if (p.z() > params_.max_range) ++too_far;
    double u, v;
    if (p.z() < params_.min_range || !cameraToPixel(k, p, &u, &v)) continue;
    ++in_front;
    umin = std::min(umin, u), umax = std::max(umax, u);
    vmin = std::min(vmin, v), vmax = std::max(vmax, v);
  }
  if (too_far == 8 || in_front == 0) return false;
  // Some corners behind the camera: the box may straddle the image plane; let the per-voxel
  // test decide rather than reason about clipped projections.
  if (in_front < 8) return true;
  return umax >= -0.5 && vmax >= -0.5 && umin <= k.width - 0.5 && vmin <= k.height - 0.5;
}

double surfaceTolerance(const FootprintEvidenceParams& params, double depth, double voxel_size) {
  const double sigma =
      depthNoiseSigma(params.depth_noise_base, params.depth_noise_quadratic, depth);
  return params.depth_noise_sigmas * sigma + 0.5 * voxel_size + params.registration_tolerance;
}

namespace {

// What the pixels around one voxel's projection say about it.
struct Neighbourhood {
  int valid = 0, behind = 0, front = 0;
  int at_class = 0, at_other = 0, at_unlabelled = 0;
  int at_other_instance = 0;  // the class, but a segment of another instance
  bool class_near = false;    // the instance's class somewhere in the neighbourhood, any depth
  bool centre_valid = false;
  double at_class_behind = 0;  // summed depth of the at_class pixels behind the voxel (m)
};

VoxelEvidence classify(const Neighbourhood& n, bool other_class_is_evidence, double edge_share) {
  if (n.at_class > 0) return VoxelEvidence::kSupport;
  if (n.valid == 0 || (!n.centre_valid && 2 * n.valid < 3)) return VoxelEvidence::kUnobserved;
  if (n.at_other_instance > 0) return VoxelEvidence::kOtherObject;
  int at = n.at_other + n.at_unlabelled;
  if (at > 0) {
    // The surface is at the voxel but not labelled as the instance. With the instance's class
    // right next to it this is most likely mask bleed: no evidence either way.
    if (n.class_near || n.at_unlabelled > n.at_other || !other_class_is_evidence)
      return VoxelEvidence::kUnlabelledSurface;
    // An occluder's edge (FootprintEvidenceParams::other_class_edge_share).
    if (edge_share > 0 && n.front > 0 && n.front >= edge_share * n.at_other)
      return VoxelEvidence::kOccluded;
    return VoxelEvidence::kOtherClass;
  }
  if (n.front == 0) return VoxelEvidence::kSeenThrough;  // every valid pixel is behind it
  return VoxelEvidence::kOccluded;                       // something in front (or an edge)
}

}  // namespace

FootprintEvidence evaluateFootprint(const EvidenceFrame& frame, const std::string& category,
                                    const std::vector<Eigen::Vector3f>& voxels, double voxel_size,
                                    std::vector<VoxelEvidence>* per_voxel, uint32_t instance_id) {
  const DecodedFrame& f = frame.frame();
  const FootprintEvidenceParams& params = frame.params();
  const std::vector<uint8_t>& mask = frame.categoryMask(category);
  const int w = f.width(), h = f.height();
  const bool has_labels = f.segment_index.size() == static_cast<size_t>(w) * h;
  const bool has_confidence = f.confidence.size() == static_cast<size_t>(w) * h;
  const Eigen::Isometry3d& T = frame.cameraTWorld();
  const int r = std::max(0, params.max_neighbourhood_px);

  FootprintEvidence out;
  std::vector<size_t> support_behind;  // supported voxels whose surface lies behind them
  std::vector<uint8_t> segment_kind(f.segments.size(), 0);
  if (per_voxel) per_voxel->assign(voxels.size(), VoxelEvidence::kUnobserved);
  for (size_t i = 0; i < voxels.size(); ++i) {
    VoxelEvidence e = VoxelEvidence::kUnobserved;
    Eigen::Vector3d p = T * voxels[i].cast<double>();
    double u, v;
    if (p.z() >= params.min_range && p.z() <= params.max_range &&
        cameraToPixel(f.camera, p, &u, &v)) {
      const int iu = static_cast<int>(std::lround(u)), iv = static_cast<int>(std::lround(v));
      if (iu >= 0 && iv >= 0 && iu < w && iv < h) {
        const double z = p.z();
        const double tol = surfaceTolerance(params, z, voxel_size);
        const double other_front = params.other_class_front_share * tol;
        const double behind_limit =
            std::max(params.support_behind_shift,
                     params.support_behind_sigmas *
                         depthNoiseSigma(params.depth_noise_base, params.depth_noise_quadratic, z));
        Neighbourhood n;
        for (int y = std::max(0, iv - r); y <= std::min(h - 1, iv + r); ++y) {
          for (int x = std::max(0, iu - r); x <= std::min(w - 1, iu + r); ++x) {
            const size_t q = static_cast<size_t>(y) * w + x;
            const int seg = has_labels ? f.segment_index[q] : -1;
            const bool is_class = seg >= 0 && static_cast<size_t>(seg) < mask.size() && mask[seg];
            n.class_near |= is_class;
            const float d = f.depth_m[q];
            if (!(d > 0) || (has_confidence && f.confidence[q] < params.min_confidence)) continue;
            ++n.valid;
            if (x == iu && y == iv) n.centre_valid = true;
            const double diff = d - z;
            if (diff > tol) {
              ++n.behind;
            } else if (diff < -tol) {
              ++n.front;
            } else if (is_class) {
              // Once per segment and instance: 0 unknown, 1 own class, 2 another object.
              uint8_t& kind = segment_kind[size_t(seg)];
              if (kind == 0)
                kind = instance_id && frame.segmentIsOtherObject(seg, instance_id) ? 2 : 1;
              if (kind == 2) {
                ++n.at_other_instance;
              } else {
                ++n.at_class;
                n.at_class_behind += diff;
              }
            } else if (seg >= 0) {
              if (diff < -other_front)
                ++n.front;  // another object in front of it (see the header)
              else
                ++n.at_other;
            } else {
              ++n.at_unlabelled;
            }
          }
        }
        e = classify(n, tol <= params.other_class_max_tolerance, params.other_class_edge_share);
        if (e == VoxelEvidence::kSupport && params.support_behind_shift > 0 &&
            n.at_class_behind > behind_limit * n.at_class)
          support_behind.push_back(i);
      }
    }
    switch (e) {
      case VoxelEvidence::kUnobserved:
        ++out.unobserved;
        break;
      case VoxelEvidence::kOccluded:
        ++out.occluded;
        break;
      case VoxelEvidence::kSupport:
        ++out.support;
        break;
      case VoxelEvidence::kSeenThrough:
        ++out.seen_through;
        break;
      case VoxelEvidence::kOtherClass:
        ++out.other_class;
        break;
      case VoxelEvidence::kUnlabelledSurface:
        ++out.unlabelled_surface;
        break;
      case VoxelEvidence::kOtherObject:
        ++out.other_object;
        break;
    }
    if (per_voxel) (*per_voxel)[i] = e;
  }
  // Most of the support lies behind the instance: the frame sees the layer under it, not it.
  if (!support_behind.empty() &&
      double(support_behind.size()) > params.support_behind_share * double(out.support)) {
    const auto n = static_cast<int32_t>(support_behind.size());
    out.support -= n;
    out.seen_through += n;
    if (per_voxel)
      for (size_t i : support_behind) (*per_voxel)[i] = VoxelEvidence::kSeenThrough;
  }
  return out;
}

}  // namespace changemon
