#include "kt_common/quantile.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace {

std::vector<double> oneToN(int n) {  // n, n - 1, ..., 1: the order must not matter
  std::vector<double> v;
  for (int i = n; i >= 1; --i) v.push_back(i);
  return v;
}

TEST(Quantile, IsTheValueOfNearestRank) {
  const std::vector<double> v = oneToN(100);
  EXPECT_EQ(kt_common::quantile(v, 0.5), 50.0);
  EXPECT_EQ(kt_common::quantile(v, 0.95), 95.0);
  EXPECT_EQ(kt_common::quantile(v, 0.99), 99.0);  // the second largest of 100, not the largest
  EXPECT_EQ(kt_common::quantile(v, 0.991), 100.0);
  EXPECT_EQ(kt_common::quantile(v, 1.0), 100.0);
  EXPECT_EQ(kt_common::quantile(v, 0.0), 1.0);
  EXPECT_EQ(kt_common::quantile(oneToN(1000), 0.99), 990.0);
  EXPECT_EQ(kt_common::quantile(oneToN(300), 0.99), 297.0);
  EXPECT_EQ(kt_common::quantile(v, 0.07), 7.0);  // 0.07 * 100 rounds above 7 in doubles
  EXPECT_EQ(kt_common::quantile(oneToN(3), 0.5), 2.0);
  EXPECT_EQ(kt_common::quantile(oneToN(4), 0.5), 2.0);
}

TEST(Quantile, OfOneValueIsIt) {
  for (double q : {0.0, 0.5, 0.99, 1.0}) EXPECT_EQ(kt_common::quantile({7.5}, q), 7.5);
}

TEST(Quantile, OfNoValuesIsNaN) { EXPECT_TRUE(std::isnan(kt_common::quantile({}, 0.5))); }

TEST(Quantile, ClampsQToTheUnitInterval) {
  EXPECT_EQ(kt_common::quantile(oneToN(10), -1.0), 1.0);
  EXPECT_EQ(kt_common::quantile(oneToN(10), 2.0), 10.0);
}

}  // namespace
