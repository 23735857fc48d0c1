#pragma once
// A uniform grid over axis-aligned boxes, so that "which boxes meet this region" costs the grid
// cells the region covers instead of one test per box. The per-frame culls (the map's rendered
// overlap, the detector's frustum test) would otherwise visit every instance each frame, and a
// map that runs for weeks holds thousands of instances, most of them in rooms the camera is not
// in: with the index a frame's cost grows with the instances around the view, not with the map.
//
// Each box is listed in every cell it overlaps. A box spanning more than kMaxCellsPerBox cells
// (a stray voxel far off stretches an instance's box) goes on a short list that every query
// checks instead. A region covering more cells than there are boxes is answered by checking
// every box, so a query never costs more than a scan. Results are exact (boxes that intersect
// the region, faces touching included) and in ascending id order, so a caller visits instances
// in the same order as a scan of all of them would: the same events, the same bytes.

#include <Eigen/Geometry>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace changemon {

class BoxGridIndex {
 public:
  // Cells cover a few objects' worth of room (1 m: a room of 6 x 5 x 3 m is 90 cells, and the
  // view of a frame out to 5 m spans a few hundred).
  explicit BoxGridIndex(double cell_size = 1.0);

  // Adds `id` with `box`, or moves it there; an empty box removes it.
  void set(int64_t id, const Eigen::AlignedBox3d& box);
  void erase(int64_t id);
  void clear();
  size_t size() const { return entries_.size(); }
  double cellSize() const { return cell_size_; }

  // Replaces `ids` with the ids whose box intersects `region`, ascending.
  void query(const Eigen::AlignedBox3d& region, std::vector<int64_t>* ids) const;

  static constexpr int64_t kMaxCellsPerBox = 64;

 private:
  struct CellRange {
    Eigen::Array3i lo, hi;
    int64_t count() const;
    bool operator==(const CellRange& o) const { return (lo == o.lo).all() && (hi == o.hi).all(); }
  };
  struct Entry {
    Eigen::AlignedBox3d box;
    CellRange cells;
    bool oversized = false;
  };

  CellRange cellsOf(const Eigen::AlignedBox3d& box) const;
  static uint64_t packCell(int x, int y, int z);
  void link(int64_t id, const Entry& e);
  void unlink(int64_t id, const Entry& e);

  double cell_size_;
  std::unordered_map<int64_t, Entry> entries_;
  std::unordered_map<uint64_t, std::vector<int64_t>> cells_;  // packed cell -> ids
  std::vector<int64_t> oversized_;                            // ids, unordered
};

}  // namespace changemon
