// kt_inverse_node's live parameters without a master: the rule that accepts or refuses a requested set
// (applyLiveSettings: the node's validation authoritative, the previous set kept on a refusal, refine not switched
// under tendon friction), the inverse model whose settings change between waypoints (LiveInverseModel: a staged set
// takes over only at apply(), the learned model and the IK model's friction state carried over), and the executor's
// steps and tolerance set while it runs.
#include "inverse_node_live_settings.hpp"
#include "live_inverse_model.hpp"
#include "waypoint_executor.hpp"

#include "kt_cosserat_sim/forward_solver.hpp"
#include "kt_inverse/default_model.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <stdexcept>
#include <string>

namespace kt_inverse {
namespace inverse_node {
namespace {

// The default limb's tip for the tensions (3, 9, 1, 4) N (the README's goal).
const Eigen::Vector3d kGoal(0.212509, 0.070823, 0.177035);

// A learned model that answers a fixed command and counts its steps (its "history").
class CountingModel : public TensionPredictor {
 public:
  explicit CountingModel(int& steps) : steps_(steps) {}
  ModelKind kind() const override { return ModelKind::kFfnn; }
  void reset() override { steps_ = 0; }
  Eigen::Vector4d predict(const Eigen::Vector3d&, const Eigen::Vector4d&, const Eigen::Vector3d&) override {
    ++steps_;
    return Eigen::Vector4d(3.0, 8.0, 1.0, 4.0);
  }

 private:
  int& steps_;
};

TEST(LiveSettings, TheSameSetChangesNothing) {
  const InverseNodeParameters p;
  const LiveChange change = applyLiveSettings(p, liveSettings(p));
  EXPECT_FALSE(change.refused);
  EXPECT_TRUE(change.changes.empty());
}

TEST(LiveSettings, AnAcceptedSetNamesEachChangeOldToNew) {
  const InverseNodeParameters p;
  LiveSettings s = liveSettings(p);
  s.steps_per_waypoint = 3;
  s.tolerance = 0.0005;
  s.redundancy = "pretension";
  s.pretension = 2.5;
  s.feedback_gain = 0.5;
  const LiveChange change = applyLiveSettings(p, s);
  ASSERT_FALSE(change.refused) << *change.refused;
  ASSERT_EQ(change.changes.size(), 5u);
  EXPECT_EQ(change.changes[0], "tolerance 0.002 -> 0.0005");
  EXPECT_EQ(change.changes[1], "steps_per_waypoint 1 -> 3");
  EXPECT_EQ(change.changes[2], "redundancy min_tension -> pretension");
  EXPECT_EQ(change.changes[3], "pretension 0 -> 2.5");
  EXPECT_EQ(change.changes[4], "feedback_gain 1 -> 0.5");
  EXPECT_EQ(change.parameters.steps_per_waypoint, 3);
  EXPECT_EQ(change.parameters.tolerance, 0.0005);
  EXPECT_EQ(change.parameters.refiner.redundancy, Redundancy::kPretension);
  EXPECT_EQ(change.parameters.refiner.pretension, 2.5);
  EXPECT_EQ(change.parameters.feedback.gain, 0.5);
  EXPECT_EQ(liveSettings(change.parameters).redundancy, "pretension");
}

// What dynamic_reconfigure's own range lets through but the node's validation refuses: the previous set is kept.
TEST(LiveSettings, AnInvalidSetIsRefusedWholeWithTheReason) {
  InverseNodeParameters p;
  p.steps_per_waypoint = 2;
  struct Case {
    const char* what;
    void (*change)(LiveSettings&);
    const char* reason;
  };
  const Case cases[] = {
      {"pretension above max_tension", [](LiveSettings& s) { s.pretension = 12.0; },
       "pretension must be within [0, 10"},
      {"gain 0", [](LiveSettings& s) { s.feedback_gain = 0.0; }, "gain"},
      {"max_step 0", [](LiveSettings& s) { s.feedback_max_step = 0.0; }, "max_step"},
      {"tolerance 0", [](LiveSettings& s) { s.tolerance = 0.0; }, "tolerance = 0 m must be positive"},
      {"steps 0", [](LiveSettings& s) { s.steps_per_waypoint = 0; }, "steps_per_waypoint = 0 must be at least 1"},
      {"unknown objective", [](LiveSettings& s) { s.redundancy = "pretension=3"; }, "must be 'min_tension'"},
  };
  for (const Case& c : cases) {
    LiveSettings s = liveSettings(p);
    s.tolerance = 0.001;  // a valid change beside the invalid one is refused with it
    c.change(s);
    const LiveChange change = applyLiveSettings(p, s);
    ASSERT_TRUE(change.refused) << c.what;
    EXPECT_NE(change.refused->find(c.reason), std::string::npos) << c.what << ": " << *change.refused;
    EXPECT_TRUE(change.changes.empty()) << c.what;
    EXPECT_EQ(change.parameters.tolerance, p.tolerance) << c.what;
    EXPECT_EQ(change.parameters.steps_per_waypoint, 2) << c.what;
  }
}

TEST(LiveSettings, RefineSwitchesWithoutFrictionOnly) {
  InverseNodeParameters p;
  LiveSettings s = liveSettings(p);
  s.refine = false;
  const LiveChange frictionless = applyLiveSettings(p, s);
  ASSERT_FALSE(frictionless.refused);
  ASSERT_EQ(frictionless.changes.size(), 1u);
  EXPECT_EQ(frictionless.changes[0], "refine true -> false");
  p.model.tendon_friction = 0.2;
  const LiveChange friction = applyLiveSettings(p, s);
  ASSERT_TRUE(friction.refused);
  EXPECT_NE(friction.refused->find("restart the node with ~refine false"), std::string::npos) << *friction.refused;
  EXPECT_TRUE(friction.parameters.refine);
  s.refine = true;
  s.feedback_max_step = 0.5;  // other settings do change under friction
  EXPECT_FALSE(applyLiveSettings(p, s).refused);
}

TEST(LiveInverseModel, AStagedSetTakesOverAtApplyAndKeepsTheLearnedModel) {
  int steps = 0;
  InverseNodeParameters p;
  p.refine = false;
  LiveInverseModel model(std::make_unique<CountingModel>(steps), p);
  EXPECT_EQ(model.closedLoop(), nullptr);
  EXPECT_EQ(model.predict(Eigen::Vector3d(0.6, 0, 0), Eigen::Vector4d::Zero(), kGoal), Eigen::Vector4d(3, 8, 1, 4));
  EXPECT_EQ(steps, 1);

  p.refine = true;
  model.stage(p);
  EXPECT_EQ(model.closedLoop(), nullptr) << "a staged set waits for apply()";
  EXPECT_EQ(model.predict(Eigen::Vector3d(0.6, 0, 0), Eigen::Vector4d::Zero(), kGoal), Eigen::Vector4d(3, 8, 1, 4));
  ASSERT_TRUE(model.apply());
  EXPECT_FALSE(model.apply()) << "nothing staged any more";
  ASSERT_NE(model.closedLoop(), nullptr);
  // Refined on the IK model from the learned guess (which stepped once more): the goal's own tensions.
  const Eigen::Vector4d refined = model.predict(Eigen::Vector3d(0.6, 0, 0), Eigen::Vector4d::Zero(), kGoal);
  EXPECT_EQ(steps, 3);
  ASSERT_TRUE(model.closedLoop()->last());
  EXPECT_TRUE(model.closedLoop()->last()->reachable);
  EXPECT_LT((model.closedLoop()->last()->model_tip - kGoal).norm(), 1e-5);
  EXPECT_NE(refined, Eigen::Vector4d(3, 8, 1, 4));

  model.reset();
  EXPECT_EQ(steps, 0) << "reset reaches the learned model through the ClosedLoopIk";
  p.refine = false;
  model.stage(p);
  ASSERT_TRUE(model.apply());
  EXPECT_EQ(model.closedLoop(), nullptr);
}

TEST(LiveInverseModel, ASetThatClosedLoopIkRefusesIsNotStaged) {
  int steps = 0;
  InverseNodeParameters p;
  LiveInverseModel model(std::make_unique<CountingModel>(steps), p);
  ClosedLoopIk* const before = model.closedLoop();
  InverseNodeParameters bad = p;
  bad.feedback.gain = 0.0;  // past validateValues(): ClosedLoopIk's own check
  EXPECT_THROW(model.stage(bad), std::invalid_argument);
  EXPECT_FALSE(model.apply());
  EXPECT_EQ(model.closedLoop(), before);
}

TEST(LiveInverseModel, TheIkModelsFrictionStateCarriesOverToANewSet) {
  int steps = 0;
  InverseNodeParameters p;
  p.model.tendon_friction = 0.2;
  LiveInverseModel model(std::make_unique<CountingModel>(steps), p);
  model.predict(Eigen::Vector3d(0.6, 0, 0), Eigen::Vector4d::Zero(), kGoal);
  const kt_cosserat_sim::FrictionState state = model.closedLoop()->frictionState();
  ASSERT_NE(state.base_tensions, kt_cosserat_sim::Tensions::Zero()) << "the command moved the IK model";
  p.feedback.max_step = 0.5;
  model.stage(p);
  ASSERT_TRUE(model.apply());
  EXPECT_EQ(model.closedLoop()->frictionState().base_tensions, state.base_tensions);
  EXPECT_EQ(model.closedLoop()->frictionState().sliding, state.sliding);
  EXPECT_EQ(model.closedLoop()->frictionState().profile.size(), state.profile.size());
}

// ~maneuver_experience: empty, the shipped experience of the IK model's limb (at friction 0.2 there is one; at 0.3
// none, and the note says why); "none" and a frictionless model, nothing; a file that cannot be read or is not of the
// IK model's limb, an error naming it. The planner starts from it, and a new set carries what the set in use solved.
TEST(LiveInverseModel, ThePlannerStartsFromTheManeuverExperienceAndANewSetCarriesIt) {
  InverseNodeParameters p;
  p.model.tendon_friction = 0.2;
  const LearnedExperience shipped = loadManeuverExperience(p);
  ASSERT_FALSE(shipped.maneuvers.empty()) << shipped.note;
  EXPECT_EQ(0u, shipped.note.find("maneuver experience " + shippedExperiencePaths().front() + ": ")) << shipped.note;
  InverseNodeParameters q = p;
  q.maneuver_experience = "none";
  EXPECT_TRUE(loadManeuverExperience(q).maneuvers.empty());
  EXPECT_EQ("", loadManeuverExperience(q).note);
  q = p;
  q.model.tendon_friction = 0.0;
  EXPECT_TRUE(loadManeuverExperience(q).maneuvers.empty());
  q = p;
  q.model.tendon_friction = 0.3;
  const LearnedExperience none = loadManeuverExperience(q);
  EXPECT_TRUE(none.maneuvers.empty());
  EXPECT_EQ(0u, none.note.find("no shipped maneuver experience is of this limb (")) << none.note;
  q.maneuver_experience = shippedExperiencePaths().front();
  try {
    loadManeuverExperience(q);
    ADD_FAILURE() << "another limb's experience accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string::npos, std::string(e.what()).find("is not of this limb")) << e.what();
  }
  q.maneuver_experience = "/nonexistent/maneuvers.csv";
  try {
    loadManeuverExperience(q);
    ADD_FAILURE() << "a missing file accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ("~maneuver_experience /nonexistent/maneuvers.csv: no such file", std::string(e.what()));
  }

  int steps = 0;
  p.steps_per_waypoint = 10;
  LiveInverseModel model(std::make_unique<CountingModel>(steps), p, shipped.maneuvers);
  ASSERT_EQ(shipped.maneuvers.size(), model.closedLoop()->experience().size());
  model.predict(Eigen::Vector3d(0.6, 0, 0), Eigen::Vector4d::Zero(), kGoal);
  const std::vector<SolvedManeuver> solved = model.closedLoop()->experience();
  p.feedback.max_step = 0.5;
  model.stage(p);
  ASSERT_TRUE(model.apply());
  const std::vector<SolvedManeuver> carried = model.closedLoop()->experience();
  ASSERT_EQ(solved.size(), carried.size());
  for (std::size_t k = 0; k < solved.size(); ++k) EXPECT_EQ(solved[k].tip, carried[k].tip) << k;
}

TEST(WaypointExecutorLive, StepOptionsChangeWhileItRunsAndAreChecked) {
  int steps = 0;
  WaypointExecutor executor(std::make_unique<CountingModel>(steps), ExecutorOptions{});
  executor.setStepOptions(3, 0.0005);
  EXPECT_EQ(executor.options().steps_per_waypoint, 3);
  EXPECT_EQ(executor.options().tolerance, 0.0005);
  EXPECT_THROW(executor.setStepOptions(0, 0.001), std::invalid_argument);
  EXPECT_THROW(executor.setStepOptions(2, 0.0), std::invalid_argument);
  EXPECT_EQ(executor.options().steps_per_waypoint, 3);
  EXPECT_EQ(executor.options().tolerance, 0.0005);

  // A waypoint that is never within tolerance gets the new number of commands.
  Measurement m;
  m.tip = Eigen::Vector3d(0.6, 0, 0);
  m.stamp_ns = 1;
  executor.onMeasurement(m, 1);
  std::int64_t now = 10;
  Waypoint w;
  w.target = kGoal;
  const auto first = executor.addWaypoints({w}, now);
  ASSERT_TRUE(first && first->command);
  Eigen::Vector4d commanded = first->command->tension;
  int commands = 1;
  while (executor.busy() && commands < 10) {
    m.tension = commanded;  // the state that answers the command
    m.stamp_ns = ++now;
    const WaypointExecutor::Result next = executor.onMeasurement(m, now);
    if (next.command) {
      ++commands;
      commanded = next.command->tension;
    }
  }
  EXPECT_EQ(commands, 3);
}

// The node sets new steps and tolerance as the next waypoint starts, before it reports the one that ended: that one's
// result must still name the tolerance it was judged by.
TEST(WaypointExecutorLive, AnEndedWaypointCarriesTheToleranceItWasJudgedBy) {
  int steps = 0, starts = 0;
  WaypointExecutor* self = nullptr;
  ExecutorOptions options;
  options.tolerance = 0.5;  // the first answer is within it
  WaypointExecutor executor(std::make_unique<CountingModel>(steps), options, {}, [&](const Waypoint&) {
    if (++starts == 2) self->setStepOptions(1, 0.001);
  });
  self = &executor;
  Measurement m;
  m.tip = Eigen::Vector3d(0.6, 0, 0);
  m.stamp_ns = 1;
  executor.onMeasurement(m, 1);
  Waypoint a, b;
  a.target = kGoal;
  b.target = kGoal + Eigen::Vector3d(0.01, 0, 0);
  const auto first = executor.addWaypoints({a, b}, 10);
  ASSERT_TRUE(first && first->command);
  m.tension = first->command->tension;
  m.stamp_ns = 11;
  const WaypointExecutor::Result result = executor.onMeasurement(m, 11);
  ASSERT_TRUE(result.ended);
  EXPECT_TRUE(result.command) << "the second waypoint started";
  EXPECT_EQ(executor.options().tolerance, 0.001);
  EXPECT_EQ(executor.toleranceOf(*result.ended), 0.5);
}

}  // namespace
}  // namespace inverse_node
}  // namespace kt_inverse
