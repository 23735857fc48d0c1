#pragma once
// Files a person can look at: a PLY point cloud of the map's occupied voxel centres and a PNG
// top-down view with instance boxes, ids and a metric scale bar. These writers take plain lists
// (points with colours, boxes) so they do not depend on the octree or registry types;
// `changemon export` assembles the lists from a loaded state. Files are written with
// writeFileAtomic (throws FileError naming the path).

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace changemon {

using Rgb = std::array<uint8_t, 3>;

struct ExportPoint {
  std::array<float, 3> position{};  // world, metres
  Rgb rgb{};
};

struct ExportBox {
  int64_t id = 0;
  std::string label;  // drawn next to the box, e.g. "17 book"
  std::array<double, 3> bbox_min{};
  std::array<double, 3> bbox_max{};
  Rgb rgb{};
};

// --- colours -------------------------------------------------------------------------------
// Stuff (walls, floor, tables) and voxels of no instance.
constexpr Rgb kStuffGrey{150, 150, 150};
// A fixed palette indexed by a hash of the id, so an instance keeps its colour across exports
// and neighbouring ids differ; id <= 0 gives kStuffGrey.
Rgb instanceColor(int64_t id);
// Colouring by change state, with instance_t's state constants (0 tentative, 1 present,
// 2 removed, 3 unverified): present green, removed red, unverified orange, tentative light grey.
Rgb changeStateColor(int8_t state);

// --- PLY -----------------------------------------------------------------------------------
enum class PlyEncoding { kAscii, kBinaryLittleEndian };
// "ply ... element vertex N, property float x/y/z, uchar red/green/blue ... end_header" + data.
std::string encodePly(const std::vector<ExportPoint>& points, PlyEncoding encoding);
void writePly(const std::string& path, const std::vector<ExportPoint>& points,
              PlyEncoding encoding);

// --- top-down PNG --------------------------------------------------------------------------
struct TopDownOptions {
  int up_axis = -1;                // 0 x, 1 y, 2 z; -1: the axis of least extent (a room's height)
  double voxel_size = 0.02;        // m: each point is drawn as a square of this size
  double metres_per_pixel = 0.01;  // scale; raised when the image would exceed max_pixels
  int max_pixels = 2400;           // largest width or height of the map area
  int margin_pixels = 40;          // white border around the map area (room for the scale bar)
  // Points higher than this above the lowest point are left out, so the ceiling does not hide
  // the room (up is the positive direction of up_axis); <= 0 keeps everything.
  double max_height_above_floor = 2.2;
};

struct TopDownInfo {
  int width = 0, height = 0;  // image size in pixels
  int up_axis = 2;
  double metres_per_pixel = 0;
  double scale_bar_metres = 0;  // length of the drawn scale bar
};

// Projects the points onto the floor plane (the highest point per pixel wins), draws each box's
// floor rectangle with its label, and a scale bar. Viewed from above: image right is the first
// horizontal axis (up+1 mod 3), image up the second (up+2 mod 3). An empty list gives a small
// blank image with the scale bar.
TopDownInfo writeTopDownPng(const std::string& path, const std::vector<ExportPoint>& points,
                            const std::vector<ExportBox>& boxes, const TopDownOptions& options);

}  // namespace changemon
