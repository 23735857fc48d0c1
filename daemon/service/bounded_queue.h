#pragma once
// The hand-off between the LCM receiver and the worker. The receiver must never block on work,
// so push() never waits: when the queue is full the OLDEST waiting item is dropped (the newest
// frame is the most useful one for a live map) and counted.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>

namespace changemon {

template <class T>
class BoundedQueue {
 public:
  explicit BoundedQueue(size_t capacity) : capacity_(capacity ? capacity : 1) {}

  // Returns true if an older item had to be dropped to make room.
  bool push(T item) {
    bool dropped = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (items_.size() >= capacity_) {
        items_.pop_front();
        ++dropped_;
        dropped = true;
      }
      items_.push_back(std::move(item));
      high_water_ = std::max(high_water_, items_.size());
    }
    ready_.notify_one();
    return dropped;
  }

  // Back-pressure for inputs that must not lose frames (a file:// log): waits up to `timeout`
  // until there is room. Returns true when there is room.
  template <class Rep, class Period>
  bool waitForRoom(std::chrono::duration<Rep, Period> timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    return room_.wait_for(lock, timeout, [&] { return items_.size() < capacity_ || closed_; });
  }

  // Waits up to `timeout` for an item; nullopt on timeout or once closed and empty.
  template <class Rep, class Period>
  std::optional<T> pop(std::chrono::duration<Rep, Period> timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    ready_.wait_for(lock, timeout, [&] { return !items_.empty() || closed_; });
    if (items_.empty()) return std::nullopt;
    T item = std::move(items_.front());
    items_.pop_front();
    lock.unlock();
    room_.notify_all();
    return item;
  }

  // Wakes a waiting pop(); items already queued can still be popped (drain).
  void close() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      closed_ = true;
    }
    ready_.notify_all();
    room_.notify_all();
  }

  size_t size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return items_.size();
  }
  int64_t dropped() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return dropped_;
  }
  size_t highWater() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return high_water_;
  }
  size_t capacity() const { return capacity_; }

 private:
  const size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::condition_variable room_;
  std::deque<T> items_;
  int64_t dropped_ = 0;
  size_t high_water_ = 0;
  bool closed_ = false;
};

}  // namespace changemon
