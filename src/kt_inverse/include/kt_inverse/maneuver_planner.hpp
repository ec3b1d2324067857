// Approach maneuvers for a limb with tendon friction: when no single command from the limb's friction state puts the
// tip on the goal, a short sequence does. The law it relies on (kt_cosserat_sim/tendon_friction.hpp, the stick rule):
// releasing every tendon to 0 N slides every tendon fully (the sliding profile 0 e^{+mu theta} lies below any
// profile), which puts the limb exactly into the rest state whatever its history; from rest, tensions P pulled on
// slide every tendon fully (the plain capstan law P_i e^{-mu theta_i}), and a release from P to F <= P sticks the
// distal part of each released tendon at its pulled profile. So the tip of the maneuver
//   [0, P, F]   (release everything, pull past, release onto the goal)
// is a function of the 8 tensions (P, F) alone, history-free and smooth on 0 <= F <= P <= T_max: the overshoot P - F
// is the third coordinate that a single command, whose reach is fixed by the stuck profile it starts from, lacks.
// The planner tries the single command first (TipRefiner, with a bounded search), then solves for (P, F) by damped
// Gauss-Newton with Broyden updates in a trust region with an active set on the bounds, warm-started from the maneuvers
// it solved before (the function is the same for every goal, so a solved maneuver and its Jacobian are a start for any
// later goal), then from the pull from rest that TipRefiner finds, then from the single command's answer, then from
// starts spread over the box, within a budget of solves per goal (ManeuverOptions::max_solves). The search solves at a
// looser tolerance than the limb's and solves its answer again at the limb's (ManeuverOptions::search_tolerance).
// Method, choice and measured figures: docs/exact_ik.md ("Approach maneuvers"); equations: maneuver_planner.cpp. Eigen
// and kt_cosserat_sim only.
#pragma once

#include <Eigen/Core>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "kt_cosserat_sim/forward_solver.hpp"
#include "kt_cosserat_sim/limb_parameters.hpp"
#include "kt_inverse/maneuver_experience.hpp"
#include "kt_inverse/tip_refiner.hpp"

namespace kt_inverse {

struct ManeuverOptions {
  /// false: no maneuvers, every goal gets the single command of TipRefiner (for limbs where intermediate motion is not
  /// allowed); the answers are then TipRefiner's, bit for bit.
  bool enabled = true;
  /// Sliding-direction pieces the single-command attempt searches (RefinerOptions::max_pieces) before a maneuver.
  int single_pieces = 1;
  /// Iterations per stage of the single-command attempt (RefinerOptions::max_iterations, at most).
  int single_iterations = 8;
  /// true: the single command is tried before the maneuvers, so a goal it reaches gets one command (the least motion:
  /// the default, for the node); false: after the starts from solved maneuvers (before them while none is solved),
  /// several times cheaper on walks of goals but mostly answered by maneuvers (kt_ik; docs/exact_ik.md).
  bool single_first = true;
  /// Gauss-Newton iterations of one maneuver start.
  int max_iterations = 40;
  /// Solved maneuvers nearest to the goal tried as starts (the first starts).
  int memory_starts = 3;
  /// Maneuver starts tried before giving up: the memory's, the pull from rest, the single command's answer pulled
  /// past the state's profiles, then starts spread over the box.
  int starts = 12;
  /// Forward solves of the maneuver search of one goal after which no further start is begun (a goal that no start
  /// reaches within it is answered with the nearest tip found).
  int max_solves = 1200;
  /// Solved maneuvers kept as starts for later goals (the oldest dropped beyond it; learn() counts too).
  int memory = 4096;
  /// N m, the equilibrium residual at which the forward solves of the search stop (SolverOptions::tolerance) when it
  /// is looser than the limb's: a search solve then takes about two fixed-point iterations fewer, and its tip lies
  /// within about 1e-6 m of the limb's. The answer's commands are solved again at the limb's tolerance, which gives
  /// the tip, the distance and the friction state reported, and a goal whose tip is then not within tip_tolerance is
  /// searched on at the limb's tolerance from there. At most the limb's tolerance (0 for instance): every solve at the
  /// limb's tolerance, the answers those of such a search. Within [0, kt_cosserat_sim::kMaxSolverTolerance].
  double search_tolerance = 1e-7;
};

/// The problem with the options, or nothing.
std::optional<std::string> validate(const ManeuverOptions& options);

/// ManeuverPlanner::learn solves this many of the maneuvers it is given on its limb, spread over the list...
constexpr int kCheckedManeuvers = 8;
/// ...and refuses them when a tip it solves is farther than this (m) from the tip the maneuver gives (the search's
/// tolerance moves a tip by about 1e-6 m; another limb, friction or solver by far more).
constexpr double kExperienceTipTolerance = 1e-5;

class ManeuverPlanner {
 public:
  /// Throws std::invalid_argument for an invalid model, solver options, refiner options or maneuver options.
  ManeuverPlanner(const kt_cosserat_sim::LimbModel& model, const kt_cosserat_sim::SolverOptions& solver,
                  const RefinerOptions& refiner, const ManeuverOptions& options);
  ~ManeuverPlanner();
  ManeuverPlanner(ManeuverPlanner&&) noexcept;
  ManeuverPlanner& operator=(ManeuverPlanner&&) noexcept;

  /// The commands that put the tip on r_d (m, limb_base) from the friction state `state`, T0 the guess and T_prev the
  /// previous command (TipRefiner::refine's meaning). Without friction, or with maneuvers off, TipRefiner::refine's
  /// answer. Otherwise: the single command when it reaches the goal within tip_tolerance (tried before the maneuvers
  /// or after the starts from solved maneuvers: ManeuverOptions::single_first), else an approach maneuver
  /// (RefineResult::approach holds the commands before the last; the zero command is left out when `state` is at
  /// rest already, the release when F = P), else, when no maneuver reaches the goal either, TipRefiner::refine's
  /// nearest answer or the nearest maneuver, whichever is nearer (status kNearest). `solves` counts every forward
  /// solve of the goal, `iterations` the Gauss-Newton iterations of the maneuvers with the refiner's. Throws
  /// std::invalid_argument as TipRefiner::refine does.
  RefineResult plan(const Eigen::Vector3d& r_d, const Eigen::Vector4d& T0, const Eigen::Vector4d& T_prev,
                    const kt_cosserat_sim::FrictionState& state = kt_cosserat_sim::FrictionState{});

  /// The solved maneuvers kept as starts (at most ManeuverOptions::memory), oldest first: what learn() of a planner of
  /// the same limb takes (maneuver_experience.hpp saves them).
  std::vector<SolvedManeuver> experience() const;
  /// Adds `maneuvers`, in their order, as if this planner had solved them last (beyond ManeuverOptions::memory the
  /// oldest are dropped). They must be of this limb: within its bounds (F_i >= 0, O_i >= 0, F_i + O_i <= max_tension)
  /// and, for kCheckedManeuvers of them spread over the list (all when fewer), the tip solved on this limb within
  /// kExperienceTipTolerance of the maneuver's. Otherwise, and for a limb without tendon friction or with maneuvers
  /// off, returns the problem and adds nothing. The answers do not depend on the experience's being right, only their
  /// cost: every start is solved afresh, and an unchecked tip or a wrong Jacobian only makes a start a poorer one.
  std::optional<std::string> learn(const std::vector<SolvedManeuver>& maneuvers);
  /// Forgets the solved maneuvers (a new limb or model; the answers do not depend on it, only their cost).
  void forget();
  /// TipRefiner::setDeadline for every forward solve of plan() (its refiners'): DeadlinePassed once it has passed.
  void setDeadline(const Deadline& deadline);

  const ManeuverOptions& options() const { return options_; }
  TipRefiner& refiner();
  const TipRefiner& refiner() const;
  /// TipRefiner::setRedundancy on every refiner of the planner.
  void setRedundancy(Redundancy redundancy, double pretension);

 private:
  struct Impl;
  ManeuverOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace kt_inverse
