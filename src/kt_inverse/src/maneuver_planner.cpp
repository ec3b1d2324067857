// Approach maneuvers under tendon friction (maneuver_planner.hpp; reference: docs/exact_ik.md, "Approach maneuvers").
//
// The law. With the stick rule (tendon_friction.hpp) a released tendon's profile is min(P_i(s), T_i(0) e^{+mu theta}):
// released to T_i(0) = 0 it is 0 along the whole tendon whatever P_i was, and a tendon already at 0 N has a zero
// profile (it got there by such a release, or it never left rest). So the command 0 puts the limb into the rest state
// from any state: every profile 0, the shape the rest shape. From there a command P pulls every tendon with P_i > 0
// (profile max(0, P_i e^{-mu theta}) = the plain capstan law), and a command F <= P releases the tendons with
// F_i < P_i (their distal part sticking at P's profile) and keeps the others. The tip of [0, P, F], g(P, F), depends on
// (P, F) alone: the same function for every goal and every history, smooth on 0 <= F <= P <= T_max (the front where a
// released profile meets the stuck one moves smoothly with F_i; at F_i = P_i the release slope is one-sided).
//
// The choice. (1) The single command from the state: TipRefiner with its pieces bounded (ManeuverOptions::
// single_pieces, no restarts). Reached within tip_tolerance: that is the answer (one command). It is tried first with
// single_first or an empty memory, else after the memory's starts (on a walk the previous maneuver, Broyden-updated,
// reaches the next goal in about 15 solves, the single command's search costs 40-90 and mostly fails). (2) The
// maneuver: solve g(F + O, F) = r_d for x = (F, O) in R^8 (O = P - F >= 0 the overshoot), bounds F_i in [0, T_max], O_i
// in [0, T_max - F_i]. O_i is not bounded further: beyond the overshoot at which tendon i's own release slides it
// fully, its pull still moves the tip through the pulled shape that the other tendons' stuck profiles keep (a bound
// there cut off most of the jumps' goals, 70-87 mm away). Starts, cheapest first, at most `starts`: the solved
// maneuvers whose tips lie nearest the goal (memory_starts, each with the Jacobian it ended with; one whose tip starts
// within kNearStart of the goal is cut after kNearStartIterations, and goes on at once when it ended within
// kContinueNear); the pull from rest [0, T] (P = F = T, T by TipRefiner from the rest state: every pulled tendon
// slides, so the tip is the plain capstan law's, smooth in T, and one sliding piece reaches any goal that some pull
// from rest reaches); the cut start that is still the best maneuver, continued; the single command (when not tried
// yet); the single command's answer T released onto from a pull past T and the state's stuck profiles (P = max(T, the
// profiles' largest tensions)); then, while the goal's solves stay below max_solves, pulls and releases spread over the
// box as a jump leaves them (P = max(a, b), F = b for uniform a, b, from a generator seeded afresh for every goal),
// each the one of kSpreadDraws such draws whose tip lies nearest the goal. (3)
// When no start reaches the goal and the best maneuver is more than kFarFromGoal away, a bounded TipRefiner search
// (kNearestPieces pieces, kNearestRestarts restarts) gives the nearest single command, and the nearer of it and the
// best maneuver is the answer (kNearest beyond reach_tolerance). The cost of a goal is so bounded: about max_solves
// plus one start (at most max_iterations fresh Jacobians) plus the bounded search.
//
// One start. Damped Gauss-Newton (Levenberg-Marquardt) with the minimum-norm step
//   Delta = J_f^T (J_f J_f^T + lambda I)^{-1} e,   e = r_d - g(x),
// over the free variables f (an active set: a variable whose step leaves its bound is fixed there and the step
// recomputed for the others, at most 8 times). Among the 5-dimensional set of maneuvers that reach the goal this picks
// the one nearest the start, so a walk of goals gets a walk of maneuvers (the start is the previous goal's); the
// co-contraction, whose effect on the tip is about 1e-5 m/N, and the overshoot beyond what the goal needs are not
// raised. The step is cut to a trust region (largest tension change kInitialRadius, doubled after an accepted trial up
// to kMaxRadius). A trial is accepted when |e| decreases; a rejected one is retried with a fresh Jacobian, then with
// the radius quartered. Broyden's update J <- J + (y - J s) s^T / |s|^2 after every trial, and a fresh Jacobian after
// an accepted trial that left more than kSlowProgress of the distance. The fresh Jacobian by one-sided
// differences in (P, F): dg/dP_i with F fixed (2 solves each: the pull, then the release) and dg/dF_i with P fixed
// (1 solve each, from the cached pull state), so that dg/dO_i = dg/dP_i and dg/dF_i|_O = dg/dP_i + dg/dF_i|_P: 12
// solves. A trial costs 2 solves (the zero command is solved once per goal: the rest state the pulls start from). Ends:
// |e| <= tip_tolerance (reached), max_iterations, less than tip_tolerance gained by a step on a fresh Jacobian, or the
// radius below kMinRadius (stationary: this start's nearest tip).
//
// The search's tolerance. Every solve of the search above (the single command's, the maneuvers' trials and
// Jacobians, the nearest command's) stops at ManeuverOptions::search_tolerance, looser than the limb's: the fixed
// point of a solve with friction converges about tenfold per iteration, so 1e-7 N m against the limb's 1e-9 saves
// about two of its five to eight iterations, and the tips move by about 1e-7 m (at most 1e-6 m measured), a hundredth
// of what a Gauss-Newton step or a forward difference (1e-3 N) needs to be right. The answer is then solved again at
// the limb's tolerance (the maneuver's pull and release from the rest state, or the single command from the state):
// its tip, distance and friction state are the limb's. Where the search reached the goal and that tip is not within
// tip_tolerance of it, the same start goes on at the limb's tolerance (the maneuver's Gauss-Newton with its Jacobian,
// the single command's refinement from its answer).
#include "kt_inverse/maneuver_planner.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <tuple>

namespace kt_inverse {
namespace {

using Vector3d = Eigen::Vector3d;
using Vector4d = Eigen::Vector4d;
using Vector8d = Eigen::Matrix<double, 8, 1>;
using Jacobian = Eigen::Matrix<double, 3, 8>;  // dg/d(F, O)
using kt_cosserat_sim::FrictionState;

constexpr double kStep = 1e-3;            // N, forward-difference step
constexpr double kInitialDamping = 1e-6;  // lambda relative to the mean eigenvalue of J J^T
// N, the trust region of a step (largest change of one tension): first, largest, and the smallest before a start
// counts as stationary.
constexpr double kInitialRadius = 1.0;
constexpr double kMaxRadius = 4.0;
constexpr double kMinRadius = 1e-4;
// A step that leaves more than this fraction of the distance is slow progress: the Jacobian is measured afresh. Near
// 1: Broyden's steps, 2 solves each, mostly gain less than half and still cost less than a fresh Jacobian (12 solves;
// measured: 41 solves per walk goal against 67 at 0.5, 36 at 1 but more jump goals missed).
constexpr double kSlowProgress = 0.95;
// m, a best maneuver this far from the goal leaves it to TipRefiner::refine's search for the nearest tip (a goal out
// of the workspace); closer, the maneuver's tip is the nearest one reported.
constexpr double kFarFromGoal = 1e-3;
constexpr int kActiveSetPasses = 8;
// The nearest single command of a goal no maneuver reaches: the best ranked sliding-direction pieces and restarts
// searched (TipRefiner's full search costs thousands of solves under friction).
constexpr int kNearestPieces = 2;
constexpr int kNearestRestarts = 2;
constexpr unsigned kSeed = 20261223;  // the spread starts' generator
// Draws evaluated per spread start (2 solves each), the start the one whose tip is nearest the goal: a uniform draw
// mostly lies hundreds of millimetres off and many end, stationary, far from the goal (measured on 3000 jumps with
// the shipped experience: 24 goals missed against 28 with one draw, 23 with 16; solves per goal 69 against 73).
constexpr int kSpreadDraws = 4;
// m and iterations: a solved maneuver whose tip starts within kNearStart of the goal converges within a few
// iterations when it converges at all, while one that stalls against a bound ends only once its radius has been
// quartered below kMinRadius, each time on a fresh Jacobian (12 solves): so a near start is cut after
// kNearStartIterations, and the next start is tried. A far one, which converges from hundreds of millimetres while the
// memory is young, is not cut.
constexpr double kNearStart = 0.03;
constexpr int kNearStartIterations = 8;
// m: a cut start that ended this near the goal was converging: it goes on at once (max_iterations, its Jacobian).
constexpr double kContinueNear = 1e-4;

// The limb at rest: every base tension 0 and no tension in any profile (tendon_friction.hpp).
bool atRest(const FrictionState& state) {
  if (!state.base_tensions.isZero(0.0)) return false;
  for (const auto& point : state.profile)
    if (!point.isZero(0.0)) return false;
  return true;
}

struct Memory {
  Vector8d x;
  Vector3d tip;
  Jacobian J;
};

}  // namespace

std::optional<std::string> validate(const ManeuverOptions& o) {
  if (o.single_iterations < 1)
    return "single_iterations must be at least 1 (got " + std::to_string(o.single_iterations) + ")";
  if (o.single_pieces < 1 || o.single_pieces > 16)
    return "single_pieces must be within [1, 16] (got " + std::to_string(o.single_pieces) + ")";
  if (o.max_iterations < 1) return "max_iterations must be at least 1 (got " + std::to_string(o.max_iterations) + ")";
  if (o.starts < 1) return "starts must be at least 1 (got " + std::to_string(o.starts) + ")";
  if (o.memory_starts < 0 || o.memory_starts > o.starts)
    return "memory_starts must be within [0, starts] (got " + std::to_string(o.memory_starts) + ")";
  if (o.max_solves < 1) return "max_solves must be at least 1 (got " + std::to_string(o.max_solves) + ")";
  if (o.memory < 0) return "memory must not be negative (got " + std::to_string(o.memory) + ")";
  // 0 (or anything up to the limb's tolerance) solves everything at the limb's; above the solver's range no solve
  // would iterate.
  if (!(o.search_tolerance >= 0.0 && o.search_tolerance <= kt_cosserat_sim::kMaxSolverTolerance)) {
    std::ostringstream out;
    out << "search_tolerance must be within [0, " << kt_cosserat_sim::kMaxSolverTolerance << "] N m (got "
        << o.search_tolerance << ")";
    return out.str();
  }
  return std::nullopt;
}

struct ManeuverPlanner::Impl {
  Impl(const kt_cosserat_sim::LimbModel& model, const kt_cosserat_sim::SolverOptions& solver,
       const RefinerOptions& refiner_options, const ManeuverOptions& maneuver_options)
      : o(refiner_options),
        m(maneuver_options),
        max_tension(model.max_tension),
        friction(model.tendon_friction > 0.0),
        limb_tolerance(solver.tolerance),
        search_tolerance(std::max(solver.tolerance, maneuver_options.search_tolerance)),
        full(model, solver, refiner_options),
        single(model, atTolerance(solver, search_tolerance), singleOptions(refiner_options, maneuver_options)),
        bounded(model, atTolerance(solver, search_tolerance), nearestOptions(refiner_options)),
        rest_pull(model, atTolerance(solver, search_tolerance), pullOptions(refiner_options)) {}

  static kt_cosserat_sim::SolverOptions atTolerance(kt_cosserat_sim::SolverOptions s, double tolerance) {
    s.tolerance = tolerance;
    return s;
  }

  static RefinerOptions singleOptions(RefinerOptions o, const ManeuverOptions& m) {
    o.max_pieces = m.single_pieces;
    o.restarts = 0;
    o.max_iterations = std::min(o.max_iterations, m.single_iterations);
    return o;
  }

  // The single command from rest: one sliding-direction piece is all there is (every pulled tendon slides), the
  // refiner's iterations (the single attempt's few end most such goals 1 to 30 um short, and the maneuver's
  // Gauss-Newton from there raises an overshoot: three commands for a goal that two reach).
  static RefinerOptions pullOptions(RefinerOptions o) {
    o.max_pieces = 1;
    o.restarts = 0;
    return o;
  }

  // The search for the nearest single command of a goal no maneuver reached, bounded (kNearestPieces,
  // kNearestRestarts).
  static RefinerOptions nearestOptions(RefinerOptions o) {
    o.max_pieces = std::min(o.max_pieces, kNearestPieces);
    o.restarts = std::min(o.restarts, kNearestRestarts);
    return o;
  }

  // The state of one goal's maneuver search.
  struct Goal {
    Vector3d r_d;
    FrictionState rest;  // the state the pulls start from
    int solves = 0;
  };

  // A maneuver evaluated: its tip and what the commands leave.
  struct Point {
    Vector8d x;
    Vector3d tip;
    FrictionState pulled;  // after P
    FrictionState after;   // after the last command
  };

  static Vector4d pull(const Vector8d& x) { return x.head<4>() + x.tail<4>(); }

  // The upper bounds of x at p: F_i <= T_max - O_i, O_i <= T_max - F_i.
  Vector8d upper(const Vector8d& x) const {
    Vector8d u;
    for (int i = 0; i < 4; ++i) {
      u(i) = max_tension - x(4 + i);
      u(4 + i) = max_tension - x(i);
    }
    return u;
  }

  // x within its bounds: F in [0, T_max], O in [0, T_max - F].
  Vector8d clamp(Vector8d x) const {
    for (int i = 0; i < 4; ++i) {
      x(i) = std::clamp(x(i), 0.0, max_tension);
      x(4 + i) = std::clamp(x(4 + i), 0.0, max_tension - x(i));
    }
    return x;
  }

  std::optional<Vector3d> solve(Goal& goal, const Vector4d& T, const FrictionState& from, FrictionState& after) {
    ++goal.solves;
    return single.tip(T, from, &after);
  }

  // The release F from an evaluated pull state (F = P: no release, the pull's tip).
  std::optional<Point> release(Goal& goal, const Vector8d& x, const Point& pulled_point) {
    Point p = pulled_point;
    p.x = x;
    if (x.tail<4>().isZero(0.0)) return p;
    const std::optional<Vector3d> f = solve(goal, x.head<4>(), p.pulled, p.after);
    if (!f) return std::nullopt;
    p.tip = *f;
    return p;
  }

  std::optional<Point> evaluate(Goal& goal, const Vector8d& x) {
    Point p;
    p.x = x;
    const std::optional<Vector3d> f = solve(goal, pull(x), goal.rest, p.pulled);
    if (!f) return std::nullopt;
    p.tip = *f;
    p.after = p.pulled;
    return release(goal, x, p);
  }

  // dg/d(F, O) at p (12 solves; file comment).
  bool freshJacobian(Goal& goal, const Point& p, Jacobian& J) {
    const Vector4d F = p.x.head<4>(), O = p.x.tail<4>(), P = F + O;
    Eigen::Matrix<double, 3, 4> dP, dF;
    for (int i = 0; i < 4; ++i) {
      // dg/dP_i with F fixed: up when it fits, else down while P_i stays above F_i; else (P_i = F_i = T_max) zero.
      double h = P(i) + kStep <= max_tension ? kStep : O(i) >= kStep ? -kStep : 0.0;
      dP.col(i).setZero();
      if (h != 0.0) {
        Vector8d x = p.x;
        x(4 + i) += h;
        const std::optional<Point> q = evaluate(goal, x);
        if (!q) return false;
        dP.col(i) = (q->tip - p.tip) / h;
      }
      // dg/dF_i with P fixed: a release from the cached pull (down when F_i allows, else up while below P_i).
      h = F(i) >= kStep ? -kStep : O(i) >= kStep ? kStep : 0.0;
      dF.col(i).setZero();
      if (h != 0.0) {
        Vector8d x = p.x;
        x(i) += h;
        x(4 + i) -= h;
        const std::optional<Point> q = release(goal, x, p);
        if (!q) return false;
        dF.col(i) = (q->tip - p.tip) / h;
      } else {
        // F_i = P_i below the step (an idle tendon): the diagonal derivative, both moving up together.
        Vector8d x = p.x;
        x(i) += kStep;
        const std::optional<Point> q = evaluate(goal, x);
        if (!q) return false;
        dF.col(i) = (q->tip - p.tip) / kStep - dP.col(i);
      }
    }
    J.leftCols<4>() = dP + dF;
    J.rightCols<4>() = dP;
    return true;
  }

  // The damped minimum-norm step within the bounds (file comment: the active set).
  Vector8d step(const Jacobian& J, const Vector3d& e, double lambda, const Vector8d& x, const Vector8d& hi) const {
    Eigen::Array<bool, 8, 1> fixed = Eigen::Array<bool, 8, 1>::Constant(false);
    Vector8d delta = Vector8d::Zero();
    for (int pass = 0; pass < kActiveSetPasses; ++pass) {
      Jacobian Jf = J;
      for (int j = 0; j < 8; ++j)
        if (fixed(j)) Jf.col(j).setZero();
      const Vector3d rest = e - J * (fixed.cast<double>().matrix().cwiseProduct(delta));
      const Eigen::Matrix3d A = Jf * Jf.transpose() + lambda * Eigen::Matrix3d::Identity();
      Vector8d free_step = Jf.transpose() * A.ldlt().solve(rest);
      bool changed = false;
      for (int j = 0; j < 8; ++j) {
        if (fixed(j)) continue;
        delta(j) = free_step(j);
        const double lower = 0.0;
        const double upper = std::max(hi(j), x(j));
        if (x(j) + delta(j) < lower || x(j) + delta(j) > upper) {
          delta(j) = std::clamp(x(j) + delta(j), lower, upper) - x(j);
          fixed(j) = true;
          changed = true;
        }
      }
      if (!changed) break;
    }
    return delta;
  }

  // One start (file comment). `J` is the start's Jacobian, measured here when none is given. Returns the end point
  // and its Jacobian (Broyden-updated).
  std::pair<Point, Jacobian> run(Goal& goal, Point p, Jacobian J, bool have_jacobian, int& iterations,
                                 int max_iterations) {
    bool fresh = false;
    if (!have_jacobian) {
      if (!freshJacobian(goal, p, J)) return {p, J};
      fresh = true;
    }
    const double lambda = kInitialDamping * (J * J.transpose()).trace() / 3.0;
    double radius = kInitialRadius;
    for (int k = 0; k < max_iterations; ++k, ++iterations) {
      const Vector3d e = goal.r_d - p.tip;
      const double distance = e.norm();
      if (distance <= o.tip_tolerance) break;
      Vector8d delta = step(J, e, lambda, p.x, upper(p.x));
      const double length = delta.lpNorm<Eigen::Infinity>();
      if (length > radius) delta *= radius / length;
      const Vector8d x = clamp(p.x + delta);
      const Vector8d s = x - p.x;
      std::optional<Point> q;
      if (s.squaredNorm() > 0.0) q = evaluate(goal, x);
      if (q) J += ((q->tip - p.tip) - J * s) * s.transpose() / s.squaredNorm();
      if (q && (goal.r_d - q->tip).norm() < distance) {
        // Slow progress on a Broyden-updated Jacobian: measure it afresh (Gauss-Newton then converges fast).
        const double next = (goal.r_d - q->tip).norm();
        const bool slow = next > kSlowProgress * distance;
        // Less than tip_tolerance gained on a fresh Jacobian: stationary (the nearest tip of this start).
        if (fresh && distance - next < o.tip_tolerance) {
          p = *q;
          break;
        }
        p = *q;
        fresh = false;
        radius = std::min(2.0 * radius, kMaxRadius);
        if (slow && (goal.r_d - p.tip).norm() > o.tip_tolerance) {
          if (!freshJacobian(goal, p, J)) return {p, J};
          fresh = true;
        }
        continue;
      }
      if (!fresh && s.lpNorm<Eigen::Infinity>() > kStep) {
        if (!freshJacobian(goal, p, J)) return {p, J};
        fresh = true;
        continue;
      }
      radius /= 4.0;
      if (radius < kMinRadius) break;  // stationary
    }
    return {p, J};
  }

  // The commands [0, P, F] evaluated (x = (F, P - F), clamped into the bounds).
  std::optional<Point> evaluate(Goal& goal, const Vector4d& P, const Vector4d& F) {
    Vector8d x;
    x << F, P - F;
    return evaluate(goal, clamp(x));
  }

  // A start from an evaluated maneuver without a Jacobian (measured at the start).
  template <class Keep>
  bool startAt(Goal& goal, const Point& p, int& iterations, const Keep& keep) {
    return keep(run(goal, p, Jacobian::Zero(), false, iterations, m.max_iterations));
  }

  // A start from the commands [0, P, F].
  template <class Keep>
  bool startFrom(Goal& goal, const Vector4d& P, const Vector4d& F, int& iterations, const Keep& keep) {
    const std::optional<Point> p = evaluate(goal, P, F);
    return p && startAt(goal, *p, iterations, keep);
  }

  void remember(const Memory& entry) {
    if (m.memory == 0) return;
    if (static_cast<int>(memory.size()) < m.memory) {
      memory.push_back(entry);
    } else {
      memory[next_slot] = entry;
      next_slot = (next_slot + 1) % memory.size();
    }
  }

  // The indices of the memory's entries, the `count` whose tips are nearest the goal first, in that order.
  std::vector<std::size_t> nearestFirst(const Eigen::Vector3d& r_d, std::size_t count) const {
    std::vector<std::size_t> order(memory.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(count), order.end(),
                      [&](std::size_t a, std::size_t b) {
                        return (memory[a].tip - r_d).squaredNorm() < (memory[b].tip - r_d).squaredNorm();
                      });
    return order;
  }

  // The commands of the maneuver ending at `best`: back to rest first unless there already, then its pull, then the
  // release onto its final tensions (none when it releases nothing).
  RefineResult maneuverAnswer(const Point& best, double distance, bool from_rest) const {
    RefineResult r;
    const Vector4d F = best.x.head<4>(), P = pull(best.x);
    if (!from_rest) r.approach.push_back(Vector4d::Zero());
    if (best.x.tail<4>().isZero(0.0)) {
      r.tensions = P;
    } else {
      r.approach.push_back(P);
      r.tensions = F;
    }
    r.tip = best.tip;
    r.distance = distance;
    r.reachable = withinReach(o, distance);
    r.status = r.reachable ? RefineStatus::kReached : RefineStatus::kNearest;
    r.friction_state = best.after;
    return r;
  }

  // The single command's refiner at the limb's tolerance while it lives (the search's again after, also when a
  // deadline throws).
  struct AtLimbTolerance {
    explicit AtLimbTolerance(Impl& impl) : impl(impl) { impl.single.setSolverTolerance(impl.limb_tolerance); }
    ~AtLimbTolerance() { impl.single.setSolverTolerance(impl.search_tolerance); }
    AtLimbTolerance(const AtLimbTolerance&) = delete;
    AtLimbTolerance& operator=(const AtLimbTolerance&) = delete;
    Impl& impl;
  };
  bool verifies() const { return search_tolerance > limb_tolerance; }

  // A single command's answer of the search solved again from `state` at the limb's tolerance: the tip, distance,
  // reach and friction state it reports are then the limb's.
  void solveExactly(const Vector3d& r_d, const FrictionState& state, RefineResult& r, int& solves) {
    if (!verifies() || r.status == RefineStatus::kSolverFailed) return;
    ++solves;
    FrictionState after;
    const AtLimbTolerance exact(*this);
    const std::optional<Vector3d> tip = single.tip(r.tensions, state, &after);
    if (!tip) {
      r.status = RefineStatus::kSolverFailed;
      r.tip.setConstant(std::numeric_limits<double>::quiet_NaN());
      r.distance = std::numeric_limits<double>::quiet_NaN();
      r.reachable = false;
      r.friction_state = kt_cosserat_sim::nextFrictionState(state, r.tensions);
      r.message = "the forward model failed at the limb's tolerance for the answer's tensions";
      return;
    }
    setTip(r, r_d, *tip, o);
    r.friction_state = std::move(after);
  }

  RefineResult maneuver(const Eigen::Vector3d& r_d, const Eigen::Vector4d& T0, const Eigen::Vector4d& T_prev,
                        const FrictionState& state) {
    Goal goal;
    goal.r_d = r_d;
    // The single command (file comment: first, or after the memory's starts).
    RefineResult answer;
    bool single_tried = false;
    int solves = 0, iterations = 0;
    const auto reachedByOne = [&](const RefineResult& r) {
      return r.status == RefineStatus::kReached && r.distance <= o.tip_tolerance;
    };
    const auto trySingle = [&] {
      answer = single.refine(r_d, T0, T_prev, state);
      single_tried = true;
      solves += answer.solves;
      iterations += answer.iterations;
      const bool searched_onto_goal = reachedByOne(answer);
      solveExactly(r_d, state, answer, solves);
      if (searched_onto_goal && !reachedByOne(answer)) {
        // Within tip_tolerance at the search's tolerance only: on from its answer at the limb's.
        const AtLimbTolerance exact(*this);
        RefineResult on = single.refine(r_d, answer.tensions, T_prev, state);
        solves += on.solves;
        iterations += on.iterations;
        if (on.status != RefineStatus::kSolverFailed && on.distance < answer.distance) answer = std::move(on);
      }
      return reachedByOne(answer);
    };
    const auto singleAnswer = [&] {
      answer.solves = solves + goal.solves;
      answer.iterations = iterations;
      return answer;
    };
    if ((m.single_first || memory.empty()) && trySingle()) return answer;

    const bool from_rest = atRest(state);
    goal.rest = state;
    if (!from_rest && !solve(goal, Vector4d::Zero(), state, goal.rest)) {
      if (!single_tried) trySingle();
      return singleAnswer();
    }
    // Starts: the solved maneuvers nearest the goal, then the single command pulled from rest.
    const std::size_t nearest = std::min<std::size_t>(memory.size(), static_cast<std::size_t>(m.memory_starts));
    const std::vector<std::size_t> order = nearestFirst(r_d, nearest);
    std::optional<Point> best;
    Jacobian best_J = Jacobian::Zero();
    const auto keep = [&](const std::pair<Point, Jacobian>& end) {
      if (!best || (r_d - end.first.tip).norm() < (r_d - best->tip).norm()) {
        best = end.first;
        best_J = end.second;
      }
      return (r_d - best->tip).norm() <= o.tip_tolerance;
    };
    bool reached = false;
    int used = 0;
    // The maneuver where a near start was cut goes on once, while it is the best one (file comment).
    std::optional<Vector8d> cut;
    const auto continueCut = [&] {
      if (reached || !cut || best->x != *cut) return;
      cut.reset();
      reached = keep(run(goal, *best, best_J, true, iterations, m.max_iterations));
    };
    for (std::size_t k = 0; k < nearest && !reached && used < m.starts; ++k, ++used) {
      const Memory& start = memory[order[k]];
      const std::optional<Point> p = evaluate(goal, start.x);
      if (!p) continue;
      const bool near = (r_d - p->tip).norm() <= kNearStart;
      const std::pair<Point, Jacobian> end =
          run(goal, *p, start.J, true, iterations, near ? kNearStartIterations : m.max_iterations);
      reached = keep(end);
      if (near && best->x == end.first.x) cut = end.first.x;
      if ((r_d - best->tip).norm() <= kContinueNear) continueCut();
    }
    if (!reached && used < m.starts) {
      ++used;
      // The pull from rest [0, T] (file comment).
      const RefineResult pulled = rest_pull.refine(r_d, T0, T_prev, FrictionState{});
      solves += pulled.solves;
      iterations += pulled.iterations;
      if (pulled.status != RefineStatus::kSolverFailed)
        reached = startFrom(goal, pulled.tensions, pulled.tensions, iterations, keep);
    }
    continueCut();
    if (!reached && !single_tried && trySingle()) return singleAnswer();
    if (!reached && used < m.starts) {
      ++used;
      // The single command's answer T released onto from a pull past both T and the state's stuck profiles (their
      // largest tension, a lower bound of the pull that left them): the maneuver that the state and T approximate.
      const Vector4d T = answer.status == RefineStatus::kSolverFailed ? T0 : answer.tensions;
      Vector4d P = T;
      for (const auto& point : state.profile) P = P.cwiseMax(point);
      reached = startFrom(goal, P.cwiseMin(max_tension), T.cwiseMax(0.0).cwiseMin(max_tension), iterations, keep);
    }
    // Starts spread over the box, as a jump would leave them (a pull past, a release onto a uniform draw; seeded per
    // goal, so that the answer depends on the goal and the memory only), while the budget lasts: each the draw nearest
    // the goal of kSpreadDraws (file comment).
    std::mt19937 random(kSeed);
    std::uniform_real_distribution<double> uniform(0.0, max_tension);
    for (; !reached && used < m.starts && goal.solves < m.max_solves; ++used) {
      std::optional<Point> start;
      for (int draw = 0; draw < kSpreadDraws; ++draw) {
        Vector4d P, F;
        for (int i = 0; i < 4; ++i) {
          P(i) = uniform(random);
          F(i) = uniform(random);
        }
        std::optional<Point> p = evaluate(goal, P.cwiseMax(F), F);
        if (p && (!start || (r_d - p->tip).norm() < (r_d - start->tip).norm())) start = std::move(p);
      }
      if (start) reached = startAt(goal, *start, iterations, keep);
    }
    if (best && verifies()) {
      // The best maneuver solved again at the limb's tolerance; one the search put onto the goal that is not within
      // tip_tolerance there is searched on from there at the limb's tolerance.
      const AtLimbTolerance exact(*this);
      const bool searched_onto_goal = withinReach(o, (r_d - best->tip).norm());
      if (std::optional<Point> p = evaluate(goal, best->x)) {
        best = std::move(p);
        if (searched_onto_goal && (r_d - best->tip).norm() > o.tip_tolerance) {
          const std::pair<Point, Jacobian> end = run(goal, *best, best_J, true, iterations, m.max_iterations);
          if ((r_d - end.first.tip).norm() < (r_d - best->tip).norm()) std::tie(best, best_J) = end;
        }
      } else {
        best.reset();
      }
    }
    if (!best && !single_tried) trySingle();
    solves += goal.solves;
    if (best) {
      const double distance = (r_d - best->tip).norm();
      // A start that stalls within reach_tolerance counts as reaching the goal (TipRefiner's rule, withinReach).
      reached = withinReach(o, distance);
      if (reached) remember(Memory{best->x, best->tip, best_J});
      if (!reached && distance > kFarFromGoal) {
        // The nearest tip of a single command (a bounded search), against the nearest maneuver.
        RefineResult nearest_single = bounded.refine(r_d, T0, T_prev, state);
        solves += nearest_single.solves;
        iterations += nearest_single.iterations;
        solveExactly(r_d, state, nearest_single, solves);
        if (nearest_single.status != RefineStatus::kSolverFailed && nearest_single.distance <= distance) {
          nearest_single.solves = solves;
          nearest_single.iterations = iterations;
          return nearest_single;
        }
      }
      RefineResult r = maneuverAnswer(*best, distance, from_rest);
      r.direction_passes = answer.direction_passes;
      r.iterations = iterations;
      r.solves = solves;
      return r;
    }
    answer.solves = solves;
    answer.iterations = iterations;
    return answer;
  }

  RefinerOptions o;
  ManeuverOptions m;
  double max_tension;
  bool friction;
  // N m: the limb's tolerance and the search's (ManeuverOptions::search_tolerance, never tighter).
  double limb_tolerance, search_tolerance;
  // The refiner at the limb's tolerance (no maneuvers), and the single command's, the nearest command's and the pull
  // from rest's of the search (the single command's also solves the answers again at the limb's tolerance).
  TipRefiner full, single, bounded, rest_pull;
  std::vector<Memory> memory;
  std::size_t next_slot = 0;
};

std::vector<SolvedManeuver> ManeuverPlanner::experience() const {
  const std::vector<Memory>& memory = impl_->memory;
  std::vector<SolvedManeuver> maneuvers;
  maneuvers.reserve(memory.size());
  // The ring's oldest entry is the next one to be replaced.
  for (std::size_t k = 0; k < memory.size(); ++k) {
    const Memory& entry = memory[(impl_->next_slot + k) % memory.size()];
    SolvedManeuver m;
    m.release = entry.x.head<4>();
    m.overshoot = entry.x.tail<4>();
    m.tip = entry.tip;
    m.jacobian = entry.J;
    maneuvers.push_back(m);
  }
  return maneuvers;
}

std::optional<std::string> ManeuverPlanner::learn(const std::vector<SolvedManeuver>& maneuvers) {
  Impl& impl = *impl_;
  if (!impl.friction) return std::string("the limb has no tendon friction: it makes no maneuvers");
  if (!options_.enabled) return std::string("maneuvers are off");
  std::vector<Memory> entries;
  entries.reserve(maneuvers.size());
  for (std::size_t k = 0; k < maneuvers.size(); ++k) {
    const SolvedManeuver& m = maneuvers[k];
    Memory entry;
    entry.x << m.release, m.overshoot;
    entry.tip = m.tip;
    entry.J = m.jacobian;
    // Within the bounds exactly when clamping leaves it as it is (the planner's own maneuvers are clamped).
    const bool finite = entry.x.allFinite() && entry.tip.allFinite() && entry.J.allFinite();
    if (!finite || impl.clamp(entry.x) != entry.x) {
      std::ostringstream out;
      out << "maneuver " << k + 1 << " is not within the limb's bounds (release F and overshoot O at least 0 N, "
          << "F + O at most " << impl.max_tension << " N, every number finite)";
      return out.str();
    }
    entries.push_back(entry);
  }
  const std::size_t checked = std::min<std::size_t>(entries.size(), kCheckedManeuvers);
  for (std::size_t c = 0; c < checked; ++c) {
    const std::size_t k = checked == 1 ? 0 : c * (entries.size() - 1) / (checked - 1);
    Impl::Goal goal;  // pulled from rest, as every maneuver is
    const std::optional<Impl::Point> p = impl.evaluate(goal, entries[k].x);
    const double off = p ? (p->tip - entries[k].tip).norm() : std::numeric_limits<double>::infinity();
    if (!(off <= kExperienceTipTolerance)) {
      std::ostringstream out;
      out << "maneuver " << k + 1 << " is not of this limb: ";
      if (p)
        out << "its tip solved on this limb is " << 1e3 * off << " mm from the tip it gives";
      else
        out << "this limb's solver fails for it";
      out << " (another limb, tendon friction or solver)";
      return out.str();
    }
  }
  for (const Memory& entry : entries) impl.remember(entry);
  return std::nullopt;
}

ManeuverPlanner::ManeuverPlanner(const kt_cosserat_sim::LimbModel& model, const kt_cosserat_sim::SolverOptions& solver,
                                 const RefinerOptions& refiner, const ManeuverOptions& options)
    : options_(options) {
  if (auto problem = validate(options)) throw std::invalid_argument("maneuvers: " + *problem);
  impl_ = std::make_unique<Impl>(model, solver, refiner, options);
}

ManeuverPlanner::~ManeuverPlanner() = default;
ManeuverPlanner::ManeuverPlanner(ManeuverPlanner&&) noexcept = default;
ManeuverPlanner& ManeuverPlanner::operator=(ManeuverPlanner&&) noexcept = default;

TipRefiner& ManeuverPlanner::refiner() { return impl_->full; }
const TipRefiner& ManeuverPlanner::refiner() const { return impl_->full; }

void ManeuverPlanner::setRedundancy(Redundancy redundancy, double pretension) {
  impl_->full.setRedundancy(redundancy, pretension);  // validates first: a refused set changes nothing
  impl_->single.setRedundancy(redundancy, pretension);
  impl_->bounded.setRedundancy(redundancy, pretension);
  impl_->rest_pull.setRedundancy(redundancy, pretension);
  impl_->o.redundancy = redundancy;
  impl_->o.pretension = pretension;
}

void ManeuverPlanner::setDeadline(const Deadline& deadline) {
  impl_->full.setDeadline(deadline);
  impl_->single.setDeadline(deadline);
  impl_->bounded.setDeadline(deadline);
  impl_->rest_pull.setDeadline(deadline);
}

void ManeuverPlanner::forget() {
  impl_->memory.clear();
  impl_->next_slot = 0;
}

RefineResult ManeuverPlanner::plan(const Eigen::Vector3d& r_d, const Eigen::Vector4d& T0, const Eigen::Vector4d& T_prev,
                                   const kt_cosserat_sim::FrictionState& state) {
  if (!impl_->friction || !options_.enabled) return impl_->full.refine(r_d, T0, T_prev, state);
  return impl_->maneuver(r_d, T0, T_prev, state);
}

}  // namespace kt_inverse
