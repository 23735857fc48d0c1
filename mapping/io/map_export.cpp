#include "mapping/io/map_export.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "mapping/io/atomic_file.h"

namespace changemon {
namespace {

// 20 well-separated colours (Tableau 20, without its two greys so instances never look like
// stuff).
constexpr Rgb kPalette[] = {{31, 119, 180},  {174, 199, 232}, {255, 127, 14}, {255, 187, 120},
                            {44, 160, 44},   {152, 223, 138}, {214, 39, 40},  {255, 152, 150},
                            {148, 103, 189}, {197, 176, 213}, {140, 86, 75},  {196, 156, 148},
                            {227, 119, 194}, {247, 182, 210}, {188, 189, 34}, {219, 219, 141},
                            {23, 190, 207},  {158, 218, 229}, {57, 59, 121},  {99, 121, 57}};

uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

cv::Scalar bgr(const Rgb& c) { return cv::Scalar(c[2], c[1], c[0]); }

// The largest "nice" length (1, 2 or 5 times a power of ten) not longer than `max_metres`.
double niceLength(double max_metres) {
  double best = 0.01;
  for (double decade = 0.01; decade <= 1000; decade *= 10)
    for (double f : {1.0, 2.0, 5.0})
      if (f * decade <= max_metres) best = f * decade;
  return best;
}

std::string formatMetres(double m) {
  char buf[32];
  if (m < 1.0) {
    std::snprintf(buf, sizeof buf, "%g cm", m * 100);
  } else {
    std::snprintf(buf, sizeof buf, "%g m", m);
  }
  return buf;
}

void outlinedText(cv::Mat& img, const std::string& text, cv::Point at, const cv::Scalar& color) {
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(255, 255, 255), 3,
              cv::LINE_AA);
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.4, color, 1, cv::LINE_AA);
}

}  // namespace

Rgb instanceColor(int64_t id) {
  if (id <= 0) return kStuffGrey;
  constexpr size_t n = sizeof kPalette / sizeof kPalette[0];
  return kPalette[splitmix64(static_cast<uint64_t>(id)) % n];
}

Rgb changeStateColor(int8_t state) {
  switch (state) {
    case 1:
      return {40, 170, 60};  // present
    case 2:
      return {220, 30, 30};  // removed
    case 3:
      return {245, 150, 20};  // unverified
    default:
      return {200, 200, 215};  // tentative
  }
}

std::string encodePly(const std::vector<ExportPoint>& points, PlyEncoding encoding) {
  std::string out = "ply\nformat ";
  out += encoding == PlyEncoding::kAscii ? "ascii" : "binary_little_endian";
  out += " 1.0\ncomment changemon map export: occupied voxel centres, metres\n";
  out += "element vertex " + std::to_string(points.size()) + "\n";
  out += "property float x\nproperty float y\nproperty float z\n";
  out += "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  if (encoding == PlyEncoding::kAscii) {
    char line[96];
    for (const auto& p : points) {
      int n = std::snprintf(line, sizeof line, "%.9g %.9g %.9g %u %u %u\n", p.position[0],
                            p.position[1], p.position[2], p.rgb[0], p.rgb[1], p.rgb[2]);
      out.append(line, static_cast<size_t>(n));
    }
  } else {
    static_assert(sizeof(float) == 4, "PLY floats are 4 bytes");
    out.reserve(out.size() + points.size() * 15);
    for (const auto& p : points) {
      for (float f : p.position) {
        uint32_t u;
        std::memcpy(&u, &f, 4);
        for (int i = 0; i < 4; ++i) out += static_cast<char>((u >> (8 * i)) & 0xFF);
      }
      for (uint8_t c : p.rgb) out += static_cast<char>(c);
    }
  }
  return out;
}

void writePly(const std::string& path, const std::vector<ExportPoint>& points,
              PlyEncoding encoding) {
  writeFileAtomic(path, encodePly(points, encoding));
}

TopDownInfo writeTopDownPng(const std::string& path, const std::vector<ExportPoint>& points,
                            const std::vector<ExportBox>& boxes, const TopDownOptions& options) {
  TopDownInfo info;
  // Extent of everything drawn.
  std::array<double, 3> lo, hi;
  lo.fill(std::numeric_limits<double>::infinity());
  hi.fill(-std::numeric_limits<double>::infinity());
  auto grow = [&](double x, double y, double z) {
    const double v[3] = {x, y, z};
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], v[k]);
      hi[k] = std::max(hi[k], v[k]);
    }
  };
  for (const auto& p : points) grow(p.position[0], p.position[1], p.position[2]);
  for (const auto& b : boxes) {
    grow(b.bbox_min[0], b.bbox_min[1], b.bbox_min[2]);
    grow(b.bbox_max[0], b.bbox_max[1], b.bbox_max[2]);
  }
  if (!(lo[0] <= hi[0])) {  // nothing to draw: a 1 m square around the origin
    lo = {-0.5, -0.5, -0.5};
    hi = {0.5, 0.5, 0.5};
  }
  int up = options.up_axis;
  if (up < 0 || up > 2) {
    up = 0;
    for (int k = 1; k < 3; ++k)
      if (hi[k] - lo[k] < hi[up] - lo[up]) up = k;
  }
  const int a = (up + 1) % 3, b = (up + 2) % 3;  // image right, image up
  const double half = options.voxel_size / 2;
  const double span_a = hi[a] - lo[a] + options.voxel_size;
  const double span_b = hi[b] - lo[b] + options.voxel_size;
  double mpp = options.metres_per_pixel > 0 ? options.metres_per_pixel : 0.01;
  const int max_px = std::max(16, options.max_pixels);
  mpp = std::max({mpp, span_a / max_px, span_b / max_px});
  const int margin = std::max(0, options.margin_pixels);
  const int map_w = static_cast<int>(std::ceil(span_a / mpp));
  const int map_h = static_cast<int>(std::ceil(span_b / mpp));
  info.width = map_w + 2 * margin;
  info.height = map_h + 2 * margin;
  info.up_axis = up;
  info.metres_per_pixel = mpp;

  const double origin_a = lo[a] - half, origin_b = lo[b] - half;
  auto col = [&](double x) { return margin + static_cast<int>(std::floor((x - origin_a) / mpp)); };
  auto row = [&](double y) {
    return margin + map_h - 1 - static_cast<int>(std::floor((y - origin_b) / mpp));
  };

  cv::Mat img(info.height, info.width, CV_8UC3, cv::Scalar(255, 255, 255));
  // Per pixel: priority (instances over stuff) then height, so objects stay visible on tables
  // and the highest surface of the stuff is shaded.
  std::vector<double> best(static_cast<size_t>(info.width) * info.height,
                           -std::numeric_limits<double>::infinity());
  const double top = options.max_height_above_floor > 0
                         ? std::min(hi[up], lo[up] + options.max_height_above_floor)
                         : hi[up];
  const double height_span = std::max(1e-6, top - lo[up]);
  // Map-area pixel range [first, last] covered by a voxel centred `offset` metres from the origin.
  auto cover = [&](double offset) {
    int first = static_cast<int>(std::ceil((offset - half) / mpp - 0.5));
    int last = static_cast<int>(std::ceil((offset + half) / mpp - 0.5)) - 1;
    return std::pair<int, int>(first, std::max(first, last));
  };
  for (const auto& p : points) {
    const double h = p.position[up];
    if (h > top) continue;
    const bool stuff = p.rgb == kStuffGrey;
    const double rank = (stuff ? 0.0 : 1e6) + h;
    Rgb c = p.rgb;
    if (stuff) {  // floor light, tall stuff darker
      const auto g = static_cast<uint8_t>(225 - 135 * (h - lo[up]) / height_span);
      c = {g, g, g};
    }
    // The pixels whose centres lie inside the voxel's square: neighbouring voxels tile the
    // image without gaps or overlaps whatever the float rounding of their centres.
    const auto [i0, i1] = cover(p.position[a] - origin_a);
    const auto [j0, j1] = cover(p.position[b] - origin_b);
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        const int r = margin + map_h - 1 - j, cc = margin + i;
        if (r < 0 || r >= info.height || cc < 0 || cc >= info.width) continue;
        double& slot = best[static_cast<size_t>(r) * info.width + cc];
        if (rank <= slot) continue;
        slot = rank;
        img.at<cv::Vec3b>(r, cc) = cv::Vec3b(c[2], c[1], c[0]);
      }
    }
  }
  for (const auto& box : boxes) {
    cv::Point p0(col(box.bbox_min[a]), row(box.bbox_max[b]));
    cv::Point p1(col(box.bbox_max[a]), row(box.bbox_min[b]));
    cv::rectangle(img, p0, p1, bgr(box.rgb), 1);
    std::string text = box.label.empty() ? std::to_string(box.id) : box.label;
    outlinedText(img, text, cv::Point(p0.x, std::max(10, p0.y - 3)), cv::Scalar(0, 0, 0));
  }
  // Scale bar at the bottom left, at most a quarter of the map's width long.
  info.scale_bar_metres = niceLength(std::max(0.01, 0.25 * map_w * mpp));
  const int bar_px = static_cast<int>(std::lround(info.scale_bar_metres / mpp));
  const int y = info.height - std::max(8, margin / 2);
  const int x0 = std::max(4, margin);
  cv::line(img, cv::Point(x0, y), cv::Point(x0 + bar_px, y), cv::Scalar(0, 0, 0), 2);
  cv::line(img, cv::Point(x0, y - 4), cv::Point(x0, y + 4), cv::Scalar(0, 0, 0), 1);
  cv::line(img, cv::Point(x0 + bar_px, y - 4), cv::Point(x0 + bar_px, y + 4), cv::Scalar(0, 0, 0),
           1);
  outlinedText(img, formatMetres(info.scale_bar_metres), cv::Point(x0 + bar_px + 6, y + 4),
               cv::Scalar(0, 0, 0));

  std::vector<uchar> png;
  if (!cv::imencode(".png", img, png)) throw FileError("encode PNG for", path, EINVAL);
  writeFileAtomic(path, std::string(png.begin(), png.end()));
  return info;
}

}  // namespace changemon
