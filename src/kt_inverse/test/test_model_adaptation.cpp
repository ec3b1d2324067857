// ModelAdaptation: the IK model refitted to the commands and the measured tips of a limb with other parameters, the
// record's bounds (a replay from rest stays exact), and what it refuses.
#include "model_adaptation.hpp"

#include "kt_cosserat_sim/forward_solver.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

namespace kt_inverse {
namespace inverse_node {
namespace {

using kt_cosserat_sim::LimbModel;
using kt_cosserat_sim::SolverOptions;

// Pulls and releases of every tendon from rest (releases show the friction).
std::vector<Eigen::Vector4d> pullsAndReleases() {
  return {Eigen::Vector4d(4, 0, 0, 0), Eigen::Vector4d(1, 0, 0, 0), Eigen::Vector4d(0, 5, 0, 1),
          Eigen::Vector4d(0, 2, 0, 1), Eigen::Vector4d(0, 0, 6, 0), Eigen::Vector4d(0, 0, 2, 0),
          Eigen::Vector4d(2, 0, 0, 5), Eigen::Vector4d(1, 0, 0, 2)};
}

// The record of `commands` sent to `limb`, each answered by its tip.
ModelAdaptation recordOf(const LimbModel& model, const LimbModel& limb, const std::vector<Eigen::Vector4d>& commands,
                         const AdaptationOptions& options = AdaptationOptions{}) {
  ModelAdaptation adaptation(model, SolverOptions{}, options);
  auto solver = kt_cosserat_sim::makeForwardSolver(limb, SolverOptions{});
  for (const Eigen::Vector4d& T : commands) {
    adaptation.commanded(T);
    adaptation.measured(solver->solve(T).tipPosition());
  }
  return adaptation;
}

TEST(ModelAdaptation, RefitFindsTheLimbsYoungsModulusAndFriction) {
  LimbModel model, limb;
  model.tendon_friction = 0.2;
  limb.tendon_friction = 0.3;
  limb.material.youngs_modulus *= 1.2;
  const ModelAdaptation adaptation = recordOf(model, limb, pullsAndReleases());
  const std::optional<Refit> refit = adaptation.refit(model);
  ASSERT_TRUE(refit);
  EXPECT_EQ(refit->fitted, "youngs_modulus,tendon_friction");
  EXPECT_NEAR(refit->model.material.youngs_modulus / limb.material.youngs_modulus, 1.0, 1e-3);
  EXPECT_NEAR(refit->model.tendon_friction, 0.3, 1e-3);
  EXPECT_GT(refit->error_before, 1e-3);
  EXPECT_LT(refit->error_after, 1e-6);
}

TEST(ModelAdaptation, AFewCommandsRefitYoungsModulusAlone) {
  LimbModel model, limb;
  model.tendon_friction = limb.tendon_friction = 0.2;
  limb.material.youngs_modulus *= 0.8;
  const std::vector<Eigen::Vector4d> all = pullsAndReleases();
  const ModelAdaptation adaptation = recordOf(model, limb, {all.begin(), all.begin() + 3});
  const std::optional<Refit> refit = adaptation.refit(model);
  ASSERT_TRUE(refit);
  EXPECT_EQ(refit->fitted, "youngs_modulus");
  EXPECT_NEAR(refit->model.material.youngs_modulus / limb.material.youngs_modulus, 1.0, 1e-3);
  EXPECT_EQ(refit->model.tendon_friction, 0.2);
}

TEST(ModelAdaptation, NoRefitFromTooFewTipsOrWhenOffOrWhenTheModelIsRight) {
  LimbModel model, limb;
  model.tendon_friction = limb.tendon_friction = 0.2;
  limb.material.youngs_modulus *= 1.2;
  const std::vector<Eigen::Vector4d> all = pullsAndReleases();
  EXPECT_FALSE(recordOf(model, limb, {all.begin(), all.begin() + 2}).refit(model)) << "2 tips for 1 unknown";
  ModelAdaptation unmeasured(model, SolverOptions{}, AdaptationOptions{});
  for (const Eigen::Vector4d& T : all) unmeasured.commanded(T);
  EXPECT_FALSE(unmeasured.refit(model)) << "commands without tips";
  AdaptationOptions off;
  off.enabled = false;
  EXPECT_FALSE(recordOf(model, limb, all, off).refit(model));
  EXPECT_FALSE(recordOf(model, model, all).refit(model)) << "nothing to gain on the model's own limb";
}

TEST(ModelAdaptation, AFullRecordDropsItsOldestCommandsUpToAReleaseToRest) {
  AdaptationOptions options;
  options.max_samples = 6;
  ModelAdaptation adaptation(LimbModel{}, SolverOptions{}, options);
  const Eigen::Vector4d pull(1, 0, 0, 0);
  for (int k = 0; k < 4; ++k) adaptation.commanded(pull);
  adaptation.commanded(Eigen::Vector4d::Zero());
  for (int k = 0; k < 3; ++k) adaptation.commanded(pull);
  const std::vector<Eigen::Vector4d> kept = adaptation.commands();
  ASSERT_EQ(kept.size(), 4u);
  EXPECT_TRUE(kept.front().isZero()) << "the replay starts at the release to rest";
  // Without a release the record grows to 4 x max_samples, then starts again empty.
  for (int k = 0; k < 21; ++k) adaptation.commanded(pull);
  EXPECT_LE(adaptation.commands().size(), 24u);
  adaptation.reset();
  EXPECT_TRUE(adaptation.commands().empty());
}

TEST(ModelAdaptation, InvalidOptionsAndNonFiniteTipsAreRefused) {
  AdaptationOptions options;
  options.max_samples = 2;
  EXPECT_TRUE(validate(options));
  EXPECT_THROW(ModelAdaptation(LimbModel{}, SolverOptions{}, options), std::invalid_argument);
  options.max_samples = 100000;
  EXPECT_TRUE(validate(options));
  EXPECT_FALSE(validate(AdaptationOptions{}));
  LimbModel model, limb;
  model.tendon_friction = limb.tendon_friction = 0.2;
  limb.material.youngs_modulus *= 1.2;
  ModelAdaptation adaptation = recordOf(model, limb, pullsAndReleases());
  adaptation.commanded(Eigen::Vector4d(3, 0, 0, 0));
  adaptation.measured(Eigen::Vector3d::Constant(std::nan("")));  // ignored: the command stays without a tip
  const std::optional<Refit> refit = adaptation.refit(model);
  ASSERT_TRUE(refit);
  EXPECT_NEAR(refit->model.material.youngs_modulus / limb.material.youngs_modulus, 1.0, 1e-3);
}

}  // namespace
}  // namespace inverse_node
}  // namespace kt_inverse
