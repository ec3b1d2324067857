// The mocap-like sampler (frame, marker offset, noise statistics, reproducibility) and the delay line of
// limb_sim_node's sensor outputs, and the validation of their options.
#include "kt_cosserat_sim/limb_sim_parameters.hpp"
#include "kt_cosserat_sim/sensor_outputs.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace kt_cosserat_sim::limb_sim;

namespace {

Eigen::Isometry3d pose(const Eigen::Vector3d& p, double angle_about_z) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(p);
  T.rotate(Eigen::AngleAxisd(angle_about_z, Eigen::Vector3d::UnitZ()));
  return T;
}

}  // namespace

TEST(MocapSampler, NoiseFreeSampleIsTheMarkerInTheMocapFrame) {
  MocapOptions o;
  o.marker_offset = Eigen::Vector3d(0.01, 0.0, 0.0);  // 10 mm along the tip frame's x
  const Eigen::Isometry3d world_T_base = pose(Eigen::Vector3d(0.0, 0.0, 1.0), M_PI);
  MocapSampler sampler(o, world_T_base);
  const Eigen::Isometry3d base_T_tip = pose(Eigen::Vector3d(0.5, 0.1, 0.0), M_PI / 2);
  const Eigen::Isometry3d m = sampler.sample(base_T_tip);
  // In the base frame the marker is at the tip + R_tip (0.01, 0, 0) = (0.5, 0.11, 0); the base is turned by pi.
  EXPECT_NEAR((m.translation() - Eigen::Vector3d(-0.5, -0.11, 1.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((m.linear() - (world_T_base * base_T_tip).linear()).norm(), 0.0, 1e-12);
}

TEST(MocapSampler, NoiseHasTheStandardDeviationPerAxisAndIsReproducible) {
  MocapOptions o;
  o.noise_std = 0.001;
  o.seed = 7;
  MocapSampler a(o, Eigen::Isometry3d::Identity()), b(o, Eigen::Isometry3d::Identity());
  o.seed = 8;
  MocapSampler c(o, Eigen::Isometry3d::Identity());
  const Eigen::Isometry3d tip = pose(Eigen::Vector3d(0.2, 0.3, 0.4), 0.3);
  const int n = 20000;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum_sq = Eigen::Vector3d::Zero();
  int differs_from_other_seed = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Isometry3d sample = a.sample(tip);
    EXPECT_EQ(sample.translation(), b.sample(tip).translation()) << "the same seed gives the same noise";
    differs_from_other_seed += sample.translation() != c.sample(tip).translation();
    EXPECT_NEAR((sample.linear() - tip.linear()).norm(), 0.0, 1e-15) << "the orientation has no noise";
    const Eigen::Vector3d e = sample.translation() - tip.translation();
    sum += e;
    sum_sq += e.cwiseProduct(e);
  }
  EXPECT_EQ(differs_from_other_seed, n);
  for (int axis = 0; axis < 3; ++axis) {
    // Mean within 5 standard errors of 0, standard deviation within 3 % of 1 mm (its standard error is 0.5 %).
    EXPECT_LT(std::abs(sum(axis) / n), 5 * 0.001 / std::sqrt(n)) << axis;
    EXPECT_NEAR(std::sqrt(sum_sq(axis) / n), 0.001, 3e-5) << axis;
  }
}

TEST(MocapSampler, ZeroNoiseIsExact) {
  MocapSampler sampler(MocapOptions{}, Eigen::Isometry3d::Identity());
  const Eigen::Isometry3d tip = pose(Eigen::Vector3d(0.2, 0.3, 0.4), 0.3);
  EXPECT_EQ(sampler.sample(tip).translation(), tip.translation());
}

TEST(DelayLine, ReturnsTheValuePushedLengthPushesBefore) {
  DelayLine<int> line(2);
  EXPECT_FALSE(line.push(1).has_value());
  EXPECT_FALSE(line.push(2).has_value());
  EXPECT_EQ(line.push(3), 1);
  EXPECT_EQ(line.push(4), 2);
  DelayLine<int> none(0);
  EXPECT_EQ(none.push(5), 5);
}

TEST(SensorOutputs, DelayIsAWholeNumberOfSamples) {
  MocapOptions o;
  o.rate = 100.0;
  o.delay = 0.02;
  EXPECT_EQ(o.delaySamples(), 2);
  o.delay = 0.024;
  EXPECT_EQ(o.delaySamples(), 2);
  o.delay = 0.0;
  EXPECT_EQ(o.delaySamples(), 0);
}

TEST(SensorOutputs, ProblemsAreNamed) {
  auto problem = [](auto change) {
    LimbSimParameters p;
    change(p);
    const auto v = p.validate();
    return v ? *v : std::string();
  };
  EXPECT_TRUE(problem([](LimbSimParameters&) {}).empty());
  EXPECT_FALSE(LimbSimParameters{}.mocap.enabled) << "off by default: today's behaviour";
  EXPECT_FALSE(LimbSimParameters{}.tendon_states.enabled);
  EXPECT_NE(problem([](LimbSimParameters& p) { p.mocap.rate = 0.0; }).find("mocap/rate"), std::string::npos);
  EXPECT_NE(problem([](LimbSimParameters& p) { p.mocap.noise_std = -1e-3; }).find("mocap/noise_std"),
            std::string::npos);
  EXPECT_NE(problem([](LimbSimParameters& p) { p.mocap.noise_std = NAN; }).find("mocap/noise_std"), std::string::npos);
  EXPECT_NE(problem([](LimbSimParameters& p) { p.mocap.delay = -0.1; }).find("mocap/delay"), std::string::npos);
  EXPECT_NE(problem([](LimbSimParameters& p) { p.mocap.delay = 1e9; }).find("mocap/delay"), std::string::npos);
  EXPECT_NE(problem([](LimbSimParameters& p) {
              p.mocap.rate = 1e6;
              p.mocap.delay = 1.0;
            }).find("samples"),
            std::string::npos);
  EXPECT_NE(problem([](LimbSimParameters& p) { p.mocap.marker_offset.x() = INFINITY; }).find("marker_offset"),
            std::string::npos);
  EXPECT_NE(problem([](LimbSimParameters& p) { p.mocap.frame = "camera"; }).find("mocap/frame"), std::string::npos);
  EXPECT_TRUE(problem([](LimbSimParameters& p) { p.mocap.frame = "limb_base"; }).empty());
  EXPECT_NE(problem([](LimbSimParameters& p) { p.tendon_states.rate = -1.0; }).find("tendon_states/rate"),
            std::string::npos);
}
