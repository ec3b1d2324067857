// The approximate-time pairing of limb_state_assembler (message_filters, no master): a delayed tip stream pairs
// with the tensions measured at its stamps, whatever the arrival order and rates; stamps farther apart than
// max_interval never pair.
#include "tip_tension_pairing.hpp"

#include <gtest/gtest.h>

#include <boost/make_shared.hpp>

#include <cmath>
#include <vector>

using namespace kt_bringup::sensors;

namespace {

geometry_msgs::PoseStamped::ConstPtr tip(double t, double x) {
  auto m = boost::make_shared<geometry_msgs::PoseStamped>();
  m->header.stamp = ros::Time(t);
  m->pose.position.x = x;
  m->pose.orientation.w = 1.0;
  return m;
}

kt_msgs::TendonForces::ConstPtr tension(double t, double t1) {
  auto m = boost::make_shared<kt_msgs::TendonForces>();
  m->header.stamp = ros::Time(t);
  m->tension[0] = t1;
  return m;
}

struct Pair {
  double tip_stamp, tension_stamp, x, t1;
};

}  // namespace

TEST(TipTensionPairing, DelayedTipsPairWithTheTensionsOfTheirStamps) {
  ros::Time::init();
  std::vector<Pair> pairs;
  TipTensionPairing pairing(20, 0.01, [&](const geometry_msgs::PoseStamped& p, const kt_msgs::TendonForces& f) {
    pairs.push_back({p.header.stamp.toSec(), f.header.stamp.toSec(), p.pose.position.x, f.tension[0]});
  });
  // Tensions at 200 Hz arrive at once; tips at 100 Hz arrive 20 ms (4 tension messages) late. Each message carries
  // its stamp as its value, so a pair shows which ones were matched.
  const int n = 50;
  for (int k = 0; k < 2 * n; ++k) {
    const double t = 100.0 + 0.005 * k;
    pairing.addTensions(tension(t, t));
    if (k >= 4 && k % 2 == 0) pairing.addTip(tip(t - 0.02, t - 0.02));
  }
  ASSERT_GE(pairs.size(), static_cast<std::size_t>(n - 4));
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    EXPECT_NEAR(pairs[i].tip_stamp, pairs[i].tension_stamp, 1e-6) << i;
    EXPECT_DOUBLE_EQ(pairs[i].x, pairs[i].tip_stamp);
    EXPECT_DOUBLE_EQ(pairs[i].t1, pairs[i].tension_stamp);
    if (i > 0) {
      EXPECT_GT(pairs[i].tip_stamp, pairs[i - 1].tip_stamp) << "each tip used once, in order";
    }
  }
}

TEST(TipTensionPairing, StampsFartherApartThanTheIntervalNeverPair) {
  ros::Time::init();
  int pairs = 0;
  TipTensionPairing pairing(20, 0.01,
                            [&](const geometry_msgs::PoseStamped&, const kt_msgs::TendonForces&) { ++pairs; });
  for (int k = 0; k < 50; ++k) {
    const double t = 100.0 + 0.1 * k;
    pairing.addTip(tip(t, 0.0));
    pairing.addTensions(tension(t + 0.03, 0.0));  // always 30 ms after the tip
  }
  EXPECT_EQ(pairs, 0);
}
