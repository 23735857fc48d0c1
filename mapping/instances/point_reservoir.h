#pragma once
// A bounded uniform sample of a stream of points (reservoir sampling, Li's Algorithm L: the
// random skips make the cost grow with the points kept, not the points offered). Seeded, with
// its whole state in a few numbers, so a replay or a restart gives the same sample. Used for
// each instance's points (the paper's P_t(i) for the k-NN classifier).

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <istream>
#include <ostream>
#include <vector>

namespace changemon {

class PointReservoir {
 public:
  PointReservoir() = default;
  PointReservoir(uint32_t capacity, uint64_t seed) : capacity_(capacity), rng_(seed) {}

  void offer(const Eigen::Vector3f& p);
  // Offers count points, fetching only the ones that are kept: point_at(i) for i < count.
  template <class PointAt>
  void offerBatch(size_t count, PointAt point_at) {
    size_t i = 0;
    while (i < count && seen_ < capacity_) {
      offer(point_at(i));
      ++i;
    }
    if (i >= count) return;
    // seen_ >= capacity_: jump straight to the next point that replaces a sample.
    const uint64_t end = seen_ + (count - i);
    while (next_ <= end) {
      const size_t idx = i + static_cast<size_t>(next_ - seen_ - 1);
      replace(point_at(idx));
      i = idx + 1;
      seen_ = next_;
      advance();
    }
    seen_ = end;
  }
  // Merges another reservoir's sample as if both streams had been offered here.
  void merge(const PointReservoir& other);
  // Moves the sampled points `take` selects into a new reservoir (same capacity, seeded by
  // `seed`), for an instance split in two. Each side keeps the points that lie in it; being no
  // longer full, it takes the next offers as they come until it is, then samples on as usual.
  PointReservoir splitOff(const std::function<bool(const Eigen::Vector3f&)>& take, uint64_t seed);

  const std::vector<Eigen::Vector3f>& points() const { return points_; }
  uint64_t seen() const { return seen_; }
  uint32_t capacity() const { return capacity_; }

  void writeTo(std::ostream& os) const;
  static PointReservoir readFrom(std::istream& is);

 private:
  double uniform();  // in (0, 1)
  uint64_t nextRandom();
  void replace(const Eigen::Vector3f& p);
  void advance();  // draws the next skip

  uint32_t capacity_ = 0;
  uint64_t rng_ = 0;   // splitmix64 state
  uint64_t seen_ = 0;  // points offered so far
  uint64_t next_ = 0;  // 1-based index of the next offered point that enters the sample
  double w_ = 0;       // Algorithm L's threshold
  std::vector<Eigen::Vector3f> points_;
};

}  // namespace changemon
