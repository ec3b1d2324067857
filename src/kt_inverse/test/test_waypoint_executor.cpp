// WaypointExecutor without ROS: immediate step when idle, queueing and newest-wins drops, paths as whole requests
// (any length up to max_path_poses, refused whole beyond it), the steps/tolerance logic driven by measurement stamps,
// a waypoint's own tolerance and budget, cancel, clamping, model errors, reset; and with a small real (random)
// transformer, that its history is the predictor's (reset() gives the fresh sequence again).
#include "waypoint_executor.hpp"

#include "kt_inverse/random_weights.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <vector>

using namespace kt_inverse;
using namespace kt_inverse::inverse_node;

namespace {

// Predicts T = (r_d.x, r_d.y, r_d.z, calls since reset) and records what it was given.
struct FakeState {
  int calls = 0;
  int resets = 0;
  std::vector<Eigen::Vector3d> tips;
  bool fail = false;        // predict() throws
  bool nan_output = false;  // predict() returns NaN tensions
};

class FakePredictor : public TensionPredictor {
 public:
  explicit FakePredictor(FakeState& s) : s_(s) {}
  ModelKind kind() const override { return ModelKind::kGptWindow; }
  void reset() override {
    ++s_.resets;
    s_.calls = 0;
  }
  Eigen::Vector4d predict(const Eigen::Vector3d& r, const Eigen::Vector4d&, const Eigen::Vector3d& r_d) override {
    if (s_.fail) throw std::invalid_argument("broken");
    s_.tips.push_back(r);
    ++s_.calls;
    if (s_.nan_output) return Eigen::Vector4d::Constant(std::numeric_limits<double>::quiet_NaN());
    return Eigen::Vector4d(r_d.x(), r_d.y(), r_d.z(), s_.calls);
  }

 private:
  FakeState& s_;
};

// FakePredictor whose every step takes `step_ns` on the clock `now` (a refit and a maneuver search may take seconds).
class SlowPredictor : public FakePredictor {
 public:
  SlowPredictor(FakeState& s, std::int64_t& now, std::int64_t step_ns)
      : FakePredictor(s), now_(now), step_ns_(step_ns) {}
  Eigen::Vector4d predict(const Eigen::Vector3d& r, const Eigen::Vector4d& T, const Eigen::Vector3d& r_d) override {
    now_ += step_ns_;
    return FakePredictor::predict(r, T, r_d);
  }

 private:
  std::int64_t& now_;
  std::int64_t step_ns_;
};

Waypoint waypoint(double x, std::int64_t stamp) {
  Waypoint w;
  w.target = Eigen::Vector3d(x, 0.0, 0.0);
  w.stamp_ns = stamp;
  return w;
}

Measurement measurement(double x, std::int64_t stamp) {
  Measurement m;
  m.tip = Eigen::Vector3d(x, 0.0, 0.0);
  m.stamp_ns = stamp;
  return m;
}

// Options under which any later-stamped state answers a command: the tests of stamps and steps; the matching of the
// commanded tensions has tests of its own.
ExecutorOptions stampOnly() {
  ExecutorOptions o;
  o.command_match_tolerance = std::numeric_limits<double>::infinity();
  return o;
}

struct Fixture {
  explicit Fixture(ExecutorOptions o = stampOnly()) : executor(std::make_unique<FakePredictor>(state), o) {}
  FakeState state;
  WaypointExecutor executor;
};

}  // namespace

TEST(WaypointExecutor, RejectsGoalsBeforeTheFirstMeasurement) {
  Fixture f;
  EXPECT_FALSE(f.executor.addWaypoints({waypoint(0.3, 1)}, 10).has_value());
  EXPECT_EQ(f.executor.queued(), 0u);
  EXPECT_EQ(f.state.calls, 0);
}

TEST(WaypointExecutor, StepsAtOnceWhenIdleAndCopiesTheStamp) {
  Fixture f;
  f.executor.onMeasurement(measurement(0.6, 5), 6);
  const auto result = f.executor.addWaypoints({waypoint(0.3, 42)}, 10);
  ASSERT_TRUE(result && result->command);
  EXPECT_EQ(result->command->waypoint.stamp_ns, 42);
  EXPECT_EQ(result->command->step, 1);
  EXPECT_DOUBLE_EQ(result->command->tension(0), 0.3);
  EXPECT_DOUBLE_EQ(f.state.tips.back().x(), 0.6);  // from the latest measured state
  EXPECT_TRUE(f.executor.busy());
}

TEST(WaypointExecutor, OneStepPerWaypointThenTheNextQueued) {
  Fixture f;
  f.executor.onMeasurement(measurement(0.6, 5), 6);
  ASSERT_TRUE(f.executor.addWaypoints({waypoint(0.1, 1), waypoint(0.2, 2), waypoint(0.3, 3)}, 10)->command);
  EXPECT_EQ(f.executor.queued(), 2u);
  // A state not newer than the command is the limb before it: nothing happens.
  EXPECT_FALSE(f.executor.onMeasurement(measurement(0.6, 10), 11).command);
  auto r = f.executor.onMeasurement(measurement(0.15, 12), 13);  // far from 0.1, but the one step is used
  ASSERT_TRUE(r.finished_error && r.command);
  EXPECT_NEAR(*r.finished_error, 0.05, 1e-12);
  EXPECT_EQ(r.command->waypoint.stamp_ns, 2);
  r = f.executor.onMeasurement(measurement(0.2, 14), 15);
  ASSERT_TRUE(r.command);
  EXPECT_EQ(r.command->waypoint.stamp_ns, 3);
  r = f.executor.onMeasurement(measurement(0.3, 16), 17);
  EXPECT_TRUE(r.finished_error);
  EXPECT_FALSE(r.command);
  EXPECT_FALSE(f.executor.busy());
}

TEST(WaypointExecutor, RepeatsStepsUntilWithinTolerance) {
  ExecutorOptions o = stampOnly();
  o.steps_per_waypoint = 3;
  o.tolerance = 0.01;
  Fixture f(o);
  f.executor.onMeasurement(measurement(0.6, 0), 1);
  ASSERT_TRUE(f.executor.addWaypoints({waypoint(0.3, 7), waypoint(0.5, 8)}, 10)->command);
  auto r = f.executor.onMeasurement(measurement(0.4, 11), 12);  // 0.1 off: step 2
  ASSERT_TRUE(r.command);
  EXPECT_EQ(r.command->step, 2);
  EXPECT_EQ(r.command->waypoint.stamp_ns, 7);
  EXPECT_FALSE(r.finished_error);
  r = f.executor.onMeasurement(measurement(0.305, 13), 14);  // within tolerance: next waypoint
  ASSERT_TRUE(r.finished_error && r.command);
  EXPECT_NEAR(*r.finished_error, 0.005, 1e-12);
  EXPECT_EQ(r.command->waypoint.stamp_ns, 8);
  EXPECT_EQ(r.command->step, 1);
}

TEST(WaypointExecutor, StopsAfterTheLastStep) {
  ExecutorOptions o = stampOnly();
  o.steps_per_waypoint = 2;
  Fixture f(o);
  f.executor.onMeasurement(measurement(0.6, 0), 1);
  f.executor.addWaypoints({waypoint(0.3, 7)}, 10);
  EXPECT_TRUE(f.executor.onMeasurement(measurement(0.5, 11), 12).command);
  const auto r = f.executor.onMeasurement(measurement(0.5, 13), 14);
  EXPECT_FALSE(r.command);
  ASSERT_TRUE(r.finished_error);
  EXPECT_NEAR(*r.finished_error, 0.2, 1e-12);
  EXPECT_EQ(f.state.calls, 2);
}

// A waypoint's own tolerance and command budget replace the executor's for it alone; the next waypoint runs with
// the executor's again. Each answered command reports its progress (the answering tip, commands so far).
TEST(WaypointExecutor, AWaypointsOwnToleranceAndBudgetApplyToItAlone) {
  ExecutorOptions o = stampOnly();
  o.steps_per_waypoint = 2;
  o.tolerance = 0.001;
  Fixture f(o);
  f.executor.onMeasurement(measurement(0.6, 0), 1);
  Waypoint own = waypoint(0.3, 7);
  own.max_commands = 4;
  own.tolerance = 0.05;
  EXPECT_DOUBLE_EQ(f.executor.toleranceOf(own), 0.05);
  EXPECT_EQ(f.executor.commandsOf(own), 4);
  EXPECT_EQ(f.executor.commandsOf(waypoint(0.3, 1)), 2);
  ASSERT_TRUE(f.executor.addWaypoints({own}, 10)->command);
  ASSERT_TRUE(f.executor.addWaypoints({waypoint(0.5, 8)}, 10));
  auto r = f.executor.onMeasurement(measurement(0.5, 11), 12);  // 0.2 off, 1 of 4 commands: step 2
  ASSERT_TRUE(r.command && r.progress);
  EXPECT_EQ(r.command->step, 2);
  EXPECT_EQ(r.progress->waypoint.stamp_ns, 7);
  EXPECT_EQ(r.progress->commands, 1);
  EXPECT_DOUBLE_EQ(r.progress->tip.x(), 0.5);
  EXPECT_EQ(f.executor.onMeasurement(measurement(0.5, 13), 14).command->step, 3);  // beyond the executor's 2
  r = f.executor.onMeasurement(measurement(0.34, 15), 16);                         // 0.04 off: within its own 0.05
  ASSERT_TRUE(r.ended && r.finished_error && r.command);
  EXPECT_EQ(r.ended_steps, 3);
  EXPECT_EQ(r.command->waypoint.stamp_ns, 8);
  // The next waypoint: the executor's tolerance (0.04 off is not within 0.001) and its two commands.
  EXPECT_EQ(f.executor.onMeasurement(measurement(0.54, 17), 18).command->step, 2);
  r = f.executor.onMeasurement(measurement(0.54, 19), 20);
  EXPECT_TRUE(r.ended && !r.command);
  EXPECT_EQ(r.ended_steps, 2);
}

// `starts` is told of each waypoint before its first step (the node sets the redundancy objective there).
TEST(WaypointExecutor, StartsIsCalledBeforeEachWaypointsFirstStep) {
  FakeState state;
  std::vector<std::int64_t> started;
  std::vector<int> calls_then;
  WaypointExecutor executor(std::make_unique<FakePredictor>(state), stampOnly(), {}, [&](const Waypoint& w) {
    started.push_back(w.stamp_ns);
    calls_then.push_back(state.calls);
  });
  executor.onMeasurement(measurement(0.6, 0), 1);
  executor.addWaypoints({waypoint(0.1, 1), waypoint(0.2, 2)}, 10);
  executor.onMeasurement(measurement(0.1, 11), 12);
  EXPECT_EQ(started, (std::vector<std::int64_t>{1, 2}));
  EXPECT_EQ(calls_then, (std::vector<int>{0, 1}));
}

// cancel() ends a request at once: running, it is reported with its commands and the next request starts; queued,
// it is removed (not dropped) and the running one goes on; another request, or request 0, changes nothing.
TEST(WaypointExecutor, CancelEndsARunningOrQueuedRequest) {
  ExecutorOptions o = stampOnly();
  o.steps_per_waypoint = 5;
  o.tolerance = 0.001;
  Fixture f(o);
  f.executor.onMeasurement(measurement(0.6, 0), 1);
  Waypoint first = waypoint(0.3, 7), second = waypoint(0.4, 8), third = waypoint(0.5, 9);
  first.request = 1;
  second.request = 2;
  third.request = 3;
  ASSERT_TRUE(f.executor.addWaypoints({first}, 10)->command);
  f.executor.addWaypoints({second}, 10);
  f.executor.addWaypoints({third}, 10);
  EXPECT_TRUE(f.executor.onMeasurement(measurement(0.5, 11), 12).command);  // request 1: 2 commands
  EXPECT_FALSE(f.executor.cancel(0, 13).cancelled);
  EXPECT_FALSE(f.executor.cancel(42, 13).cancelled);
  auto r = f.executor.cancel(2, 13);  // queued
  ASSERT_TRUE(r.cancelled);
  EXPECT_EQ(r.cancelled->stamp_ns, 8);
  EXPECT_EQ(r.cancelled_steps, 0);
  EXPECT_FALSE(r.command || r.ended);
  EXPECT_EQ(r.dropped, 0u);
  EXPECT_EQ(f.executor.queued(), 1u);
  EXPECT_TRUE(f.executor.busy());
  r = f.executor.cancel(1, 14);  // running: request 3 starts
  ASSERT_TRUE(r.cancelled && r.command);
  EXPECT_EQ(r.cancelled->stamp_ns, 7);
  EXPECT_EQ(r.cancelled_steps, 2);
  EXPECT_EQ(r.command->waypoint.stamp_ns, 9);
  EXPECT_EQ(r.command->step, 1);
  EXPECT_EQ(f.executor.queued(), 0u);
  r = f.executor.cancel(3, 15);
  EXPECT_TRUE(r.cancelled && !r.command);
  EXPECT_FALSE(f.executor.busy());
  EXPECT_FALSE(f.executor.cancel(3, 16).cancelled);  // already gone
}

// A plan of three commands (an approach maneuver) with one step per waypoint: every command is sent, each after a
// state that answers the one before, and only then does the step count end the waypoint; a tip within tolerance
// still ends it at once.
TEST(WaypointExecutor, APlanOfSeveralCommandsIsSentWholeInOrder) {
  FakeState state;
  int pending = 0;
  WaypointExecutor executor(std::make_unique<FakePredictor>(state), stampOnly(), [&] { return pending; });
  executor.onMeasurement(measurement(0.6, 0), 1);
  pending = 2;  // the predictor's plan after its first command
  const auto first = executor.addWaypoints({waypoint(0.3, 7)}, 10);
  ASSERT_TRUE(first && first->command);
  EXPECT_FALSE(executor.onMeasurement(measurement(0.5, 10), 11).command) << "not stamped after the command";
  const auto second = executor.onMeasurement(measurement(0.5, 12), 13);
  ASSERT_TRUE(second.command);
  EXPECT_EQ(second.command->step, 2);
  pending = 1;
  const auto third = executor.onMeasurement(measurement(0.5, 14), 15);
  ASSERT_TRUE(third.command);
  EXPECT_EQ(third.command->step, 3);
  pending = 0;
  const auto end = executor.onMeasurement(measurement(0.5, 16), 17);
  EXPECT_FALSE(end.command);
  ASSERT_TRUE(end.finished_error);
  EXPECT_EQ(end.ended_steps, 3);
  EXPECT_EQ(state.calls, 3);
  // Within tolerance mid-plan: the waypoint ends.
  pending = 2;
  ASSERT_TRUE(executor.addWaypoints({waypoint(0.3, 20)}, 21)->command);
  const auto reached = executor.onMeasurement(measurement(0.3, 22), 23);
  EXPECT_FALSE(reached.command);
  ASSERT_TRUE(reached.finished_error);
  EXPECT_EQ(reached.ended_steps, 1);
}

TEST(WaypointExecutor, OnlyTheStateWithTheCommandedTensionsAnswersACommand) {
  Fixture f(ExecutorOptions{});
  f.executor.onMeasurement(measurement(0.6, 5), 6);
  const auto first = f.executor.addWaypoints({waypoint(0.1, 1), waypoint(0.2, 2)}, 10);
  ASSERT_TRUE(first && first->command);
  // limb_sim_node republishes its old state between the command and its answer: later stamp, old tensions.
  EXPECT_FALSE(f.executor.onMeasurement(measurement(0.6, 11), 12).command);
  Measurement answer = measurement(0.12, 13);
  answer.tension = first->command->tension;
  const auto r = f.executor.onMeasurement(answer, 14);
  ASSERT_TRUE(r.finished_error && r.command);
  EXPECT_NEAR(*r.finished_error, 0.02, 1e-12);
  EXPECT_DOUBLE_EQ(f.state.tips.back().x(), 0.12);  // the next step starts from the answer, not the stale state
}

TEST(WaypointExecutor, AfterTheStateTimeoutAnyNewerStateAnswers) {
  ExecutorOptions o;
  o.state_timeout = 0.5;
  Fixture f(o);
  f.executor.onMeasurement(measurement(0.6, 5), 6);
  ASSERT_TRUE(f.executor.addWaypoints({waypoint(0.1, 1)}, 10)->command);
  EXPECT_FALSE(f.executor.onMeasurement(measurement(0.3, 11), 12).finished_error);  // other tensions, in time
  const auto r = f.executor.onMeasurement(measurement(0.3, 13), 10 + 600000000);    // 0.6 s later
  ASSERT_TRUE(r.finished_error);
  EXPECT_NEAR(*r.finished_error, 0.2, 1e-12);
}

// A step longer than state_timeout: the command is issued when the predictor has answered, so the states the limb
// republished meanwhile (stamped before it) and after it within the timeout do not answer it; the commanded state does.
TEST(WaypointExecutor, ACommandIsTimedFromWhenThePredictorAnswered) {
  ExecutorOptions o;
  o.state_timeout = 0.5;
  FakeState state;
  std::int64_t now = 10;
  WaypointExecutor executor(std::make_unique<SlowPredictor>(state, now, 2000000000), o, {}, {}, [&] { return now; });
  executor.onMeasurement(measurement(0.6, 5), 6);
  const auto first = executor.addWaypoints({waypoint(0.1, 1)}, now);
  ASSERT_TRUE(first && first->command);
  const std::int64_t issued = now;  // 2 s after the call
  EXPECT_FALSE(executor.onMeasurement(measurement(0.6, 1000000000), issued).finished_error) << "republished meanwhile";
  EXPECT_FALSE(executor.onMeasurement(measurement(0.6, issued + 1), issued + 400000000).finished_error) << "in time";
  Measurement answer = measurement(0.12, issued + 2);
  answer.tension = first->command->tension;
  const auto r = executor.onMeasurement(answer, issued + 450000000);
  ASSERT_TRUE(r.finished_error);
  EXPECT_NEAR(*r.finished_error, 0.02, 1e-12);
}

TEST(WaypointExecutor, FullQueueDropsTheOldest) {
  ExecutorOptions o = stampOnly();
  o.queue_size = 2;
  Fixture f(o);
  f.executor.onMeasurement(measurement(0.6, 0), 1);
  f.executor.addWaypoints({waypoint(0.1, 1)}, 10);  // runs at once
  std::size_t dropped = 0;
  for (int i = 2; i <= 6; ++i) dropped += f.executor.addWaypoints({waypoint(0.1 * i, i)}, 10)->dropped;
  EXPECT_EQ(dropped, 3u);
  EXPECT_EQ(f.executor.queued(), 2u);
  EXPECT_EQ(f.executor.onMeasurement(measurement(0.1, 11), 12).command->waypoint.stamp_ns, 5);
  EXPECT_EQ(f.executor.onMeasurement(measurement(0.5, 13), 14).command->waypoint.stamp_ns, 6);
}

namespace {

// `n` waypoints at x = 0.001 i, stamped first + i.
std::vector<Waypoint> path(int n, std::int64_t first) {
  std::vector<Waypoint> p;
  for (int i = 0; i < n; ++i) p.push_back(waypoint(0.001 * i, first + i));
  return p;
}

// Answers every command until the executor is idle; the stamps of the waypoints commanded, in order.
std::vector<std::int64_t> runToIdle(Fixture& f, std::optional<Command> command, std::int64_t& t) {
  std::vector<std::int64_t> stamps;
  while (command) {
    stamps.push_back(command->waypoint.stamp_ns);
    t += 2;
    command = f.executor.onMeasurement(measurement(command->waypoint.target.x(), t - 1), t).command;
  }
  return stamps;
}

}  // namespace

// A path is one request: taken whole, in order, however small the queue (a 100 000-pose goal_path ran only its last
// 16 waypoints); it counts as one entry of the queue of requests.
TEST(WaypointExecutor, APathLongerThanTheQueueRunsWholeInOrder) {
  ExecutorOptions o = stampOnly();
  o.queue_size = 2;
  Fixture f(o);
  f.executor.onMeasurement(measurement(0.6, 0), 1);
  const auto r = f.executor.addWaypoints(path(100, 1000), 10);
  ASSERT_TRUE(r && r->command);
  EXPECT_EQ(r->dropped, 0u);
  EXPECT_FALSE(r->refused);
  EXPECT_EQ(f.executor.queued(), 99u);
  // Two more requests fit in the queue of 2 behind it.
  EXPECT_EQ(f.executor.addWaypoints(path(3, 2000), 10)->dropped, 0u);
  EXPECT_EQ(f.executor.addWaypoints({waypoint(0.3, 3000)}, 10)->dropped, 0u);
  EXPECT_EQ(f.executor.queued(), 103u);
  std::int64_t t = 10;
  const std::vector<std::int64_t> stamps = runToIdle(f, r->command, t);
  std::vector<std::int64_t> expected;
  for (int i = 0; i < 100; ++i) expected.push_back(1000 + i);
  for (int i = 0; i < 3; ++i) expected.push_back(2000 + i);
  expected.push_back(3000);
  EXPECT_EQ(stamps, expected);
  EXPECT_EQ(f.executor.queued(), 0u);
}

// A request into a full queue drops the oldest queued request whole (never a part of a path), and the path being
// executed runs to its end.
TEST(WaypointExecutor, AFullQueueDropsTheOldestRequestWhole) {
  ExecutorOptions o = stampOnly();
  o.queue_size = 1;
  Fixture f(o);
  f.executor.onMeasurement(measurement(0.6, 0), 1);
  const auto first = f.executor.addWaypoints(path(4, 100), 10);  // runs at once
  EXPECT_EQ(f.executor.addWaypoints(path(5, 200), 10)->dropped, 0u);
  EXPECT_EQ(f.executor.queued(), 8u);
  EXPECT_EQ(f.executor.addWaypoints({waypoint(0.3, 300)}, 10)->dropped, 5u);  // the queued path, all of it
  EXPECT_EQ(f.executor.queued(), 4u);
  std::int64_t t = 10;
  EXPECT_EQ(runToIdle(f, first->command, t), (std::vector<std::int64_t>{100, 101, 102, 103, 300}));
}

// More poses than max_path_poses: refused whole with the reason, nothing queued, the running request untouched; a
// path at the bound and a goal afterwards run as usual.
TEST(WaypointExecutor, APathOverTheBoundIsRefusedWhole) {
  ExecutorOptions o = stampOnly();
  o.max_path_poses = 50;
  Fixture f(o);
  f.executor.onMeasurement(measurement(0.6, 0), 1);
  const auto refused = f.executor.addWaypoints(path(51, 100), 10);
  ASSERT_TRUE(refused && refused->refused);
  EXPECT_EQ(*refused->refused, "the goal_path has 51 poses, more than max_path_poses 50: refused whole, none queued");
  EXPECT_FALSE(refused->command);
  EXPECT_FALSE(f.executor.busy());
  EXPECT_EQ(f.executor.queued(), 0u);
  EXPECT_EQ(f.state.calls, 0) << "nothing of it reached the model";
  const auto whole = f.executor.addWaypoints(path(50, 1000), 10);
  ASSERT_TRUE(whole->command);
  EXPECT_FALSE(whole->refused);
  EXPECT_TRUE(f.executor.addWaypoints(path(100000, 5000), 10)->refused);  // also while one runs
  EXPECT_EQ(f.executor.queued(), 49u);
  f.executor.addWaypoints({waypoint(0.3, 9000)}, 10);
  std::int64_t t = 10;
  const std::vector<std::int64_t> stamps = runToIdle(f, whole->command, t);
  ASSERT_EQ(stamps.size(), 51u);
  EXPECT_EQ(stamps.front(), 1000);
  EXPECT_EQ(stamps[49], 1049);
  EXPECT_EQ(stamps.back(), 9000);
  EXPECT_FALSE(pathProblem(10000, 10000));
  EXPECT_TRUE(pathProblem(10001, 10000));
}

TEST(WaypointExecutor, ClampsTensions) {
  ExecutorOptions o = stampOnly();
  o.max_tension = 2.0;
  Fixture f(o);
  f.executor.onMeasurement(measurement(0.6, 0), 1);
  const auto r = f.executor.addWaypoints({waypoint(-0.5, 1)}, 10);  // T = (-0.5, 0, 0, 1)
  ASSERT_TRUE(r->command);
  EXPECT_DOUBLE_EQ(r->command->tension(0), 0.0);
  f.executor.reset();
  Eigen::Vector4d T = f.executor.addWaypoints({waypoint(5.0, 2)}, 20)->command->tension;
  EXPECT_DOUBLE_EQ(T(0), 2.0);
}

TEST(WaypointExecutor, ModelErrorAbandonsTheWaypoint) {
  Fixture f;
  f.executor.onMeasurement(measurement(0.6, 0), 1);
  f.state.fail = true;
  const auto r = f.executor.addWaypoints({waypoint(0.3, 1), waypoint(0.4, 2)}, 10);
  EXPECT_TRUE(r->error);
  EXPECT_FALSE(r->command);
  EXPECT_FALSE(f.executor.busy());
  f.state.fail = false;
  // The queued one runs on the next state.
  EXPECT_EQ(f.executor.onMeasurement(measurement(0.6, 11), 12).command->waypoint.stamp_ns, 2);
}

TEST(WaypointExecutor, NonFiniteTensionsAreAModelError) {
  Fixture f;
  f.executor.onMeasurement(measurement(0.6, 0), 1);
  EXPECT_EQ(f.executor.addWaypoints({waypoint(0.3, 1)}, 10)->command->tension(3), 1.0);
  f.executor.onMeasurement(measurement(0.3, 11), 12);
  f.state.nan_output = true;
  const auto r = f.executor.addWaypoints({waypoint(0.4, 2)}, 20);
  ASSERT_TRUE(r->error);
  EXPECT_NE(r->error->find("non-finite"), std::string::npos) << *r->error;
  EXPECT_FALSE(r->command) << "a non-finite command must never be published";
  EXPECT_FALSE(f.executor.busy());
  // The next goal is stepped and commanded as usual.
  f.state.nan_output = false;
  const auto good = f.executor.addWaypoints({waypoint(0.5, 3)}, 30)->command;
  ASSERT_TRUE(good);
  EXPECT_TRUE(good->tension.allFinite());
  EXPECT_EQ(good->waypoint.stamp_ns, 3);
}

TEST(GoalProblem, RejectsNonFiniteAndFarGoals) {
  EXPECT_FALSE(goalProblem(Eigen::Vector3d(0.2, 0.07, 0.17), 1.2));
  EXPECT_FALSE(goalProblem(Eigen::Vector3d(1.2, 0.0, 0.0), 1.2)) << "the bound itself is allowed";
  EXPECT_FALSE(goalProblem(Eigen::Vector3d::Zero(), 1.2));
  const std::optional<std::string> far = goalProblem(Eigen::Vector3d(1.0e38, 0.0, 0.0), 1.2);
  ASSERT_TRUE(far);
  EXPECT_NE(far->find("max_goal_distance"), std::string::npos) << *far;
  EXPECT_NE(far->find("1e+38"), std::string::npos) << *far;
  // Finite coordinates whose norm overflows, and non-finite ones.
  EXPECT_TRUE(goalProblem(Eigen::Vector3d(1.0e300, 1.0e300, 0.0), 1.2));
  EXPECT_TRUE(goalProblem(Eigen::Vector3d(-1.3, 0.0, 0.0), 1.2));
  const std::optional<std::string> nan = goalProblem(Eigen::Vector3d(std::nan(""), 0.0, 0.0), 1.2);
  ASSERT_TRUE(nan);
  EXPECT_NE(nan->find("not finite"), std::string::npos) << *nan;
  EXPECT_TRUE(goalProblem(Eigen::Vector3d(0.0, std::numeric_limits<double>::infinity(), 0.0), 1.2));
}

TEST(WaypointExecutor, ResetClearsHistoryAndQueue) {
  Fixture f;
  f.executor.onMeasurement(measurement(0.6, 0), 1);
  f.executor.addWaypoints({waypoint(0.3, 1), waypoint(0.4, 2)}, 10);
  f.executor.reset();
  EXPECT_EQ(f.state.resets, 1);
  EXPECT_EQ(f.executor.queued(), 0u);
  EXPECT_FALSE(f.executor.busy());
  EXPECT_TRUE(f.executor.hasMeasurement());
  // Idle again: a new goal steps at once, the first of a new sequence.
  EXPECT_EQ(f.executor.addWaypoints({waypoint(0.5, 3)}, 20)->command->tension(3), 1.0);
}

TEST(WaypointExecutor, RejectsBadOptions) {
  FakeState s;
  ExecutorOptions o = stampOnly();
  o.steps_per_waypoint = 0;
  EXPECT_THROW(WaypointExecutor(std::make_unique<FakePredictor>(s), o), std::invalid_argument);
  o = {};
  o.tolerance = 0.0;
  EXPECT_THROW(WaypointExecutor(std::make_unique<FakePredictor>(s), o), std::invalid_argument);
  o = {};
  o.queue_size = 0;
  EXPECT_THROW(WaypointExecutor(std::make_unique<FakePredictor>(s), o), std::invalid_argument);
  o = {};
  o.max_path_poses = 0;
  EXPECT_THROW(WaypointExecutor(std::make_unique<FakePredictor>(s), o), std::invalid_argument);
  o.max_path_poses = kMaxPathPosesLimit + 1;
  EXPECT_THROW(WaypointExecutor(std::make_unique<FakePredictor>(s), o), std::invalid_argument);
  o.max_path_poses = kMaxPathPosesLimit;
  EXPECT_NO_THROW(WaypointExecutor(std::make_unique<FakePredictor>(s), o));
  o = {};
  o.state_timeout = 0.0;
  EXPECT_THROW(WaypointExecutor(std::make_unique<FakePredictor>(s), o), std::invalid_argument);
  o = {};
  o.command_match_tolerance = -1.0;
  EXPECT_THROW(WaypointExecutor(std::make_unique<FakePredictor>(s), o), std::invalid_argument);
  EXPECT_THROW(WaypointExecutor(nullptr, {}), std::invalid_argument);
}

// With a real transformer, reset() restarts the same sequence: the executor keeps no history of its own.
TEST(WaypointExecutor, TransformerHistoryAndReset) {
  GptConfig small;
  small.block_size = 5;
  small.n_layer = 2;
  small.n_head = 2;
  small.n_embd = 16;
  const WeightsFile w = randomWeights(ModelKind::kGptWindow, small, FfnnConfig{}, 7);
  ExecutorOptions o = stampOnly();
  o.max_tension = 1e6;  // compare unclamped values
  WaypointExecutor executor(makePredictor(w, "random"), o);
  executor.onMeasurement(measurement(0.6, 0), 1);
  auto run = [&](std::int64_t t0) {
    std::vector<Eigen::Vector4d> out;
    for (int i = 0; i < 8; ++i) {
      const std::int64_t t = t0 + 10 * i;
      const WaypointExecutor::Result r = executor.addWaypoints({waypoint(0.5 - 0.01 * i, t)}, t).value();
      out.push_back(r.command->tension);
      executor.onMeasurement(measurement(0.5 - 0.01 * i, t + 5), t + 6);  // the limb followed
    }
    return out;
  };
  const std::vector<Eigen::Vector4d> first = run(100);
  executor.reset();
  executor.onMeasurement(measurement(0.6, 1000), 1001);
  const std::vector<Eigen::Vector4d> second = run(2000);
  for (std::size_t i = 0; i < first.size(); ++i) EXPECT_TRUE(first[i].isApprox(second[i], 1e-12)) << i;
}

// Noisy measured tips (average_samples): a command is judged by the median of the states that answer it, so noise
// of +-1 mm around a tip 1.5 mm from the goal neither triggers a correction nor is reported as the error, and an
// outlier (a tip from before the limb moved) does not move it.
namespace {

Measurement answer(double x, const Eigen::Vector4d& tension, std::int64_t stamp) {
  Measurement m = measurement(x, stamp);
  m.tension = tension;
  return m;
}

}  // namespace

TEST(WaypointExecutor, OneNoisyStateIsChasedWithoutAveraging) {
  ExecutorOptions o;
  o.steps_per_waypoint = 3;
  o.tolerance = 0.002;
  Fixture f(o);
  f.executor.onMeasurement(measurement(0.6, 0), 1);
  const auto first = f.executor.addWaypoints({waypoint(0.3, 7)}, 10);
  ASSERT_TRUE(first && first->command);
  const auto r = f.executor.onMeasurement(answer(0.3025, first->command->tension, 11), 12);  // 1.5 mm + 1 mm noise
  ASSERT_TRUE(r.command) << "a single sample 2.5 mm off is corrected";
  EXPECT_EQ(r.command->step, 2);
}

TEST(WaypointExecutor, JudgesACommandByTheMedianOfTheStatesThatAnswerIt) {
  ExecutorOptions o;
  o.steps_per_waypoint = 3;
  o.tolerance = 0.002;
  o.average_samples = 4;
  Fixture f(o);
  f.executor.onMeasurement(measurement(0.6, 0), 1);
  const auto first = f.executor.addWaypoints({waypoint(0.3, 7)}, 10);
  ASSERT_TRUE(first && first->command);
  const Eigen::Vector4d T = first->command->tension;
  std::int64_t t = 11;
  // Not counted: a state from before the command, and a later one of the old shape (other tensions).
  EXPECT_FALSE(f.executor.onMeasurement(answer(0.9, T, 9), t++).command);
  EXPECT_FALSE(f.executor.onMeasurement(measurement(0.9, t), t).command);
  ++t;
  for (const double noise : {0.001, -0.001, 0.001}) {
    const auto r = f.executor.onMeasurement(answer(0.3015 + noise, T, t), t);
    ++t;
    EXPECT_FALSE(r.command || r.finished_error) << "judged before its samples are in";
  }
  const auto r = f.executor.onMeasurement(answer(0.3015 - 0.001, T, t), t);
  ++t;
  ASSERT_TRUE(r.finished_error);
  EXPECT_NEAR(*r.finished_error, 0.0015, 1e-12);
  ASSERT_TRUE(r.finished_tip);
  EXPECT_NEAR(r.finished_tip->x(), 0.3015, 1e-12);
  EXPECT_FALSE(r.command);
  EXPECT_FALSE(f.executor.busy());
  EXPECT_EQ(f.state.calls, 1) << "no correction";
}

TEST(WaypointExecutor, ACorrectionStartsFromTheMedianAndAveragesAfresh) {
  ExecutorOptions o;
  o.steps_per_waypoint = 3;
  o.tolerance = 0.002;
  o.average_samples = 2;
  Fixture f(o);
  f.executor.onMeasurement(measurement(0.6, 0), 1);
  auto r = *f.executor.addWaypoints({waypoint(0.3, 7)}, 10);
  ASSERT_TRUE(r.command);
  std::int64_t t = 11;
  f.executor.onMeasurement(answer(0.306, r.command->tension, t), t);
  ++t;
  r = f.executor.onMeasurement(answer(0.304, r.command->tension, t), t);  // mean 0.305: 5 mm off
  ++t;
  ASSERT_TRUE(r.command);
  EXPECT_EQ(r.command->step, 2);
  EXPECT_NEAR(f.state.tips.back().x(), 0.305, 1e-12) << "the predictor steps from the median";
  const Eigen::Vector4d T2 = r.command->tension;
  EXPECT_FALSE(f.executor.onMeasurement(answer(0.3005, T2, t), t).finished_error) << "a new command: new samples";
  ++t;
  r = f.executor.onMeasurement(answer(0.2995, T2, t), t);
  ASSERT_TRUE(r.finished_error);
  EXPECT_NEAR(*r.finished_error, 0.0, 1e-12);
}

TEST(WaypointExecutor, TheMedianIgnoresAnOutlierAndSettleTimeWaits) {
  ExecutorOptions o;
  o.steps_per_waypoint = 3;
  o.tolerance = 0.002;
  o.average_samples = 5;
  o.settle_time = 1e-6;  // 1000 ns
  Fixture f(o);
  f.executor.onMeasurement(measurement(0.6, 0), 1);
  const auto first = f.executor.addWaypoints({waypoint(0.3, 7)}, 10);
  ASSERT_TRUE(first && first->command);
  const Eigen::Vector4d T = first->command->tension;
  // Stamped within the settle time after the command (issued at 10): not counted, however far off.
  for (std::int64_t t = 11; t < 1010; t += 100) EXPECT_FALSE(f.executor.onMeasurement(answer(0.9, T, t), t).command);
  std::int64_t t = 1010;
  for (const double x : {0.3015, 0.302, 0.6, 0.301}) {  // 0.6: the limb before it moved
    EXPECT_FALSE(f.executor.onMeasurement(answer(x, T, t), t).finished_error);
    ++t;
  }
  const auto r = f.executor.onMeasurement(answer(0.3015, T, t), t);
  ASSERT_TRUE(r.finished_error);
  EXPECT_NEAR(*r.finished_error, 0.0015, 1e-12) << "the median of 0.301, 0.3015, 0.3015, 0.302, 0.6";
  EXPECT_EQ(f.state.calls, 1) << "no correction";
}

TEST(WaypointExecutor, AveragingOptionsAreValidated) {
  FakeState s;
  for (int samples : {0, 1001}) {
    ExecutorOptions o;
    o.average_samples = samples;
    EXPECT_THROW(WaypointExecutor(std::make_unique<FakePredictor>(s), o), std::invalid_argument) << samples;
  }
  for (double settle : {-1.0, std::numeric_limits<double>::quiet_NaN()}) {
    ExecutorOptions o;
    o.settle_time = settle;
    EXPECT_THROW(WaypointExecutor(std::make_unique<FakePredictor>(s), o), std::invalid_argument) << settle;
  }
}
