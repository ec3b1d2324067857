// GoalQueue: FIFO order, newest-wins bound, clear.
#include "goal_queue.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

using kt_inverse::inverse_node::GoalQueue;

TEST(GoalQueue, KeepsOrder) {
  GoalQueue<int> q(4);
  EXPECT_TRUE(q.empty());
  for (int i = 1; i <= 3; ++i) EXPECT_EQ(q.push(i), 0u);
  EXPECT_EQ(q.size(), 3u);
  EXPECT_EQ(q.pop(), 1);
  EXPECT_EQ(q.pop(), 2);
  EXPECT_EQ(q.pop(), 3);
  EXPECT_TRUE(q.empty());
}

TEST(GoalQueue, NewestWinWhenFull) {
  GoalQueue<int> q(3);
  std::size_t dropped = 0;
  for (int i = 1; i <= 10; ++i) dropped += q.push(i);
  EXPECT_EQ(dropped, 7u);
  EXPECT_EQ(q.size(), 3u);
  EXPECT_EQ(q.pop(), 8);
  EXPECT_EQ(q.pop(), 9);
  EXPECT_EQ(q.pop(), 10);
}

TEST(GoalQueue, CapacityOne) {
  GoalQueue<int> q(1);
  EXPECT_EQ(q.push(1), 0u);
  EXPECT_EQ(q.push(2), 1u);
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
