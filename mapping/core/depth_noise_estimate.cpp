#include "mapping/core/depth_noise_estimate.h"

#include <algorithm>
#include <cmath>

namespace changemon {

DepthNoiseEstimator::DepthNoiseEstimator(DepthNoiseEstimateParams params) : params_(params) {
  params_.window = std::max(3, params_.window | 1);  // odd, at least 3 (a plane has 3 unknowns)
  const int n =
      std::max(1, int(std::ceil((params_.max_range - params_.min_range) / params_.bin_m)));
  histograms_.assign(size_t(n), Histogram{});
  counts_.assign(size_t(n), 0);
  depth_sums_.assign(size_t(n), 0.0);
}

void DepthNoiseEstimator::addFrame(const DecodedFrame& frame) {
  const int w = frame.width(), h = frame.height(), win = params_.window, r = win / 2;
  const int n = win * win;
  // The offsets of a full square are orthogonal (sums of du, dv and du * dv vanish), so the
  // plane's slopes and mean are three independent sums.
  double sum_d2 = 0;
  for (int d = -r; d <= r; ++d) sum_d2 += double(d) * d * win;
  std::vector<double> inv(static_cast<size_t>(n));
  for (int v0 = 0; v0 + win <= h; v0 += win)
    for (int u0 = 0; u0 + win <= w; u0 += win) {
      bool usable = true;
      double z_lo = 1e9, z_hi = 0;
      for (int dv = 0; dv < win && usable; ++dv)
        for (int du = 0; du < win; ++du) {
          const size_t i = size_t(v0 + dv) * size_t(w) + size_t(u0 + du);
          const float z = frame.depth_m[i];
          if (!(z > 0) || frame.confidence[i] < params_.min_confidence || z < params_.min_range ||
              z > params_.max_range) {
            usable = false;
            break;
          }
          z_lo = std::min(z_lo, double(z));
          z_hi = std::max(z_hi, double(z));
          inv[size_t(dv * win + du)] = 1.0 / z;
        }
      if (!usable) continue;
      double mean = 0, su = 0, sv = 0;
      for (int dv = -r; dv <= r; ++dv)
        for (int du = -r; du <= r; ++du) {
          const double x = inv[size_t((dv + r) * win + du + r)];
          mean += x;
          su += du * x;
          sv += dv * x;
        }
      mean /= n;
      const double a = su / sum_d2, b = sv / sum_d2;
      const double z_mean = 1.0 / mean;
      if (z_hi - z_lo > params_.max_tile_rel * z_mean) {
        ++tiles_rejected_;  // an edge: two surfaces in one tile
        continue;
      }
      double ss = 0;
      for (int dv = -r; dv <= r; ++dv)
        for (int du = -r; du <= r; ++du) {
          const double e = inv[size_t((dv + r) * win + du + r)] - (a * du + b * dv + mean);
          ss += e * e;
        }
      const double sigma = z_mean * z_mean * std::sqrt(ss / (n - 3));
      const int bin = int((z_mean - params_.min_range) / params_.bin_m);
      if (bin < 0 || bin >= int(counts_.size())) continue;
      int bucket = sigma > kSigmaMin ? int(std::log10(sigma / kSigmaMin) * kBucketsPerDecade) : 0;
      bucket = std::clamp(bucket, 0, kBuckets - 1);
      ++histograms_[size_t(bin)][size_t(bucket)];
      ++counts_[size_t(bin)];
      depth_sums_[size_t(bin)] += z_mean;
      ++tiles_used_;
    }
}

double DepthNoiseEstimator::medianOf(const Histogram& hist, int64_t count) const {
  if (count <= 0) return 0;
  int64_t seen = 0;
  for (int k = 0; k < kBuckets; ++k) {
    seen += hist[size_t(k)];
    if (2 * seen >= count)
      return kSigmaMin * std::pow(10.0, (k + 0.5) / kBucketsPerDecade);  // the bucket's middle
  }
  return 0;
}

std::vector<DepthNoiseBin> DepthNoiseEstimator::bins() const {
  // The median of an RMS over k = n - 3 degrees of freedom is below sigma by the factor
  // sqrt(median(chi^2_k) / k), about sqrt((1 - 2 / (9k))^3) (Wilson-Hilferty).
  const double k = double(params_.window * params_.window - 3);
  const double unbias = 1.0 / std::sqrt(std::pow(1.0 - 2.0 / (9.0 * k), 3));
  std::vector<DepthNoiseBin> out;
  for (size_t b = 0; b < counts_.size(); ++b) {
    DepthNoiseBin bin;
    bin.depth_m = counts_[b] > 0 ? depth_sums_[b] / double(counts_[b])
                                 : params_.min_range + (double(b) + 0.5) * params_.bin_m;
    bin.tiles = counts_[b];
    bin.sigma_m = medianOf(histograms_[b], counts_[b]) * unbias;
    out.push_back(bin);
  }
  return out;
}

DepthNoiseFit DepthNoiseEstimator::fit() const {
  // sigma = base + quadratic * d^2, least squares over the bins with enough tiles, each bin
  // weighted alike (the near bins of a room hold most tiles, the far ones set the quadratic).
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  DepthNoiseFit f;
  for (const DepthNoiseBin& b : bins()) {
    if (b.tiles < params_.min_tiles) continue;
    const double x = b.depth_m * b.depth_m;
    n += 1;
    sx += x;
    sy += b.sigma_m;
    sxx += x * x;
    sxy += x * b.sigma_m;
    ++f.bins_used;
  }
  if (f.bins_used < 2) return f;
  const double det = n * sxx - sx * sx;
  if (det <= 0) return f;
  f.quadratic = (n * sxy - sx * sy) / det;
  f.base_m = (sy - f.quadratic * sx) / n;
  if (f.base_m < 0) {  // through the origin instead
    f.base_m = 0;
    f.quadratic = sxy / sxx;
  }
  if (f.quadratic < 0) {  // flat
    f.quadratic = 0;
    f.base_m = sy / n;
  }
  f.ok = true;
  return f;
}

}  // namespace changemon
