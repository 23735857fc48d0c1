#pragma once
// Percentiles of the most recent N durations (integration time per frame), for the status
// message. A fixed-size ring: constant memory however long the daemon runs.

#include <algorithm>
#include <vector>

namespace changemon {

class LatencyWindow {
 public:
  explicit LatencyWindow(size_t capacity = 1024) : ring_(capacity ? capacity : 1) {}

  void add(double ms) {
    ring_[next_] = ms;
    next_ = (next_ + 1) % ring_.size();
    count_ = std::min(count_ + 1, ring_.size());
  }

  // q in [0, 1], nearest-rank; 0 when empty.
  double percentile(double q) const {
    if (count_ == 0) return 0;
    std::vector<double> v(ring_.begin(), ring_.begin() + static_cast<long>(count_));
    size_t rank = static_cast<size_t>(q * static_cast<double>(count_ - 1) + 0.5);
    std::nth_element(v.begin(), v.begin() + static_cast<long>(rank), v.end());
    return v[rank];
  }
  size_t count() const { return count_; }

 private:
  std::vector<double> ring_;
  size_t next_ = 0;
  size_t count_ = 0;
};

}  // namespace changemon
