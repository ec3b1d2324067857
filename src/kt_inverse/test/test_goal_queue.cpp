// GoalQueue: FIFO order, newest-wins bound, clear.
#include "goal_queue.hpp"

#include <gtest/gtest.h>

#include <optional>
#include <stdexcept>
#include <vector>

using kt_inverse::inverse_node::GoalQueue;

TEST(GoalQueue, KeepsOrder) {
  GoalQueue<int> q(4);
  EXPECT_TRUE(q.empty());
  for (int i = 1; i <= 3; ++i) EXPECT_FALSE(q.push(i));
  EXPECT_EQ(q.size(), 3u);
  EXPECT_EQ(q.pop(), 1);
  EXPECT_EQ(q.pop(), 2);
  EXPECT_EQ(q.pop(), 3);
  EXPECT_TRUE(q.empty());
}

TEST(GoalQueue, NewestWinWhenFull) {
  GoalQueue<int> q(3);
  std::vector<int> dropped;
  for (int i = 1; i <= 10; ++i)
    if (const std::optional<int> d = q.push(i)) dropped.push_back(*d);
  EXPECT_EQ(dropped, (std::vector<int>{1, 2, 3, 4, 5, 6, 7}));
  EXPECT_EQ(q.size(), 3u);
  EXPECT_EQ(q.pop(), 8);
  EXPECT_EQ(q.pop(), 9);
  EXPECT_EQ(q.pop(), 10);
}

TEST(GoalQueue, CapacityOne) {
  GoalQueue<int> q(1);
  EXPECT_FALSE(q.push(1));
  EXPECT_EQ(q.push(2), 1);
  EXPECT_EQ(q.pop(), 2);
}

TEST(GoalQueue, ClearAndMisuse) {
  GoalQueue<int> q(2);
  q.push(1);
  q.clear();
  EXPECT_TRUE(q.empty());
  EXPECT_THROW(q.pop(), std::logic_error);
  EXPECT_THROW(GoalQueue<int>(0), std::invalid_argument);
}
