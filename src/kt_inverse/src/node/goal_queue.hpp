// A bounded FIFO of goals in which the newest win: pushing into a full queue drops the oldest entry. ROS-free.
// Why newest-wins: a goal stream (teleoperation, a planner re-publishing) describes where the tip should be now;
// stale goals are worth less than fresh ones, and a bounded queue keeps a goal flood from growing memory or delay.
#pragma once

#include <cstddef>
#include <deque>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

namespace kt_inverse {
namespace inverse_node {

template <typename T>
class GoalQueue {
 public:
  explicit GoalQueue(std::size_t capacity) : capacity_(capacity) {
    if (capacity_ < 1) throw std::invalid_argument("GoalQueue: the capacity must be at least 1");
  }

  /// Appends `item`; returns the oldest entry when it was dropped to make room.
  std::optional<T> push(T item) {
    std::optional<T> dropped;
    if (items_.size() == capacity_) {
      dropped = std::move(items_.front());
      items_.pop_front();
    }
    items_.push_back(std::move(item));
    return dropped;
  }

  /// Removes and returns the oldest entry; the queue must not be empty.
  T pop() {
    if (items_.empty()) throw std::logic_error("GoalQueue::pop on an empty queue");
    T item = std::move(items_.front());
    items_.pop_front();
    return item;
  }

  /// Removes every entry for which `pred` holds; returns them, oldest first.
  template <typename Predicate>
  std::vector<T> removeIf(Predicate pred) {
    std::vector<T> removed;
    for (auto it = items_.begin(); it != items_.end();) {
      if (!pred(*it)) {
        ++it;
        continue;
      }
      removed.push_back(std::move(*it));
      it = items_.erase(it);
    }
    return removed;
  }

  void clear() { items_.clear(); }
  bool empty() const { return items_.empty(); }
  std::size_t size() const { return items_.size(); }
  std::size_t capacity() const { return capacity_; }

 private:
  std::size_t capacity_;
  std::deque<T> items_;
};

}  // namespace inverse_node
}  // namespace kt_inverse
