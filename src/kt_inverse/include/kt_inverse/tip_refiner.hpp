// Exact inverse kinematics on the Cosserat model: tendon tensions in the box [0, T_max] whose model tip
// reaches a goal r_d, found from a learned guess by a bounded Gauss-Newton / SQP iteration on the forward solver,
// the redundancy of the four tendons resolved by a selectable secondary objective, and goals outside the reachable
// set answered with the nearest reachable tip. With tendon friction (LimbModel::tendon_friction > 0) the model's tip
// depends on the limb's friction state too (tendon_friction.hpp): the refinement is made from the state the limb is in
// when the command is sent and reports the state the command leaves it in. The method, its equations and its
// convergence criteria are described in tip_refiner.cpp and docs/exact_ik.md. Eigen and kt_cosserat_sim only, no ROS.
#pragma once

#include <Eigen/Core>

#include <chrono>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "kt_cosserat_sim/forward_solver.hpp"
#include "kt_cosserat_sim/limb_parameters.hpp"

namespace kt_inverse {

/// The secondary objective phi(T), minimised among the tensions that reach the goal (in the null space of the tip
/// Jacobian). Pair k is (T1, T3) for k = 1 and (T2, T4) for k = 2; its co-contraction is c_k = min of the pair.
enum class Redundancy {
  kMinTension,  ///< phi = sum T_i: no needless co-contraction (one tendon of each pair slack where the tip allows)
  kMinChange,   ///< phi = |T - T_prev|^2 / 2: the command closest to the previous one (smooth trajectories)
  kPretension,  ///< phi = sum_k (c_k - N)^2 / 2: the slack tendon of each pair held at N (stiffness, taut tendons)
};

struct RefinerOptions {
  Redundancy redundancy = Redundancy::kMinTension;
  double pretension = 0.0;  ///< N, the common-mode level of kPretension, within [0, max_tension]
  /// m: converged (reached) when |tip - r_d| is below it: 1 % of the 0.01 mm target, 1000 times the solver's noise
  double tip_tolerance = 1e-6;
  /// m: a goal whose nearest tip lies within this (or within tip_tolerance) counts as reachable and reached, its
  /// distance reported; farther, it is unreachable. The default is the model's own accuracy: the tip at the default
  /// 25 backbone nodes lies within 0.05 mm of the converged one (kt_cosserat_sim's limb_model.md), so a goal that
  /// close to the reachable set is not told apart from it by the model. In [0, kMaxReachTolerance].
  double reach_tolerance = 5e-5;
  /// N: converged (with the tip within tip_tolerance) when a step changes no tension by more than this. A pair's
  /// co-contraction moves the tip by only about 1e-5 m/N, so tensions are determined to about tip_tolerance / 1e-5.
  double tension_tolerance = 1e-2;
  int max_iterations = 30;  ///< outer iterations (each one Jacobian)
  int restarts = 8;         ///< extra starts for an unreachable goal (against local minima of the distance)
  /// With friction: the sliding-direction pieces searched before the restarts, best ranked first (16: every piece).
  /// The single-command attempt of a ManeuverPlanner searches fewer.
  int max_pieces = 16;
};

/// m, the largest RefinerOptions::reach_tolerance: 1 mm, twenty times the model's accuracy. Beyond it a miss is a
/// goal off the reachable set, not the model's error.
constexpr double kMaxReachTolerance = 1e-3;

/// m: an answer this close to the goal is final. A start that ends stationary rather than within tip_tolerance does
/// so within it of an exactly reachable goal (on the test split the refined tips lie at most 0.0034 mm off,
/// docs/exact_ik.md); a farther answer, even within reach_tolerance, is retried from other starts for a nearer tip.
constexpr double kSettledDistance = 1e-5;

/// The problem with the options for a model whose tensions are bounded by max_tension (N), or nothing.
std::optional<std::string> validate(const RefinerOptions& options, double max_tension);
/// The problem with a reach tolerance (m): not finite, negative or above kMaxReachTolerance; or nothing.
std::optional<std::string> validateReachTolerance(double reach_tolerance);
/// Whether a tip `distance` (m) from the goal counts as reaching it: within tip_tolerance or reach_tolerance.
inline bool withinReach(const RefinerOptions& options, double distance) {
  return distance <= options.tip_tolerance || distance <= options.reach_tolerance;
}
/// "min_tension", "min_change", "pretension" (N = 0) or "pretension=N" into options.redundancy / options.pretension;
/// the problem otherwise (options unchanged). The range of N is checked by validate().
std::optional<std::string> parseRedundancy(const std::string& text, RefinerOptions& options);
/// "min_tension", "min_change", "pretension=N".
std::string redundancyName(const RefinerOptions& options);

enum class RefineStatus {
  kReached,       ///< |tip - r_d| <= tip_tolerance, the secondary objective at its minimum
  kNearest,       ///< no tensions in the box reach r_d within reach_tolerance: tip is the nearest reachable tip
  kNotConverged,  ///< iteration limit; tip is the best found (reachable says whether it is within reach_tolerance)
  kSolverFailed,  ///< the forward model failed for the guess; tensions = the clamped guess, tip unknown (NaN)
};
const char* toString(RefineStatus status);

/// Thrown by a forward solve of a refiner whose deadline (TipRefiner::setDeadline) has passed: the search is
/// abandoned between two solves, and the refiner stays usable.
class DeadlinePassed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
using Deadline = std::optional<std::chrono::steady_clock::time_point>;

struct RefineResult {
  RefineStatus status = RefineStatus::kSolverFailed;
  Eigen::Vector4d tensions = Eigen::Vector4d::Zero();  ///< N, within [0, max_tension]
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();       ///< m, limb_base: the model's tip for `tensions`
  bool reachable = false;                              ///< withinReach(options, distance)
  double distance = 0.0;  ///< m, |tip - r_d|: for an unreachable goal the distance to the nearest reachable tip
  int iterations = 0;     ///< outer iterations, all starts together
  int solves = 0;         ///< forward solves, all starts together
  /// Sliding-direction patterns the refinement worked on (with friction: see tip_refiner.cpp); 1 without friction.
  int direction_passes = 0;
  /// The friction state after `tensions` are applied from the refinement's state, for the caller to carry to the next
  /// command: with friction the state the answer's solve left (directions, base tensions and the tension profile);
  /// without friction, and for kSolverFailed (whose tensions are the clamped guess), nextFrictionState(state,
  /// tensions).
  kt_cosserat_sim::FrictionState friction_state;
  std::string message;  ///< why, for kNotConverged and kSolverFailed; empty otherwise
  /// The commands (N) to send, in order, before `tensions` (an approach maneuver of a ManeuverPlanner,
  /// maneuver_planner.hpp): empty when the single command `tensions` is the answer (always for TipRefiner).
  /// `friction_state`, `tip` and `distance` are those after the last command, `tensions`.
  std::vector<Eigen::Vector4d> approach;

  /// The commands the goal uses: approach.size() + 1.
  int commands() const { return static_cast<int>(approach.size()) + 1; }
  /// Whether the goal needed an approach maneuver (more than one command).
  bool maneuver() const { return !approach.empty(); }
};

/// `r` with the tip `tip` (m), a solve of r.tensions, for the goal r_d: its distance and reach, and a kReached or
/// kNearest status made the one that reach says (other statuses kept).
void setTip(RefineResult& r, const Eigen::Vector3d& r_d, const Eigen::Vector3d& tip, const RefinerOptions& options);

class TipRefiner {
 public:
  /// Throws std::invalid_argument for an invalid model, solver options or refiner options (the problem named).
  TipRefiner(const kt_cosserat_sim::LimbModel& model, const kt_cosserat_sim::SolverOptions& solver,
             const RefinerOptions& options);
  ~TipRefiner();
  TipRefiner(TipRefiner&&) noexcept;
  TipRefiner& operator=(TipRefiner&&) noexcept;

  /// Tensions that reach the goal r_d (m, limb_base), starting from the guess T0 (N; e.g. a TensionPredictor's
  /// output, clamped into the box here). T_prev (N) is the previous command, used by kMinChange (and as one of the
  /// restarts). `state` is the limb's friction state when the command is sent (the one the previous command left,
  /// RefineResult::friction_state; default: at rest): every trial solve starts from it, so the answer does not depend
  /// on the refinement's own trials. Without friction it changes nothing. Throws std::invalid_argument for a
  /// non-finite r_d, T0 or T_prev, or a state whose base tensions are not within the box. The forward solver stays
  /// warm from its last solve (near the result's tensions), so a sequence of nearby goals is cheap.
  RefineResult refine(const Eigen::Vector3d& r_d, const Eigen::Vector4d& T0, const Eigen::Vector4d& T_prev,
                      const kt_cosserat_sim::FrictionState& state = kt_cosserat_sim::FrictionState{});
  /// refine() with T_prev = T0, from rest.
  RefineResult refine(const Eigen::Vector3d& r_d, const Eigen::Vector4d& T0) { return refine(r_d, T0, T0); }

  /// The model's tip (m) for tensions in the box applied from the friction state `state` (default: at rest; the
  /// same validation as refine()), std::invalid_argument otherwise; nullopt when the solver fails. `after`, when
  /// given, receives the friction state the tensions leave (with the tension profile the solve records).
  std::optional<Eigen::Vector3d> tip(const Eigen::Vector4d& tensions,
                                     const kt_cosserat_sim::FrictionState& state = kt_cosserat_sim::FrictionState{},
                                     kt_cosserat_sim::FrictionState* after = nullptr);

  const RefinerOptions& options() const { return options_; }
  /// Replaces the redundancy objective and its pretension (a goal's own, kt_inverse_node's ReachTip action); throws
  /// std::invalid_argument, changing nothing, when validate() refuses them.
  void setRedundancy(Redundancy redundancy, double pretension);
  double maxTension() const { return max_tension_; }
  /// From now on each forward solve of refine() and tip() first throws DeadlinePassed once `deadline` has passed;
  /// nothing (the default) never does, and the answers are then those without a deadline.
  void setDeadline(const Deadline& deadline);
  /// ForwardSolver::setTolerance for the forward solves from now on (SolverOptions::tolerance at construction); the
  /// warm starts stay.
  void setSolverTolerance(double tolerance);

 private:
  struct Solver;
  // refine() on a limb with tendon friction (tip_refiner.cpp).
  RefineResult refineWithFriction(const Eigen::Vector3d& r_d, const Eigen::Vector4d& T0, const Eigen::Vector4d& T_prev,
                                  const kt_cosserat_sim::FrictionState& state);
  // Throws std::invalid_argument (naming `caller`) for a state refine() and tip() cannot start from.
  void checkState(const kt_cosserat_sim::FrictionState& state, const char* caller);
  RefinerOptions options_;
  double max_tension_;
  bool friction_;  // tendon_friction > 0: the tip depends on the friction state
  std::unique_ptr<Solver> solver_;
};

}  // namespace kt_inverse
