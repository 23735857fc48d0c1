#pragma once
// Which evidence positions of one instance this pass sees gone along the rays on which an
// earlier pass saw them present: the part of an instance whose object left while the rest stayed
// (two books under one instance, one of them taken away), which the whole-instance evidence cannot
// decide on because the neighbour's surface keeps supporting it.
//
// The comparison is per ray direction because a position's evidence depends on where it is seen
// from. A position on the rim of a cup, or on mask bleed beside a book, reads "seen through" from
// one side and "present" from another in every pass; comparing all of one pass's evidence with
// all of another's calls those changes. A position whose object went is seen through now along
// the very rays that met its surface before. So a position is gone when this pass saw it gone
// (seen through, or another class there) in at least min_gone_frames frames along rays within
// max_angle of a ray along which an earlier pass saw it present, along which neither an earlier
// pass saw it gone nor this pass saw it present.
//
// A present seen coarsely (record's `coarse`: the detector's depth tolerance there is wider than
// a thin object, as from a few metres away, where the side of the book beside a removed one lies
// within it) cannot tell the position's object from its neighbour. It neither cancels nor blocks
// the gone counts along its ray (nor counts for a split part's return along them, as in
// backAlongGoneRays); instead this pass must see the position gone in at least
// gone_per_coarse_present times as many frames as it saw it coarsely present. An earlier pass's
// coarse presents count as presents. Traced on living_room-default: book 24, removed, held by an
// instance that also covers books 25 and 26; the later pass saw its positions through 15-40
// times from 2 m after 2-4 supports from 3 m (tolerance 8.8 cm) along the same rays.
//
// It also counts, per position, the frames of the earlier passes that saw it present and gone,
// in any direction: a position those passes already saw gone often (mask bleed onto the shelf
// under a book, an instance that took in a strip of the wall) shows no change when this pass
// sees it gone again (mostlyGoneBefore).
//
// Kept per evidence position (the detector's footprint subsample: surface points of the
// instance, which lie on one object each, where a voxel at the seam between two books holds
// both). Directions are kept as a set of cells on the sphere (a cube map of 96 cells, about 22
// degrees each), so a position remembers every side it was seen from in a few words.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <istream>
#include <ostream>
#include <vector>

namespace changemon {

// Directions as cells of a cube map: 6 faces of 4 x 4 cells.
constexpr int kDirectionCells = 96;
using DirectionSet = std::array<uint64_t, 2>;  // one bit per cell
int directionCell(const Eigen::Vector3f& unit);
Eigen::Vector3f directionCellCentre(int cell);

struct RayChangeParams {
  int min_gone_frames = 2;     // frames of this pass that saw a position gone along such rays
  int min_part_positions = 5;  // the smallest part split off (positions)
  // ... and the fewest voxels its positions lie in: a part in one or two voxels is a sliver along
  // an edge, smaller than any monitored object's face.
  int min_part_voxels = 3;
  double voxel_size = 0.02;     // m: the map's
  double link_distance = 0.03;  // m: positions this close are one part
  // Gone frames a position needs per frame of this pass that saw it coarsely present.
  int gone_per_coarse_present = 4;

  // Rays whose cells' centres are within max_angle_deg of each other see the same side of a
  // surface (30 degrees by default).
  void setMaxAngle(double max_angle_deg);
  const DirectionSet& near(int cell) const { return near_[size_t(cell)]; }

 private:
  std::array<DirectionSet, kDirectionCells> near_ = nearTable(30);
  static std::array<DirectionSet, kDirectionCells> nearTable(double max_angle_deg);
};

class RayChangeMemory {
 public:
  using Key = std::array<int32_t, 3>;  // a position in millimetres (keyOf)
  static Key keyOf(const Eigen::Vector3f& position);
  static Eigen::Vector3f positionOf(const Key& key);

  // One frame's evidence at one position: present (support) or gone (seen through, another class),
  // seen along `dir` (unit vector, camera to position), at sensor time `utime`; `coarse` marks a
  // present seen at a depth tolerance too wide to tell a thin object from its neighbour (above).
  void record(const Key& key, const Eigen::Vector3f& dir, bool present, int64_t utime,
              const RayChangeParams& params, bool coarse = false);
  // A new pass: this pass's rays become the earlier passes' rays.
  void startPass();

  bool gone(const Key& key, const RayChangeParams& params) const;
  // Whether the earlier passes saw the position gone in at least `min_frames` frames and at least
  // `share` of the frames that saw it at all.
  bool mostlyGoneBefore(const Key& key, int min_frames, double share) const;
  // Forgets the earlier passes' frame counts (the object came back: its absence then says
  // nothing about the next time it goes).
  void forgetEarlierFrames();
  // The largest set of gone positions linked by steps of at most link_distance (ascending keys),
  // empty when smaller than min_part_positions or in fewer than min_part_voxels voxels of its
  // own (a voxel also holding a position this pass saw present is the seam with the rest).
  std::vector<Key> gonePart(const RayChangeParams& params) const;
  // Positions this pass saw present along some ray (ascending).
  std::vector<Key> presentNowKeys() const;
  // Positions seen present again, in at least `frames` frames, along rays near the ones that
  // saw them gone (a removed part put back).
  int32_t backAlongGoneRays(int32_t frames) const;
  // Moves `keys` (ascending) out of this memory into the returned one (a part split off).
  RayChangeMemory extract(const std::vector<Key>& keys);
  // First frame of this pass that saw any of `keys` gone along an earlier-present ray (0: none),
  // and the fewest such frames any of them had.
  int64_t firstGoneUtime(const std::vector<Key>& keys) const;
  int32_t minGoneFrames(const std::vector<Key>& keys) const;
  // Last frame of an earlier pass that saw any of `keys` present (0: none).
  int64_t lastPresentUtime(const std::vector<Key>& keys) const;

  void writeTo(std::ostream& os) const;
  static RayChangeMemory readFrom(std::istream& is);  // throws std::runtime_error

 private:
  struct PositionRays {
    Key key{};
    DirectionSet earlier_present{}, earlier_gone{}, now_present{}, now_gone{};
    DirectionSet now_present_coarse{};  // this pass's coarse presents (version 3)
    // This pass's frames that saw it gone along a ray an earlier pass saw it present on (and
    // this pass not), by direction cell: a later present ray near one cancels its count.
    std::array<uint8_t, 4> gone_cell{}, gone_count{};
    // For a part split off (extract): the cells of the rays that counted it gone then, and the
    // frames since that saw it present along a ray near one of them (the reverse change).
    DirectionSet gone_counted{};
    uint8_t back_frames = 0;
    int64_t first_gone_utime = 0;
    int64_t last_present_utime = 0;  // in an earlier pass
    int64_t now_present_utime = 0;   // in this pass
    // Frames that saw it present or gone, any direction (saturating; version 2).
    uint16_t earlier_present_frames = 0, earlier_gone_frames = 0;  // the earlier passes
    uint16_t now_present_frames = 0, now_gone_frames = 0;          // this pass
    uint16_t now_coarse_frames = 0;  // of now_present_frames, the coarse ones (version 3)
  };
  static int32_t goneFrames(const PositionRays& v);
  // This pass saw it present, coarsely or not.
  static bool seenPresentNow(const PositionRays& v);
  // Seen gone in enough frames: min_gone_frames, and gone_per_coarse_present per coarse present.
  static bool goneEnough(const PositionRays& v, const RayChangeParams& params);
  void erase(const std::vector<Key>& keys);  // ascending
  PositionRays* find(const Key& key);
  const PositionRays* find(const Key& key) const;

  std::vector<PositionRays> positions_;  // sorted by key
};

}  // namespace changemon
