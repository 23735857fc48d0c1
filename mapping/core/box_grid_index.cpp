#include "mapping/core/box_grid_index.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace changemon {
namespace {
// Cell coordinates are clamped to +-2^20 cells (+-1000 km at 1 m): beyond, boxes share the
// border cells, which stays correct (the exact box test decides) and only costs time.
constexpr int kCellLimit = 1 << 20;

int cellCoord(double x, double cell) {
  const double c = std::floor(x / cell);
  if (!(c > -kCellLimit)) return -kCellLimit;  // also NaN
  if (c >= kCellLimit - 1) return kCellLimit - 1;
  return static_cast<int>(c);
}

void eraseValue(std::vector<int64_t>* v, int64_t id) {
  auto it = std::find(v->begin(), v->end(), id);
  if (it == v->end()) return;
  *it = v->back();
  v->pop_back();
}
}  // namespace

BoxGridIndex::BoxGridIndex(double cell_size) : cell_size_(cell_size) {
  if (!(cell_size > 0) || !std::isfinite(cell_size))
    throw std::invalid_argument("BoxGridIndex: the cell size must be positive and finite");
}

int64_t BoxGridIndex::CellRange::count() const {
  int64_t n = 1;
  for (int a = 0; a < 3; ++a) n *= int64_t(hi[a]) - int64_t(lo[a]) + 1;
  return n;
}

uint64_t BoxGridIndex::packCell(int x, int y, int z) {
  const auto u = [](int c) { return uint64_t(uint32_t(c + kCellLimit)); };  // 21 bits
  return u(x) | (u(y) << 21) | (u(z) << 42);
}

BoxGridIndex::CellRange BoxGridIndex::cellsOf(const Eigen::AlignedBox3d& box) const {
  CellRange r;
  for (int a = 0; a < 3; ++a) {
    r.lo[a] = cellCoord(box.min()[a], cell_size_);
    r.hi[a] = cellCoord(box.max()[a], cell_size_);
  }
  return r;
}

void BoxGridIndex::link(int64_t id, const Entry& e) {
  if (e.oversized) {
    oversized_.push_back(id);
    return;
  }
  for (int x = e.cells.lo[0]; x <= e.cells.hi[0]; ++x)
    for (int y = e.cells.lo[1]; y <= e.cells.hi[1]; ++y)
      for (int z = e.cells.lo[2]; z <= e.cells.hi[2]; ++z) cells_[packCell(x, y, z)].push_back(id);
}

void BoxGridIndex::unlink(int64_t id, const Entry& e) {
  if (e.oversized) {
    eraseValue(&oversized_, id);
    return;
  }
  for (int x = e.cells.lo[0]; x <= e.cells.hi[0]; ++x)
    for (int y = e.cells.lo[1]; y <= e.cells.hi[1]; ++y)
      for (int z = e.cells.lo[2]; z <= e.cells.hi[2]; ++z) {
        auto it = cells_.find(packCell(x, y, z));
        if (it == cells_.end()) continue;
        eraseValue(&it->second, id);
        if (it->second.empty()) cells_.erase(it);
      }
}

void BoxGridIndex::set(int64_t id, const Eigen::AlignedBox3d& box) {
  if (box.isEmpty()) {
    erase(id);
    return;
  }
  Entry e;
  e.box = box;
  e.cells = cellsOf(box);
  e.oversized = e.cells.count() > kMaxCellsPerBox;
  auto it = entries_.find(id);
  if (it != entries_.end()) {
    if (it->second.cells == e.cells && it->second.oversized == e.oversized) {
      it->second.box = box;  // same cells: nothing to relink
      return;
    }
    unlink(id, it->second);
    it->second = e;
  } else {
    entries_.emplace(id, e);
  }
  link(id, e);
}

void BoxGridIndex::erase(int64_t id) {
  auto it = entries_.find(id);
  if (it == entries_.end()) return;
  unlink(id, it->second);
  entries_.erase(it);
}

void BoxGridIndex::clear() {
  entries_.clear();
  cells_.clear();
  oversized_.clear();
}

void BoxGridIndex::query(const Eigen::AlignedBox3d& region, std::vector<int64_t>* ids) const {
  ids->clear();
  if (region.isEmpty() || entries_.empty()) return;
  const auto meets = [&](int64_t id) { return entries_.at(id).box.intersects(region); };
  const CellRange r = cellsOf(region);
  if (r.count() >= static_cast<int64_t>(entries_.size())) {
    for (const auto& [id, e] : entries_)
      if (e.box.intersects(region)) ids->push_back(id);
  } else {
    for (int x = r.lo[0]; x <= r.hi[0]; ++x)
      for (int y = r.lo[1]; y <= r.hi[1]; ++y)
        for (int z = r.lo[2]; z <= r.hi[2]; ++z) {
          auto it = cells_.find(packCell(x, y, z));
          if (it == cells_.end()) continue;
          for (int64_t id : it->second)
            if (meets(id)) ids->push_back(id);
        }
    for (int64_t id : oversized_)
      if (meets(id)) ids->push_back(id);
  }
  std::sort(ids->begin(), ids->end());
  ids->erase(std::unique(ids->begin(), ids->end()), ids->end());
}

}  // namespace changemon
