#include "mapping/simulation/simulator.h"

#include <cstring>
#include <map>
#include <set>
#include <stdexcept>

#include "mapping/simulation/scene_presets.h"
#include "mapping/simulation/sim_random.h"

namespace changemon::sim {

namespace {
template <class T>
void appendLittleEndian(const std::vector<T>& values, std::vector<uint8_t>* out) {
  out->resize(values.size() * sizeof(T));
  // The supported hosts are little-endian (x86-64, aarch64), the wire format is too.
  if (!values.empty()) std::memcpy(out->data(), values.data(), out->size());
}
// The slab of a room face (wall, floor, ceiling), 1 cm thick on the inside of the room.
Eigen::AlignedBox3d roomFaceBox(const Scene& scene, int32_t gt_id) {
  Eigen::AlignedBox3d box = scene.room;
  for (int f = 0; f < 6; ++f) {
    const int index = scene.room_face_object[f];
    if (index < 0 || scene.objects[index].gt_id != gt_id) continue;
    const int axis = f / 2;
    if (f % 2 == 0)
      box.max()[axis] = box.min()[axis] + 0.01;
    else
      box.min()[axis] = box.max()[axis] - 0.01;
  }
  return box;
}
// One pass's measures of a place into the ground truth's per-session maps.
void recordVisibility(const ObjectVisibility& v, const std::string& session,
                      std::map<std::string, double>* visible_fraction,
                      std::map<std::string, int64_t>* first_observed_utime,
                      std::map<std::string, int32_t>* first_observed_frame) {
  (*visible_fraction)[session] = v.visible_fraction;
  if (v.first_frame < 0) return;
  (*first_observed_frame)[session] = v.first_frame;
  (*first_observed_utime)[session] = v.first_utime;
}
}  // namespace

std::string sessionName(int session) { return "t" + std::to_string(session); }

void SimOptions::setNoiseLevel(const std::string& level) {
  if (level == "clean") {
    depth = DepthNoise::clean();
    segmenter = SegmenterNoise::clean();
    changes.registration_error_m = 0;
    changes.registration_error_deg = 0;
  } else if (level == "default") {
    depth = DepthNoise();
    segmenter = SegmenterNoise();
    changes.registration_error_m = ChangeOptions().registration_error_m;
    changes.registration_error_deg = ChangeOptions().registration_error_deg;
  } else if (level == "heavy") {
    depth = DepthNoise();
    depth.sigma_base_m *= 2;
    depth.sigma_quadratic *= 2;
    depth.mixed_pixel_rate = 0.8;
    depth.invalid_rate = 0.01;
    depth.medium_rate = 0.08;
    segmenter = SegmenterNoise();
    segmenter.miss_rate = 0.15;
    segmenter.wrong_class_rate = 0.06;
    segmenter.split_rate = 0.06;
    segmenter.boundary_rate = 0.9;
    segmenter.boundary_max_px = 3;
    segmenter.spurious_per_frame = 1.0;
    segmenter.stuff_miss_rate = 0.05;
    changes.registration_error_m = 0.03;
    changes.registration_error_deg = 1.0;
  } else {
    throw std::invalid_argument("unknown noise level '" + level +
                                "' (known: clean, default, heavy)");
  }
}

void SimOptions::validate() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument(what); };
  if (frames_per_session < 1 || frames_per_session > 100000)
    fail("frames_per_session must be in 1..100000, got " + std::to_string(frames_per_session));
  if (sessions < 2 || sessions > 10)
    fail("sessions must be in 2..10, got " + std::to_string(sessions));
  if (fps != 30 && fps != 60) fail("fps must be 30 or 60, got " + std::to_string(fps));
  if (camera.width < 8 || camera.height < 8 || camera.width > 4096 || camera.height > 4096 ||
      !(camera.fx > 0) || !(camera.fy > 0))
    fail("camera intrinsics out of range");
  if (!(changes.registration_error_m >= 0 && changes.registration_error_m <= 1))
    fail("registration_error_m must be in 0..1 m");
  if (!(changes.registration_error_deg >= 0 && changes.registration_error_deg <= 45))
    fail("registration_error_deg must be in 0..45 deg");
  if (!(changes.remove_min_share >= 0 && changes.remove_min_share <= changes.remove_max_share &&
        changes.remove_max_share <= 1))
    fail("remove shares must satisfy 0 <= remove_min_share <= remove_max_share <= 1");
}

Simulator::Simulator(SimOptions options) : options_(std::move(options)) {
  options_.validate();
  if (options_.scene_name.empty())
    options_.scene_name = options_.preset + "-seed" + std::to_string(options_.seed);
  scenes_.push_back(buildPreset(options_.preset, options_.seed));
  changes_.emplace_back();
  std::set<int32_t> changed;
  int32_t next_id = 1;
  for (const auto& o : scenes_[0].objects) next_id = std::max(next_id, o.gt_id + 1);
  for (int s = 1; s < options_.sessions; ++s) {
    SessionChangeSet set;
    scenes_.push_back(applySessionChanges(scenes_.back(), s, options_.seed, options_.changes,
                                          &changed, &next_id, &set));
    changes_.push_back(set);
  }
  for (int s = 0; s < options_.sessions; ++s)
    coverage_.push_back(planCoverage(scenes_[s], s, options_.seed, options_.trajectory));
}

int64_t Simulator::framePeriodUs() const { return (1000000 + options_.fps / 2) / options_.fps; }

GroundTruth Simulator::groundTruthWithoutVisibility() const {
  GroundTruth gt;
  gt.scene = options_.scene_name;
  gt.preset = options_.preset;
  gt.seed = options_.seed;
  for (int s = 0; s < options_.sessions; ++s) {
    GroundTruthSession gs;
    gs.session_id = sessionName(s);
    gs.first_utime = options_.epoch_utime + s * options_.session_gap_us;
    gs.frame_period_us = framePeriodUs();
    gs.frame_count = options_.frames_per_session;
    gt.sessions.push_back(gs);
  }
  std::map<int32_t, std::string> change;
  std::map<int32_t, int> moved_in;
  for (int s = 1; s < options_.sessions; ++s) {
    for (int32_t id : changes_[s].removed) change[id] = "removed";
    for (int32_t id : changes_[s].added) change[id] = "added";
    for (int32_t id : changes_[s].moved) {
      change[id] = "moved";
      moved_in[id] = s;
    }
  }
  std::map<int32_t, GroundTruthObject> objects;
  for (int s = 0; s < options_.sessions; ++s)
    for (const SimObject& o : scenes_[s].objects) {
      auto [it, fresh] = objects.try_emplace(o.gt_id);
      GroundTruthObject& g = it->second;
      if (fresh) {
        g.gt_id = o.gt_id;
        g.category = o.category;
        g.monitored = o.monitored;
        g.is_thing = o.is_thing;
        Eigen::AlignedBox3d box = o.parts.empty() ? roomFaceBox(scenes_[s], o.gt_id) : o.aabb();
        g.bbox_min = box.min();
        g.bbox_max = box.max();
        auto c = change.find(o.gt_id);
        g.change = c == change.end() ? "no_change" : c->second;
      }
      auto m = moved_in.find(o.gt_id);
      if (m != moved_in.end() && s == m->second) {
        const Eigen::AlignedBox3d box = o.aabb();
        g.moved_to_min = box.min();
        g.moved_to_max = box.max();
        g.moved_in = sessionName(s);
      }
      g.present_in.push_back(sessionName(s));
    }
  for (auto& [id, g] : objects) gt.objects.push_back(std::move(g));
  return gt;
}

GroundTruth Simulator::run(const FrameSink& sink) const {
  GroundTruth gt = groundTruthWithoutVisibility();
  // Surface samples of every thing, from the first pass it is in (a moved object keeps its
  // former surface: the removal side of the move is what the later pass must observe).
  std::map<int32_t, std::vector<SurfacePoint>> surfaces;
  std::map<int32_t, int> moved_in;
  for (int s = 1; s < options_.sessions; ++s)
    for (int32_t id : changes_[s].moved) moved_in[id] = s;
  for (int s = 0; s < options_.sessions; ++s)
    for (int i = 0; i < static_cast<int>(scenes_[s].objects.size()); ++i) {
      const SimObject& o = scenes_[s].objects[i];
      if (!o.is_thing || surfaces.count(o.gt_id)) continue;
      surfaces[o.gt_id] = sampleExposedSurface(scenes_[s], i, options_.visibility);
    }
  // And a moved object's surface at its new place, from the pass it moved in: scoring the
  // addition needs how well each pass saw where it went, not where it was.
  std::map<int32_t, std::vector<SurfacePoint>> new_surfaces;
  for (const auto& [id, s] : moved_in)
    for (int i = 0; i < static_cast<int>(scenes_[s].objects.size()); ++i)
      if (scenes_[s].objects[i].gt_id == id && scenes_[s].objects[i].is_thing)
        new_surfaces[id] = sampleExposedSurface(scenes_[s], i, options_.visibility);

  const CameraIntrinsics& k = options_.camera;
  int64_t seq = 0;
  RenderedDepth render;
  std::vector<int32_t> labels;
  std::vector<uint8_t> usable;
  for (int s = 0; s < options_.sessions; ++s) {
    const Scene& scene = scenes_[s];
    std::set<int32_t> here;
    for (const auto& o : scene.objects) here.insert(o.gt_id);
    VisibilityAccumulator vis(options_.visibility), vis_new(options_.visibility);
    for (const auto& [id, points] : surfaces) {
      auto m = moved_in.find(id);
      const bool present = here.count(id) && (m == moved_in.end() || s < m->second);
      vis.addObject(id, points, present);
    }
    for (const auto& [id, points] : new_surfaces)
      vis_new.addObject(id, points, here.count(id) && s >= moved_in.at(id));
    const std::vector<Eigen::Isometry3d> poses = makeTrajectory(
        scene, coverage_[s], options_.frames_per_session, s, options_.seed, options_.trajectory);
    const Eigen::Isometry3d error = changes_[s].registration_error;
    const int64_t first_utime = gt.sessions[s].first_utime;
    for (int f = 0; f < options_.frames_per_session; ++f) {
      std::mt19937_64 depth_rng = makeRng(options_.seed, "depth", s, f);
      std::mt19937_64 seg_rng = makeRng(options_.seed, "segmenter", s, f);
      renderDepth(scene, k, poses[f], options_.depth, depth_rng, &render);
      FrameTruth truth;
      truth.session = s;
      truth.frame = f;
      truth.world_T_camera = poses[f];
      truth.scene = &scene;
      truth.render = &render;
      RawFrame raw;
      segmentFrame(scene, render.hit_object, k.width, k.height, options_.segmenter, seg_rng,
                   &labels, &raw.segments, &truth.segmentation);
      usable.resize(render.depth.size());
      for (size_t i = 0; i < usable.size(); ++i)
        usable[i] = render.depth[i] > 0 && render.confidence[i] == kConfidenceHigh;
      // As the folder readers number frames: start + round(k * 1e6 / fps).
      const int64_t utime =
          first_utime + (static_cast<int64_t>(f) * 2000000 + options_.fps) / (2 * options_.fps);
      vis.addFrame(f, utime, k, poses[f], render.true_depth, usable);
      if (!new_surfaces.empty()) vis_new.addFrame(f, utime, k, poses[f], render.true_depth, usable);

      raw.utime = utime;
      raw.rig_id = options_.rig_id;
      raw.session_id = sessionName(s);
      raw.seq = ++seq;
      raw.depth_camera = k;
      const Eigen::Matrix4d reported = (error * poses[f]).matrix();
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) raw.world_T_camera[4 * r + c] = reported(r, c);
      raw.camera_axes = static_cast<int8_t>(CameraAxes::kOpenCv);
      raw.depth_format = static_cast<int8_t>(DepthFormat::kF32Meters);
      appendLittleEndian(render.depth, &raw.depth);
      raw.confidence = render.confidence;
      raw.label_width = k.width;
      raw.label_height = k.height;
      appendLittleEndian(labels, &raw.labels);
      if (sink) sink(raw, truth);
    }
    for (auto& g : gt.objects) {
      if (!surfaces.count(g.gt_id)) continue;
      const std::string sid = sessionName(s);
      recordVisibility(vis.result(g.gt_id), sid, &g.visible_fraction, &g.first_observed_utime,
                       &g.first_observed_frame);
      if (new_surfaces.count(g.gt_id))
        recordVisibility(vis_new.result(g.gt_id), sid, &g.moved_to_visible_fraction,
                         &g.moved_to_first_observed_utime, &g.moved_to_first_observed_frame);
    }
  }
  return gt;
}

}  // namespace changemon::sim
