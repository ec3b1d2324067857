// limb_sim_node's live parameters without a master: a requested set accepted (each change named old -> new) or
// refused whole by the node's validation, and the mocap sampler's noise changed while it runs.
#include "limb_sim_live_settings.hpp"
#include "kt_cosserat_sim/sensor_outputs.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace kt_cosserat_sim {
namespace limb_sim {
namespace {

TEST(LimbSimLiveSettings, TheSameSetChangesNothing) {
  const LimbSimParameters p;
  const LimbSimLiveChange change = applyLiveSettings(p, liveSettings(p));
  EXPECT_FALSE(change.refused);
  EXPECT_TRUE(change.changes.empty());
}

TEST(LimbSimLiveSettings, AnAcceptedSetNamesEachChange) {
  LimbSimParameters p;
  const LimbSimLiveChange off = applyLiveSettings(p, {50.0, 0.001});
  ASSERT_FALSE(off.refused) << *off.refused;
  ASSERT_EQ(off.changes.size(), 2u);
  EXPECT_EQ(off.changes[0], "publish_rate 20 -> 50 Hz");
  EXPECT_EQ(off.changes[1],
            "mocap_noise_std 0 -> 0.001 m (no effect: mocap/enabled is false, kt/mocap/tip is not published)");
  EXPECT_EQ(off.parameters.publish_rate, 50.0);
  EXPECT_EQ(off.parameters.mocap.noise_std, 0.001);
  p.mocap.enabled = true;
  const LimbSimLiveChange on = applyLiveSettings(p, {0.0, 0.002});
  ASSERT_FALSE(on.refused);
  EXPECT_EQ(on.changes[0], "publish_rate 20 -> 0 Hz");
  EXPECT_EQ(on.changes[1], "mocap_noise_std 0 -> 0.002 m");
}

// dynamic_reconfigure clamps to the cfg's range but lets NaN through: the node's validation refuses it.
TEST(LimbSimLiveSettings, AnInvalidSetIsRefusedWholeWithTheReason) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const LimbSimParameters p;
  const LimbSimLiveSettings requests[] = {{nan, 0.001}, {-1.0, 0.001}, {50.0, nan}, {50.0, -0.001}};
  const char* reasons[] = {"publish_rate", "publish_rate", "mocap/noise_std", "mocap/noise_std"};
  for (int i = 0; i < 4; ++i) {
    const LimbSimLiveChange change = applyLiveSettings(p, requests[i]);
    ASSERT_TRUE(change.refused) << i;
    EXPECT_NE(change.refused->find(reasons[i]), std::string::npos) << *change.refused;
    EXPECT_TRUE(change.changes.empty());
    EXPECT_EQ(change.parameters.publish_rate, 20.0);
    EXPECT_EQ(change.parameters.mocap.noise_std, 0.0);
  }
}

TEST(MocapSamplerLive, TheNoiseChangesFromTheNextSample) {
  MocapOptions options;
  MocapSampler sampler(options, Eigen::Isometry3d::Identity());
  Eigen::Isometry3d tip = Eigen::Isometry3d::Identity();
  tip.translation() = Eigen::Vector3d(0.6, 0.0, 0.0);
  EXPECT_EQ(sampler.sample(tip).translation(), tip.translation());
  sampler.setNoiseStd(0.01);
  const Eigen::Vector3d noisy = sampler.sample(tip).translation();
  EXPECT_GT((noisy - tip.translation()).norm(), 0.0);
  EXPECT_LT((noisy - tip.translation()).norm(), 0.1);  // 10 standard deviations
  sampler.setNoiseStd(0.0);
  EXPECT_EQ(sampler.sample(tip).translation(), tip.translation());
}

}  // namespace
}  // namespace limb_sim
}  // namespace kt_cosserat_sim
