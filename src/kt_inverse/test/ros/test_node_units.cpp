// No master: the parameters' validation and the markers of kt_inverse_node.
#include "ik_markers.hpp"
#include "inverse_node_parameters.hpp"

#include "kt_inverse/random_weights.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

using namespace kt_inverse;
using namespace kt_inverse::inverse_node;

namespace {

class Parameters : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = ::testing::TempDir() + "kt_inverse_node_units.ktw";
    writeWeights(path_, randomWeights(ModelKind::kFfnn, GptConfig{}, FfnnConfig{3, 8, 1, 4}, 1));
    p_ = InverseNodeParameters{};
    p_.variant = ModelKind::kFfnn;
    p_.model_file = path_;
  }
  void TearDown() override { std::remove(path_.c_str()); }

  // The problem validate() reports, or "" when there is none.
  std::string problem() const { return p_.validate().value_or(""); }

  std::string path_;
  InverseNodeParameters p_;
};

}  // namespace

TEST_F(Parameters, DefaultsAreValidWithAReadableModel) {
  EXPECT_EQ(problem(), "");
  EXPECT_EQ(p_.modelPath(), path_);
  EXPECT_EQ(InverseNodeParameters{}.modelPath(), shippedModelPath(kDefaultVariant));
  const ExecutorOptions o = p_.executorOptions();
  EXPECT_EQ(o.steps_per_waypoint, 1);
  EXPECT_DOUBLE_EQ(o.tolerance, 0.002);
  EXPECT_DOUBLE_EQ(o.max_tension, 10.0);
  EXPECT_EQ(o.queue_size, 16u);
  EXPECT_DOUBLE_EQ(p_.max_goal_distance, 1.2);
}

TEST_F(Parameters, NamesTheProblem) {
  auto expectProblem = [&](const std::string& needle) {
    EXPECT_NE(problem().find(needle), std::string::npos) << "'" << problem() << "' lacks '" << needle << "'";
    SetUp();
  };
  p_.steps_per_waypoint = 0;
  expectProblem("steps_per_waypoint");
  p_.tolerance = 0.0;
  expectProblem("tolerance");
  p_.tolerance = NAN;
  expectProblem("tolerance");
  p_.max_tension = -1.0;
  expectProblem("max_tension");
  p_.goal_queue_size = 0;
  expectProblem("goal_queue_size");
  p_.trail_length = 1;
  expectProblem("trail_length");
  p_.base_frame = "/limb_base";
  expectProblem("base_frame");
  p_.tf_timeout = 1.0;
  expectProblem("tf_timeout");
  p_.max_goal_distance = 0.0;
  expectProblem("max_goal_distance");
  p_.max_goal_distance = INFINITY;
  expectProblem("max_goal_distance");
  p_.model_file = "/nonexistent/model.ktw";
  expectProblem("/nonexistent/model.ktw");
}

TEST(IkMarkers, GoalAndTrail) {
  std_msgs::Header header;
  header.frame_id = "limb_base";
  std::deque<Eigen::Vector3d> trail;
  EXPECT_TRUE(makeIkMarkers(std::nullopt, trail, header).markers.empty());
  trail.push_back(Eigen::Vector3d(0.6, 0.0, 0.0));
  EXPECT_TRUE(makeIkMarkers(std::nullopt, trail, header).markers.empty());  // one point is no line
  trail.push_back(Eigen::Vector3d(0.5, 0.1, 0.2));
  const auto array = makeIkMarkers(Eigen::Vector3d(0.2, 0.07, 0.17), trail, header);
  ASSERT_EQ(array.markers.size(), 2u);
  const auto& goal = array.markers[0];
  EXPECT_EQ(goal.ns, kGoalNamespace);
  EXPECT_EQ(goal.type, visualization_msgs::Marker::SPHERE);
  EXPECT_EQ(goal.header.frame_id, "limb_base");
  EXPECT_DOUBLE_EQ(goal.pose.position.y, 0.07);
  EXPECT_DOUBLE_EQ(goal.scale.x, kGoalDiameter);
  const auto& line = array.markers[1];
  EXPECT_EQ(line.ns, kTrailNamespace);
  EXPECT_EQ(line.type, visualization_msgs::Marker::LINE_STRIP);
  ASSERT_EQ(line.points.size(), 2u);
  EXPECT_DOUBLE_EQ(line.points[1].z, 0.2);
  EXPECT_DOUBLE_EQ(line.pose.orientation.w, 1.0);
}
