#pragma once
// A panoptic segmenter run frame by frame, with the errors Detectron2 makes: fresh segment ids
// in every frame, masks that miss or bleed 1-2 px at boundaries, objects missed in some frames,
// the wrong (but plausible) class sometimes, an object split into two segments, small spurious
// segments. Stuff (wall, floor, table, shelf ...) is one segment per class, as in Detectron2's
// panoptic output; unmonitored things (tv, potted plant ...) are labelled too.

#include <cstdint>
#include <random>
#include <vector>

#include "mapping/core/frame.h"
#include "mapping/simulation/scene.h"

namespace changemon::sim {

struct SegmenterNoise {
  double miss_rate = 0.08;          // a thing is not detected in a frame
  double tiny_object_pixels = 30;   // things smaller than this in the image ...
  double tiny_miss_rate = 0.5;      // ... are missed this often instead
  double wrong_class_rate = 0.03;   // a detected thing gets a confusable class
  double split_rate = 0.03;         // a thing's mask is split into two segments
  double boundary_rate = 0.7;       // a mask's boundary is off (eroded or dilated) ...
  int boundary_max_px = 2;          // ... by 1 to this many pixels
  double spurious_per_frame = 0.3;  // expected number of small spurious segments per frame
  int spurious_max_radius_px = 5;
  double stuff_miss_rate = 0.02;  // a stuff class is left unlabelled in a frame

  static SegmenterNoise clean();  // exact masks and classes
};

struct SegmentationStats {  // what the model did in one frame, for tests and summaries
  int things_visible = 0, things_missed = 0, things_wrong_class = 0, things_split = 0;
  int spurious = 0;
};

// Labels the frame from the true object per pixel (RenderedDepth::hit_object). labels gets one
// segment id per pixel (0 = unlabelled), segments the frame's segment table.
void segmentFrame(const Scene& scene, const std::vector<int32_t>& hit_object, int width, int height,
                  const SegmenterNoise& noise, std::mt19937_64& rng, std::vector<int32_t>* labels,
                  std::vector<Segment>* segments, SegmentationStats* stats = nullptr);

}  // namespace changemon::sim
