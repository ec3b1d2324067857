// The inverse-kinematics query of kt_inverse_node's kt/solve_tip service without ROS: the tensions (one command, or
// an approach maneuver under tendon friction) that put the IK model's tip on a target, planned as the node plans a
// goal's first command (the learned model's guess refined by a ManeuverPlanner on the same limb model, refiner and
// maneuver options and tension box), from a seed state, without commanding anything. TipSolver owns its own learned
// model and planner: a query leaves the node's model history, friction state and queue as they were. The IK model is
// the one the node plans on at the query (LimbSnapshot::model: its online refit, closed_loop_ik.hpp, included).
//
// The state the query starts from:
// - a seed (TipQuery::seed): the limb holds those tensions, pulled on from rest (its friction state is the one that
//   history leaves on the IK model; its tip is the IK model's for them);
// - otherwise the latest measured limb state (LimbSnapshot::measured: tip and tensions), with the friction state the
//   node carries for its IK model (LimbSnapshot::friction, ClosedLoopIk::frictionState) or, when it carries none
//   (~refine off), the measured tensions pulled on from rest;
// - with neither: kRejected.
// A timeout bounds the solve: the planner's forward solves check a deadline (TipRefiner::setDeadline), and a passed
// one abandons the search between two solves (kFailed, the message says so); no thread is started or stopped.
#pragma once

#include "waypoint_executor.hpp"

#include "kt_inverse/maneuver_planner.hpp"
#include "kt_inverse/tension_predictor.hpp"
#include "kt_inverse/tip_refiner.hpp"

#include <Eigen/Core>

#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace kt_inverse {
namespace inverse_node {

struct TipQuery {
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  // m, in the base frame (the node applied its goal policy)
  std::string redundancy;                            // parseRedundancy's text; empty: the solver's refiner options
  std::optional<Eigen::Vector4d> seed;               // N, the tensions the limb holds (see the file comment)
  double timeout = 0.0;                              // s, the most the solve may take; 0 (or >= 1e6): no limit
};

/// What the node knows of the limb: its measured state and friction state for a query without a seed, and the IK
/// model it plans on now.
struct LimbSnapshot {
  std::optional<Measurement> measured;                     // the latest measured limb state
  std::optional<kt_cosserat_sim::FrictionState> friction;  // the IK model's friction state the node carries
  /// ClosedLoopIk::model(): the configured IK model, or its online refit (same tension box); unset: the solver's.
  std::optional<kt_cosserat_sim::LimbModel> model;
};

/// The numbers are kt_msgs/SolveTip's status codes.
enum class TipStatus { kReached = 0, kUnreachable = 2, kFailed = 3, kRejected = 4 };

struct TipAnswer {
  TipStatus status = TipStatus::kFailed;
  std::string message;  // the reason, for anything but kReached
  /// N, the final command (the nearest reachable tip's for kUnreachable); NaN for kFailed and kRejected
  Eigen::Vector4d tension = Eigen::Vector4d::Constant(NAN);
  Eigen::Vector3d model_tip = Eigen::Vector3d::Constant(NAN);  // m, the IK model's tip after the plan
  double nearest_distance = NAN;                               // m, |model_tip - target|
  bool reachable = false;                                      // within the refiner's reach tolerance
  std::vector<Eigen::Vector4d> plan;                           // N, the commands in order; the last is `tension`
};

class TipSolver {
 public:
  /// `model`'s max_tension is the tension box. Throws std::invalid_argument for a null guess or an invalid model,
  /// solver, refiner or maneuver set (the planner's).
  TipSolver(std::unique_ptr<TensionPredictor> guess, const kt_cosserat_sim::LimbModel& model,
            const kt_cosserat_sim::SolverOptions& solver, const RefinerOptions& refiner,
            const ManeuverOptions& maneuvers);
  ~TipSolver();

  /// Never throws for bad input: a non-finite target, a bad redundancy text, a seed that is not finite or outside
  /// [0, max_tension], a negative or non-finite timeout, no seed and no measured state are kRejected; a learned model
  /// that refuses the input, an IK model that cannot be solved or a passed timeout kFailed.
  TipAnswer solve(const TipQuery& query, const LimbSnapshot& limb);

  double maxTension() const { return model_.max_tension; }
  /// Its planners start from `maneuvers` (ManeuverPlanner::learn on the IK model: its problem is returned and nothing
  /// changes when it refuses them), also the ones it makes later for another redundancy or the same IK model.
  std::optional<std::string> setExperience(const std::vector<SolvedManeuver>& maneuvers);

 private:
  // The planner of `options`: the default one, or one made for another redundancy (kept until another is asked).
  ManeuverPlanner& planner(const RefinerOptions& options);
  // The planners made again for `model` when it is another than model_.
  void useModel(const kt_cosserat_sim::LimbModel& model);
  // setExperience's maneuvers into a planner of model_ made afresh.
  void learnExperience(ManeuverPlanner& planner) const;
  TipAnswer plan(ManeuverPlanner& planner, const TipQuery& query, const LimbSnapshot& limb);

  std::unique_ptr<TensionPredictor> guess_;
  kt_cosserat_sim::LimbModel model_;
  kt_cosserat_sim::SolverOptions solver_;
  RefinerOptions refiner_;
  ManeuverOptions maneuvers_;
  std::vector<SolvedManeuver> experience_;  // setExperience's, of the IK model model_ started as
  kt_cosserat_sim::LimbModel experience_model_;
  ManeuverPlanner default_planner_;
  std::optional<ManeuverPlanner> other_planner_;
  std::string other_redundancy_;  // redundancyName of other_planner_'s options
};

}  // namespace inverse_node
}  // namespace kt_inverse
