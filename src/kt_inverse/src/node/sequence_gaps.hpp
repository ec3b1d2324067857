// Counts the messages of a topic that never reached the subscriber callback, from the gaps in their header.seq.
// ROS-free. Why: roscpp and rospy number every message of a publisher's topic in header.seq (the publisher
// overwrites the field), and a message dropped anywhere between publish() and the callback (the publisher's
// outgoing queue, the subscriber's queue under a flood) leaves a gap there; nothing else tells the subscriber.
// Each publisher (caller id) has its own sequence: the first message seen of a publisher starts it (losses before
// it are not visible), and a seq that does not increase (a restarted publisher, a latched message delivered again,
// the 32-bit wrap) starts it again without counting a gap. At most `max_publishers` sequences are kept, the one
// seen least recently is forgotten for a new one, so a stream of short-lived publishers (`rostopic pub -1` is one
// anonymous node each) cannot grow memory.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace kt_inverse {
namespace inverse_node {

class SequenceGaps {
 public:
  explicit SequenceGaps(std::size_t max_publishers = 64) : max_publishers_(max_publishers) {
    if (max_publishers_ < 1) throw std::invalid_argument("SequenceGaps: max_publishers must be at least 1");
  }

  /// Message `seq` of `publisher` arrived; returns how many of that publisher's messages were lost just before it.
  std::uint64_t observe(const std::string& publisher, std::uint32_t seq) {
    ++tick_;
    auto it = last_.find(publisher);
    if (it == last_.end()) {
      if (last_.size() == max_publishers_) forgetLeastRecent();
      last_.emplace(publisher, Entry{seq, tick_});
      return 0;
    }
    Entry& e = it->second;
    const std::uint64_t gap = seq > e.seq ? static_cast<std::uint64_t>(seq - e.seq - 1) : 0;
    e.seq = seq;
    e.seen = tick_;
    lost_ += gap;
    return gap;
  }

  std::uint64_t lost() const { return lost_; }
  std::size_t publishers() const { return last_.size(); }

 private:
  struct Entry {
    std::uint32_t seq;
    std::uint64_t seen;  // tick_ of its last message
  };

  void forgetLeastRecent() {
    auto oldest = last_.begin();
    for (auto it = last_.begin(); it != last_.end(); ++it) {
      if (it->second.seen < oldest->second.seen) oldest = it;
    }
    last_.erase(oldest);
  }

  std::size_t max_publishers_;
  std::unordered_map<std::string, Entry> last_;
  std::uint64_t tick_ = 0;
  std::uint64_t lost_ = 0;
};

}  // namespace inverse_node
}  // namespace kt_inverse
