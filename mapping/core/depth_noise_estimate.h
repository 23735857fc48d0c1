#pragma once
// The depth sensor's noise model, measured from its own frames, so that a rig can set the
// detector's tolerance (detection.depth_noise_base and depth_noise_quadratic: sigma(d) = base +
// quadratic * d^2) to its sensor instead of guessing from a datasheet.
//
// Each frame is cut into tiles of window x window pixels. Where a tile sees one plane (a wall, a
// floor, a table top, the side of a shelf), its inverse depth is exactly linear in the pixel
// coordinates, so a least-squares plane in (u, v, 1 / z) leaves the noise as the residual;
// converted back to depth (dz = z^2 d(1/z)) its RMS is the tile's estimate of sigma at that
// depth. Tiles on an edge or a curved surface estimate too much, so each depth bin takes the
// median over its tiles (most of a room's tiles are planar), kept as a histogram so that memory
// stays fixed however long the scan. A weighted least-squares line in d^2 through the bins'
// medians gives base and quadratic. Only high-confidence depth within the range limits is used,
// as by the map and the detector.

#include <array>
#include <cstdint>
#include <vector>

#include "mapping/core/frame.h"

namespace changemon {

// The noise model the detector's tolerance and this estimate share: sigma(d) = base +
// quadratic * d^2 (m, d in m).
inline double depthNoiseSigma(double base, double quadratic, double depth) {
  return base + quadratic * depth * depth;
}

struct DepthNoiseEstimateParams {
  int window = 5;             // tile edge, pixels (odd: the plane fit is centred on a pixel)
  double bin_m = 0.25;        // depth bin width
  double min_range = 0.3;     // m: nearer tiles are left out (few in a room, mostly clutter)
  double max_range = 5.0;     // m
  int min_confidence = 2;     // lowest ARKit confidence used (high, as the map)
  int64_t min_tiles = 200;    // a bin with fewer planar tiles is not fitted
  double max_tile_rel = 0.1;  // a tile whose depth range exceeds this share of its depth: an edge
};

struct DepthNoiseBin {
  double depth_m = 0;  // mean depth of its tiles (the bin's centre when it has none)
  int64_t tiles = 0;
  double sigma_m = 0;  // median of the tiles' residual RMS (0 when no tiles)
};

struct DepthNoiseFit {
  bool ok = false;  // at least two bins with min_tiles
  double base_m = 0;
  double quadratic = 0;  // m per m^2
  int bins_used = 0;

  double sigmaAt(double depth) const { return depthNoiseSigma(base_m, quadratic, depth); }
};

class DepthNoiseEstimator {
 public:
  explicit DepthNoiseEstimator(DepthNoiseEstimateParams params = {});

  void addFrame(const DecodedFrame& frame);

  std::vector<DepthNoiseBin> bins() const;  // from min_range to max_range
  DepthNoiseFit fit() const;
  int64_t tilesUsed() const { return tiles_used_; }
  int64_t tilesRejected() const { return tiles_rejected_; }

 private:
  // Per depth bin, a histogram of the tiles' sigma on a log scale (kBuckets from kSigmaMin).
  static constexpr int kBuckets = 240;
  static constexpr double kSigmaMin = 1e-5;        // m
  static constexpr double kBucketsPerDecade = 60;  // 240 buckets: 0.01 mm to 100 mm
  using Histogram = std::array<int64_t, kBuckets>;

  double medianOf(const Histogram& h, int64_t count) const;

  DepthNoiseEstimateParams params_;
  std::vector<Histogram> histograms_;
  std::vector<int64_t> counts_;
  std::vector<double> depth_sums_;
  int64_t tiles_used_ = 0, tiles_rejected_ = 0;
};

}  // namespace changemon
