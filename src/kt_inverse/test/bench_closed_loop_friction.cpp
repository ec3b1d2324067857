// The closed loop on a hysteretic limb, without ROS: ClosedLoopIk (the IK model at mu 0.2 and the nominal Young's
// modulus, the shipped FFNN as warm start) against a simulated limb of other parameters, driven as the node's executor
// drives it: a command, the limb's tip after it, the next command, until the tip is within the tolerance or the goal
// has used its commands (an approach maneuver is always sent to its end). The goals are tips of the same limb after
// tension histories (friction_goals.hpp). Prints one line per goal and the summary.
//   kt_inverse_closed_loop_bench [--limb stiff|mu03] [--goals N] [--seed S] [--commands C] [--tolerance M]
//                                [--single-first 0|1] [--experience 0|1]
// stiff: the limb at mu 0.2 with Young's modulus x1.2; mu03: the limb at mu 0.3, nominal modulus. --experience 1 (the
// node's default): the planner starts from the shipped maneuver experience of the IK model's limb.
#include "closed_loop_ik.hpp"
#include "friction_goals.hpp"

#include "kt_inverse/default_model.hpp"

#include "kt_common/quantile.hpp"
#include "kt_cosserat_sim/forward_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

using namespace kt_inverse;
using namespace kt_inverse::inverse_node;

int main(int argc, char** argv) {
  std::string limb_name = "stiff";
  int goals = 40, commands = 10;
  unsigned seed = 1;
  double tolerance = 5e-4;
  ManeuverOptions maneuver_options;
  bool experience = false;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i], value = argv[i + 1];
    if (flag == "--single-first")
      maneuver_options.single_first = value == "1";
    else if (flag == "--experience")
      experience = value == "1";
    else if (flag == "--limb")
      limb_name = value;
    else if (flag == "--goals")
      goals = std::atoi(value.c_str());
    else if (flag == "--seed")
      seed = static_cast<unsigned>(std::atoi(value.c_str()));
    else if (flag == "--commands")
      commands = std::atoi(value.c_str());
    else if (flag == "--tolerance")
      tolerance = std::atof(value.c_str());
    else {
      std::fprintf(stderr, "unknown flag %s\n", flag.c_str());
      return 2;
    }
  }
  kt_cosserat_sim::LimbModel model, limb;
  model.tendon_friction = 0.2;
  limb.tendon_friction = limb_name == "mu03" ? 0.3 : 0.2;
  if (limb_name == "stiff")
    limb.material.youngs_modulus *= 1.2;
  else if (limb_name != "mu03") {
    std::fprintf(stderr, "--limb must be stiff or mu03\n");
    return 2;
  }
  ClosedLoopIk ik(loadPredictor(shippedModelPath(ModelKind::kFfnn)), model, kt_cosserat_sim::SolverOptions{},
                  RefinerOptions{}, FeedbackOptions{}, maneuver_options, commands);
  if (experience) {
    ManeuverPlanner checker(model, kt_cosserat_sim::SolverOptions{}, RefinerOptions{}, maneuver_options);
    const LearnedExperience shipped = learnShippedExperience(checker, model);
    std::printf("%s\n", shipped.note.c_str());
    if (shipped.maneuvers.empty() || ik.setExperience(shipped.maneuvers)) return 1;
  }
  auto solver = kt_cosserat_sim::makeForwardSolver(limb, kt_cosserat_sim::SolverOptions{});
  test::FrictionGoals source(limb, seed);
  Eigen::Vector4d T = Eigen::Vector4d::Zero();
  Eigen::Vector3d tip = solver->solve(T).tipPosition();
  int within = 0, total_commands = 0, with_maneuver = 0;
  std::vector<double> errors;
  const auto start = std::chrono::steady_clock::now();
  for (int g = 0; g < goals; ++g) {
    std::string history;
    const Eigen::Vector3d goal = source.next(&history);
    int sent = 0;
    std::printf("goal %2d (%s):", g, history.c_str());
    double error = (tip - goal).norm();
    do {
      T = ik.predict(tip, T, goal);
      const kt_cosserat_sim::RodSolution s = solver->solve(T);
      if (!s.converged) {
        std::printf(" limb failed to solve\n");
        return 1;
      }
      tip = s.tipPosition();
      error = (tip - goal).norm();
      ++sent;
      std::printf(" %.3f", 1e3 * error);
    } while (error > tolerance && (sent < commands || ik.pending() > 0));
    const int maneuvers = ik.last()->maneuvers;
    std::printf(" mm | %d commands, %d maneuver(s)%s\n", sent, maneuvers, error <= tolerance ? "" : "  MISSED");
    within += error <= tolerance ? 1 : 0;
    with_maneuver += maneuvers > 0 ? 1 : 0;
    total_commands += sent;
    errors.push_back(error);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  double mean = 0.0;
  for (const double e : errors) mean += e / errors.size();
  std::printf(
      "limb %s: %d of %d goals within %.2f mm (%.1f %%), %.2f commands per goal, %d with a maneuver; final error mean "
      "%.4f mm, median %.4f mm, max %.4f mm; %.3f s per goal (IK and limb)\n",
      limb_name.c_str(), within, goals, 1e3 * tolerance, 100.0 * within / goals, double(total_commands) / goals,
      with_maneuver, 1e3 * mean, 1e3 * kt_common::quantile(errors, 0.5),
      1e3 * *std::max_element(errors.begin(), errors.end()), seconds / goals);
  return 0;
}
