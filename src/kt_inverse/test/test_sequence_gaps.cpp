// SequenceGaps: losses counted from header.seq gaps per publisher; restarts and repeats count nothing; bounded.
#include "sequence_gaps.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

using kt_inverse::inverse_node::SequenceGaps;

TEST(SequenceGaps, CountsTheGapsOfEachPublisher) {
  SequenceGaps g;
  EXPECT_EQ(g.observe("/a", 5), 0u);  // the first message starts the sequence
  EXPECT_EQ(g.observe("/a", 6), 0u);
  EXPECT_EQ(g.observe("/a", 9), 2u);
  EXPECT_EQ(g.observe("/b", 100), 0u);  // another publisher, its own sequence
  EXPECT_EQ(g.observe("/a", 10), 0u);
  EXPECT_EQ(g.observe("/b", 110), 9u);
  EXPECT_EQ(g.lost(), 11u);
}

TEST(SequenceGaps, ARestartOrARepeatIsNoLoss) {
  SequenceGaps g;
  g.observe("/a", 41);
  EXPECT_EQ(g.observe("/a", 41), 0u);  // a latched message delivered again
  EXPECT_EQ(g.observe("/a", 0), 0u);   // the publisher restarted under the same name
  EXPECT_EQ(g.observe("/a", 2), 1u);
  EXPECT_EQ(g.observe("/a", 0xffffffffu), 0xffffffffu - 3u);
  EXPECT_EQ(g.observe("/a", 0), 0u);  // the 32-bit wrap
  EXPECT_EQ(g.lost(), 1u + 0xffffffffu - 3u);
}

TEST(SequenceGaps, KeepsAtMostMaxPublishers) {
  SequenceGaps g(2);
  g.observe("/a", 1);
  g.observe("/b", 1);
  g.observe("/a", 2);  // /b is now the least recent
  g.observe("/c", 1);  // forgets /b
  EXPECT_EQ(g.publishers(), 2u);
  EXPECT_EQ(g.observe("/a", 4), 1u);  // /a was kept
  EXPECT_EQ(g.observe("/b", 9), 0u);  // /b starts again: its gap is not visible
  for (int i = 0; i < 1000; ++i) g.observe("/anonymous_" + std::to_string(i), 0);
  EXPECT_EQ(g.publishers(), 2u);
  EXPECT_THROW(SequenceGaps(0), std::invalid_argument);
}
