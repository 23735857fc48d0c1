#include "mapping/instances/point_reservoir.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "mapping/io/binary_stream.h"

namespace changemon {

uint64_t PointReservoir::nextRandom() {
  uint64_t z = (rng_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double PointReservoir::uniform() {
  return (static_cast<double>(nextRandom() >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

void PointReservoir::advance() {
  w_ *= std::exp(std::log(uniform()) / capacity_);
  const double skip = std::floor(std::log(uniform()) / std::log1p(-w_));
  next_ += static_cast<uint64_t>(std::min(skip, 1e15)) + 1;
}

void PointReservoir::replace(const Eigen::Vector3f& p) {
  const uint64_t slot = nextRandom() % capacity_;
  points_[slot] = p;
}

void PointReservoir::offer(const Eigen::Vector3f& p) {
  if (capacity_ == 0) return;
  ++seen_;
  if (seen_ <= capacity_) {
    points_.push_back(p);
    if (seen_ == capacity_) {
      w_ = 1.0;
      next_ = seen_;
      advance();
    }
    return;
  }
  if (seen_ == next_) {
    replace(p);
    advance();
  }
}

void PointReservoir::merge(const PointReservoir& other) {
  if (other.seen_ == 0) return;
  if (seen_ + other.points_.size() <= capacity_ && other.seen_ == other.points_.size()) {
    for (const auto& p : other.points_) offer(p);
    return;
  }
  // Each output slot comes from either sample with probability proportional to the number of
  // points that sample stands for.
  std::vector<Eigen::Vector3f> a = points_, b = other.points_;
  const double na = static_cast<double>(seen_), nb = static_cast<double>(other.seen_);
  std::vector<Eigen::Vector3f> out;
  out.reserve(capacity_);
  while (out.size() < capacity_ && (!a.empty() || !b.empty())) {
    const bool take_a = b.empty() || (!a.empty() && uniform() * (na + nb) < na);
    auto& pool = take_a ? a : b;
    const size_t idx = nextRandom() % pool.size();
    out.push_back(pool[idx]);
    pool[idx] = pool.back();
    pool.pop_back();
  }
  points_ = std::move(out);
  seen_ += other.seen_;
  if (seen_ >= capacity_) {
    // Restart the skip sequence at the threshold expected after seen_ points.
    w_ = std::min(1.0, static_cast<double>(capacity_) / static_cast<double>(seen_));
    next_ = seen_;
    advance();
  }
}

PointReservoir PointReservoir::splitOff(const std::function<bool(const Eigen::Vector3f&)>& take,
                                        uint64_t seed) {
  PointReservoir part(capacity_, seed);
  std::vector<Eigen::Vector3f> kept;
  kept.reserve(points_.size());
  for (const Eigen::Vector3f& p : points_) (take(p) ? part.points_ : kept).push_back(p);
  if (part.points_.empty()) return part;
  // Neither side is full any more: each stands for the points it holds and fills up again from
  // the next offers (a replacement needs a full sample), then samples on as usual.
  points_ = std::move(kept);
  seen_ = points_.size();
  part.seen_ = part.points_.size();
  return part;
}

namespace {
constexpr char kTag[4] = {'C', 'M', 'P', 'R'};
}

void PointReservoir::writeTo(std::ostream& os) const {
  binio::putHeader(os, kTag, 1);
  binio::put(os, capacity_);
  binio::put(os, rng_);
  binio::put(os, seen_);
  binio::put(os, next_);
  binio::put(os, w_);
  binio::put<uint64_t>(os, points_.size());
  for (const auto& p : points_) {
    binio::put(os, p.x());
    binio::put(os, p.y());
    binio::put(os, p.z());
  }
}

PointReservoir PointReservoir::readFrom(std::istream& is) {
  binio::getHeader(is, kTag, 1, "point reservoir");
  PointReservoir r;
  r.capacity_ = binio::get<uint32_t>(is, "reservoir capacity");
  r.rng_ = binio::get<uint64_t>(is, "reservoir rng");
  r.seen_ = binio::get<uint64_t>(is, "reservoir seen");
  r.next_ = binio::get<uint64_t>(is, "reservoir next");
  r.w_ = binio::get<double>(is, "reservoir threshold");
  const uint64_t n = binio::get<uint64_t>(is, "reservoir point count");
  if (n > r.capacity_ || n > r.seen_)
    throw std::runtime_error("point reservoir holds more points than it may");
  r.points_.resize(n);
  for (auto& p : r.points_) {
    p.x() = binio::get<float>(is, "reservoir point");
    p.y() = binio::get<float>(is, "reservoir point");
    p.z() = binio::get<float>(is, "reservoir point");
  }
  return r;
}

}  // namespace changemon
