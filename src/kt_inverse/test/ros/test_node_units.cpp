// No master: the parameters' validation and the markers of kt_inverse_node.
#include "ik_markers.hpp"
#include "inverse_node_parameters.hpp"

#include "kt_inverse/random_weights.hpp"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>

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
  EXPECT_EQ(o.max_path_poses, 10000u);
  EXPECT_DOUBLE_EQ(p_.max_goal_distance, 1.2);
  EXPECT_DOUBLE_EQ(p_.refiner.reach_tolerance, 5e-5);  // the model's accuracy, as kt_ik's and kt_evaluate's default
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
  p_.max_path_poses = 0;
  expectProblem("max_path_poses = 0 must be in [1, 1000000]");
  p_.max_path_poses = 1000001;
  expectProblem("max_path_poses");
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
  // ~reach_tolerance: finite, >= 0, at most kMaxReachTolerance (1 mm).
  for (const double reach : {static_cast<double>(NAN), -1e-6, 2e-3, static_cast<double>(INFINITY)}) {
    p_.refiner.reach_tolerance = reach;
    expectProblem("reach_tolerance");
  }
  for (const double reach : {0.0, 1e-6, 1e-3}) {
    p_.refiner.reach_tolerance = reach;
    EXPECT_EQ(problem(), "") << reach;
  }
}

// A model file that is not a regular file is refused by validate() without a blocking open: a FIFO without a writer
// held the node's start-up for good, deaf to SIGINT.
TEST_F(Parameters, AModelFileThatIsNotARegularFileIsRefusedWithoutBlocking) {
  const std::string fifo = ::testing::TempDir() + "kt_inverse_node_units_fifo.ktw";
  std::remove(fifo.c_str());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string dir = ::testing::TempDir() + "kt_inverse_node_units_dir.ktw";
  std::filesystem::create_directories(dir);
  for (const auto& [path, kind] : {std::pair<std::string, std::string>{fifo, "a FIFO"},
                                   {"/dev/zero", "a character device"},
                                   {dir, "a directory"}}) {
    p_.model_file = path;
    EXPECT_NE(problem().find(path + ": is " + kind + ", not a regular weights file"), std::string::npos) << problem();
  }
  std::remove(fifo.c_str());
  std::filesystem::remove(dir);
  SetUp();
  EXPECT_EQ(problem(), "") << "a regular model file after them";
}

// ~model_file takes a shipped model's name (resolveModelPath), an unknown one is a named problem, and the model's
// variant is the file's whatever ~variant says (bringup.launch model:=NAME).
TEST_F(Parameters, ModelByNameAndItsVariant) {
  const std::string dir = ::testing::TempDir() + "kt_inverse_node_units_models";
  std::filesystem::create_directories(dir);
  writeWeights(dir + "/ffnn_mixture_mu02.ktw", randomWeights(ModelKind::kFfnn, GptConfig{}, FfnnConfig{3, 8, 1, 4}, 2));
  ::setenv("KT_INVERSE_MODEL_DIR", dir.c_str(), 1);
  p_.variant = ModelKind::kGptStream;
  p_.model_file = "ffnn_mixture_mu02";
  EXPECT_EQ(problem(), "");
  EXPECT_EQ(p_.modelPath(), dir + "/ffnn_mixture_mu02.ktw");
  const std::optional<std::string> note = adoptModelVariant(p_);
  EXPECT_EQ(p_.variant, ModelKind::kFfnn);
  ASSERT_TRUE(note);
  EXPECT_NE(note->find("holds a ffnn model"), std::string::npos) << *note;
  EXPECT_FALSE(adoptModelVariant(p_));  // already the file's
  p_.model_file = "ffnn_mixture";
  EXPECT_NE(problem().find("model_file: model 'ffnn_mixture' is not a shipped model's name"), std::string::npos)
      << problem();
  EXPECT_NE(problem().find("are: ffnn_mixture_mu02"), std::string::npos) << problem();
  InverseNodeParameters shipped;
  EXPECT_FALSE(adoptModelVariant(shipped));  // no model_file: the variant's shipped model
  EXPECT_EQ(shipped.variant, kDefaultVariant);
  ::unsetenv("KT_INVERSE_MODEL_DIR");
  std::remove((dir + "/ffnn_mixture_mu02.ktw").c_str());
}

// An empty ~model_file with an IK model with tendon friction runs the variant's shipped model trained for it (the
// package's *_mixture_mu02 at 0.2), and the note for the log names it; a frictionless IK model or a given
// ~model_file is left as it is. modelPath(), which the start-up log and /diagnostics (model_file) show, is the
// chosen file.
TEST(DefaultModel, AFrictionIkModelRunsTheShippedModelTrainedForItsFriction) {
  InverseNodeParameters p;
  p.model.tendon_friction = 0.2;
  const std::optional<std::string> note = chooseDefaultModel(p);
  ASSERT_TRUE(note);
  EXPECT_EQ(shippedModelDir() + "/kt_stream_mixture_mu02.ktw", p.modelPath());
  EXPECT_NE(note->find("model kt_stream_mixture_mu02 ("), std::string::npos) << *note;
  EXPECT_NE(note->find("trained for tendon_friction 0.2, the limb's"), std::string::npos) << *note;
  EXPECT_EQ(p.validate().value_or(""), "");
  EXPECT_FALSE(adoptModelVariant(p));
  EXPECT_FALSE(chooseDefaultModel(p));  // now given

  InverseNodeParameters ffnn;
  ffnn.variant = ModelKind::kFfnn;
  ffnn.model.tendon_friction = 0.2;
  ASSERT_TRUE(chooseDefaultModel(ffnn));
  EXPECT_EQ(shippedModelDir() + "/ffnn_mixture_mu02.ktw", ffnn.modelPath());

  InverseNodeParameters frictionless;
  EXPECT_FALSE(chooseDefaultModel(frictionless));
  EXPECT_EQ(frictionless.model_file, "");
  EXPECT_EQ(frictionless.modelPath(), shippedModelPath(kDefaultVariant));

  InverseNodeParameters given;
  given.model.tendon_friction = 0.2;
  given.model_file = "kt_stream";
  EXPECT_FALSE(chooseDefaultModel(given));
  EXPECT_EQ(given.modelPath(), shippedModelDir() + "/kt_stream.ktw");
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
