// Exact inverse kinematics on the Cosserat model: bounded Gauss-Newton / SQP with a secondary objective in the null
// space of the tip Jacobian (reference: docs/exact_ik.md).
//
// Problem. f(T) is the model's tip for tensions T in the box B = [0, T_max]^4 (ForwardSolver, warm-started), r_d the
// goal, e(T) = r_d - f(T). The refiner solves
//   (P1)  min phi(T)  s.t.  f(T) = r_d,  T in B      when the goal is reachable,
//   (P2)  min |e(T)|^2  s.t.  T in B                 otherwise (the nearest reachable tip),
// phi being the redundancy objective (tip_refiner.hpp). The tip depends strongly on the pair differences
// d_1 = T1 - T3, d_2 = T2 - T4 (|df/dd| about 0.05-0.15 m/N) and only weakly on the pair co-contractions
// c_k = min of pair k (about 1e-5 m/N or less, measured on the default limb in water): the reachable set is a shell
// at most about 0.1 mm thick around the surface of the tips without co-contraction, and J = df/dT (3 x 4) has
// singular values of about (0.1, 0.06, 1e-5) m/N. Hence two stages.
//
// Stage A, on the surface of the policy's co-contraction c (0 for min_tension, N for pretension=N, the previous
// command's for min_change): T(d) puts T_a = c_k + max(d_k, 0), T_b = c_k + max(-d_k, 0) on pair k = (a, b), and
//   min |e(T(d))|^2  s.t.  |d_k| <= T_max - c_k
// is solved by Levenberg-Marquardt (More 1978): the step delta minimises |J_d delta - e|^2 + mu |delta|^2 within
// the box (step (2) below in two variables), accepted when |e| decreases (mu / 10), otherwise retried with a fresh
// J_d, then with mu * 10 (at least kRejectedDamping
// relative). J_d = df/dd by forward differences (kStepTension, away from d_k = 0 so that the pair's
// active tendon stays), then Broyden's update after every trial (Broyden 1965): J <- J + (y - J s) s^T / |s|^2,
// s the step, y = f(T') - f(T). Ends when |e| <= tip_tolerance, when the predicted change |J_d delta| is below
// tip_tolerance / 10, when a step lowers |e| by less than kStallDistance (or kStallFraction |e|) with a fresh J_d,
// or when no step lowers |e| with a fresh J_d (stationary).
//
// Stage B, in all four tensions, when stage A's tip misses the goal by more than tip_tolerance but by less than
// kCoContractionReach (farther, the goal is unreachable and stage A's tip is its nearest reachable one to within the
// shell's thickness), and always for min_change (whose optimum moves the co-contraction). Iteration k, from T_k:
//   (1) Linearised (P1): the steps with J D = e_k form the line D(t) = D0 + t n, D0 = J^+ e_k = J^T (J J^T)^-1 e_k,
//       n the unit null vector of J (the 4-D cross product of its rows). The box restricts t to [t_lo, t_hi].
//       phi(T_k + D(t)) is piecewise quadratic in t (pieces split where a pair's smaller tendon changes), so its
//       minimum over [t_lo, t_hi] is found exactly among the ends, the break points and each piece's vertex.
//   (2) When that interval is empty (the linearised goal lies outside the box), the damped, bounded least-squares
//       step of (P2):  min |J D - e_k|^2 + mu |D|^2  s.t.  T_k + D in B,  a 4-variable box QP solved exactly by
//       enumerating its faces (each variable free, at its lower or its upper bound: the minimum lies in the
//       relative interior of one face, where it is that face's unconstrained minimum).
//   (3) Trial T' = T_k + D, one forward solve. Accepted when |e(T')| < |e_k|, or, in phase (1), when
//       |e(T')| <= kSecondarySlack (a step of the secondary objective may leave a small tip error that the next
//       step corrects). A rejected step is first retried with a fresh Jacobian, then halved (phase 2 also raises mu
//       tenfold); an accepted one lowers mu tenfold. Broyden's update after every trial.
//   (4) The first Jacobian takes stage A's J_d for each pair's active tendon and measures the co-contraction
//       directions g_1 = (1,0,1,0), g_2 = (0,1,0,1) with a larger step (kStepCommonMode, so that solver noise of
//       about 1e-9 m does not swamp their small effect), imposed as J <- J + (dF_k - J g_k) g_k^T / |g_k|^2 (g_1, g_2
//       orthogonal): 2 solves. A fresh Jacobian: forward differences per tendon, then the same: 6 solves.
//   Ends (reached) when |e_k| <= tip_tolerance and |D|_inf <= tension_tolerance in phase (1); in phase (2) when
//   |J D| <= tip_tolerance / 10, or a step lowers |e| by less than kStallDistance (or kStallFraction |e|) with a fresh
//   Jacobian, or no step is accepted (stationary: the nearest reachable tip from this start).
// Each stage has max_iterations (stage B runs after stage A's limit too: near d_k = 0, a kink of T(d), stage A is
// slow); stage B stops after kSettlingSteps steps with the tip within tip_tolerance. Its limit gives kNotConverged. An
// answer farther than both tip_tolerance and reach_tolerance is kNearest (unreachable); one within reach_tolerance
// counts as reached, at its distance. Against local minima of |e| (seen: in water, a bend of constant direction curls
// the tip back along its path) an answer farther than kSettledDistance (and than tip_tolerance) is retried from up to
// `restarts` other starts (the previous command, then the best points of a coarse grid of pair differences) and the
// nearest is kept.
//
// Tendon friction (LimbModel::tendon_friction = mu > 0, kt_cosserat_sim/tendon_friction.hpp). The tip then depends
// on the friction state S the command is applied from (each tendon's sliding direction, base tension b_i and tension
// profile): f_S(T). Tendon i slides as pulled where T_i > b_i, released where T_i < b_i (S's direction at T_i = b_i),
// and a released tendon first slides only near the base, the rest sticking (the stick rule): f_S is continuous but
// not smooth where a T_i crosses b_i, its slope on the release side a fraction of that on the pull side. A forward
// difference across b_i mixes the two, and the goals of a walk, close to the current tip, put T_i next to b_i: the
// common case. Hence the refinement works on the pieces of fixed sliding directions sigma: the box with T_i in
// [b_i, T_max] for a pulled tendon and [0, b_i] for a released one (a side whose direction is not S's stays
// kKinkMargin off b_i, where the tendon keeps S's direction; from b_i = 0 a tendon can only be pulled), on which f_S
// is smooth. Every trial solve starts from S itself (its state set before the solve), so no solve depends on the
// trials before it, and the search above runs on one piece at a time with the piece as its box: its differences stay
// inside it (freshJacobian, measureCoContraction and stage A's steps turn back at the piece's bounds), and every
// answer is consistent with its directions. Order: the pieces ranked by their linearised answer at the state,
// |f_S(b) + J_sigma D - r_d| minimised over D on the piece's side of b (the box QP of step (2); J_sigma's columns the
// one-sided differences at b on each tendon's side: up to 9 solves for all pieces), searched in that order without
// restarts until one reaches the goal; a reached answer held at a piece edge next to a base tension is also searched
// across that edge (its secondary objective may be lower there), the better kept. When no piece reaches the goal,
// the restarts, on the piece of the nearest answer first, then on the others, until one reaches it. In a pair whose
// tendons slide opposite ways the co-contraction no longer cancels (kCoContractionReach does not hold), so stage B
// runs wherever stage A stops. The answer is solved once more from S: its tip is reported and the state it leaves
// (with the profile) is RefineResult::friction_state. Some goals are out of reach from a state (a tip that needs a
// distal tension the stuck part does not have): the nearest tip is the answer. Without friction there is one search
// on the plain solver.
#include "kt_inverse/tip_refiner.hpp"

#include "kt_cosserat_sim/shortest_decimal.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace kt_inverse {
namespace {

using Vector4d = Eigen::Vector4d;
using Vector3d = Eigen::Vector3d;
using Jacobian = Eigen::Matrix<double, 3, 4>;

constexpr double kStepTension = 1e-3;     // N, forward-difference step of one tendon
constexpr double kStepCommonMode = 0.1;   // N, forward-difference step of a pair's co-contraction
constexpr double kSecondarySlack = 5e-5;  // m, tip error a step of the secondary objective may leave (phase 1)
// Least improvement of |e| per step that counts as progress: kStallDistance (m) or kStallFraction of |e|. Far from the
// reachable set (|e| of centimetres) Gauss-Newton converges only linearly; stopping at 1e-5 |e| per step leaves the
// distance within about 0.01 mm of its limit at the rates seen there (below 0.9 per step).
constexpr double kStallDistance = 1e-9;
constexpr double kStallFraction = 1e-5;
constexpr int kMaxHalvings = 6;
// m, more than the co-contractions can move the tip anywhere in the box (at most about 0.1 mm, measured): a goal
// farther than this from stage A's surface is unreachable, and stage A's answer is its nearest reachable tip to
// within the shell's thickness.
constexpr double kCoContractionReach = 2e-4;
// Stage B's steps of the secondary objective once the tip is within tip_tolerance: its optimum is then settled to
// within the solver's noise (the co-contraction is determined only to tip_tolerance / 1e-5 m/N), more steps wander.
constexpr int kSettlingSteps = 1;
constexpr int kStartGrid = 9;        // points per pair difference of the restarts' grid (spacing T_max / 4)
constexpr double kLocalShift = 0.5;  // N, the restarts' shift of a pair difference around the first answer
// With friction: the margin (N) by which a piece whose direction differs from the state's stays off the base tension:
// at T_i = b_i the tendon keeps the state's direction. 1e-7 N moves the tip by at most about 5e-8 m, within
// tip_tolerance.
constexpr double kKinkMargin = 1e-7;
constexpr double kInitialDamping = 1e-6;   // mu relative to the mean eigenvalue of J^T J: nearly Gauss-Newton
constexpr double kRejectedDamping = 1e-2;  // the least relative mu after a rejected step: a shorter, gradient-like step

// Pairs of antagonistic tendons: (T1, T3) and (T2, T4).
constexpr std::array<std::array<int, 2>, 2> kPairs = {{{0, 2}, {1, 3}}};

bool finite(const Eigen::Ref<const Eigen::VectorXd>& v) { return v.allFinite(); }

std::string describe(const Eigen::Ref<const Eigen::VectorXd>& v) {
  std::ostringstream out;
  for (Eigen::Index i = 0; i < v.size(); ++i) out << (i ? " " : "") << v(i);
  return out.str();
}

// The secondary objective phi(T) of tip_refiner.hpp.
double secondary(const RefinerOptions& o, const Vector4d& T, const Vector4d& T_prev) {
  switch (o.redundancy) {
    case Redundancy::kMinTension: return T.sum();
    case Redundancy::kMinChange: return 0.5 * (T - T_prev).squaredNorm();
    case Redundancy::kPretension: {
      double phi = 0.0;
      for (const auto& pair : kPairs) {
        const double c = std::min(T(pair[0]), T(pair[1])) - o.pretension;
        phi += 0.5 * c * c;
      }
      return phi;
    }
  }
  return 0.0;
}

// Step (1): the minimiser of phi(T + D0 + t n) over the t that keep T + D0 + t n in [lower, upper], or nothing when no
// t does. phi is quadratic between the break points where a pair's smaller tendon changes, so the minimum is among the
// interval's ends, the break points and the vertex of the parabola through each piece's ends and midpoint.
std::optional<Vector4d> nullSpaceStep(const RefinerOptions& o, const Vector4d& T, const Vector4d& T_prev,
                                      const Vector4d& D0, const Vector4d& n, const Vector4d& lower,
                                      const Vector4d& upper) {
  double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i) {
    const double a = T(i) + D0(i);  // T_i + D0_i + t n_i in [0, max]
    if (std::abs(n(i)) < 1e-15) {
      if (a < lower(i) || a > upper(i)) return std::nullopt;
      continue;
    }
    double t0 = (lower(i) - a) / n(i), t1 = (upper(i) - a) / n(i);
    if (t0 > t1) std::swap(t0, t1);
    lo = std::max(lo, t0);
    hi = std::min(hi, t1);
  }
  if (!(lo <= hi)) return std::nullopt;
  std::vector<double> points = {lo, hi};
  for (const auto& pair : kPairs) {
    const double slope = n(pair[0]) - n(pair[1]);
    if (std::abs(slope) < 1e-15) continue;
    const double t = -((T(pair[0]) + D0(pair[0])) - (T(pair[1]) + D0(pair[1]))) / slope;
    if (t > lo && t < hi) points.push_back(t);
  }
  std::sort(points.begin(), points.end());
  const auto phi = [&](double t) -> double { return secondary(o, T + D0 + t * n, T_prev); };
  double best_t = points.front(), best = phi(best_t);
  const auto consider = [&](double t) {
    const double value = phi(t);
    if (value < best) {
      best = value;
      best_t = t;
    }
  };
  for (std::size_t k = 0; k + 1 < points.size(); ++k) {
    const double a = points[k], b = points[k + 1], m = 0.5 * (a + b);
    consider(b);
    // Vertex of the parabola through (a, phi_a), (m, phi_m), (b, phi_b).
    const double fa = phi(a), fm = phi(m), fb = phi(b), h = 0.5 * (b - a);
    const double curvature = fa - 2.0 * fm + fb;
    if (curvature > 0.0) {
      const double t = m + h * (fa - fb) / (2.0 * curvature);
      if (t > a && t < b) consider(t);
    }
  }
  return D0 + best_t * n;
}

// Step (2): min |J D - e|^2 + mu |D|^2 over D in [lo, hi] (componentwise), exactly, by enumerating the 3^N faces
// (each variable free, at lo or at hi). The face's minimiser solves H_ff D_f = g_f - H_fx D_x, written as an N x N
// system with unit rows for the fixed D_x.
template <int N>
Eigen::Matrix<double, N, 1> boxLeastSquares(const Eigen::Matrix<double, 3, N>& J, const Vector3d& e, double mu,
                                            const Eigen::Matrix<double, N, 1>& lo,
                                            const Eigen::Matrix<double, N, 1>& hi) {
  using Vector = Eigen::Matrix<double, N, 1>;
  using Matrix = Eigen::Matrix<double, N, N>;
  const Matrix H = J.transpose() * J + mu * Matrix::Identity();
  const Vector g = J.transpose() * e;
  const auto objective = [&](const Vector& D) { return 0.5 * D.dot(H * D) - g.dot(D); };
  Vector best = Vector::Zero().cwiseMax(lo).cwiseMin(hi);
  double best_value = objective(best);
  int faces = 1;
  for (int i = 0; i < N; ++i) faces *= 3;
  for (int code = 0; code < faces; ++code) {
    std::array<int, N> state;  // 0 free, 1 at lo, 2 at hi
    Vector D;
    for (int i = 0, c = code; i < N; ++i, c /= 3) {
      state[static_cast<std::size_t>(i)] = c % 3;
      D(i) = c % 3 == 1 ? lo(i) : c % 3 == 2 ? hi(i) : 0.0;
    }
    Matrix A = H;
    Vector rhs = g - H * D;
    for (int i = 0; i < N; ++i) {
      if (state[static_cast<std::size_t>(i)] == 0) continue;
      A.row(i).setZero();
      A.col(i).setZero();
      A(i, i) = 1.0;
      rhs(i) = D(i);
    }
    const Vector x = A.ldlt().solve(rhs);
    if (((x - lo).minCoeff() < 0.0) || ((hi - x).minCoeff() < 0.0)) continue;
    const double value = objective(x);
    if (value < best_value) {
      best_value = value;
      best = x;
    }
  }
  return best;
}

}  // namespace

std::optional<std::string> validateReachTolerance(double reach_tolerance) {
  if (std::isfinite(reach_tolerance) && reach_tolerance >= 0.0 && reach_tolerance <= kMaxReachTolerance)
    return std::nullopt;
  return "reach_tolerance must be a length within [0, " + kt_cosserat_sim::shortestDecimal(kMaxReachTolerance) +
         "] m (got " + kt_cosserat_sim::shortestDecimal(reach_tolerance) + ")";
}

std::optional<std::string> validate(const RefinerOptions& o, double max_tension) {
  if (!(std::isfinite(max_tension) && max_tension > 0.0))
    return "the tension limit must be a positive number of newtons (got " + std::to_string(max_tension) + ")";
  if (!(std::isfinite(o.pretension) && o.pretension >= 0.0 && o.pretension <= max_tension))
    return "pretension must be within [0, " + std::to_string(max_tension) + "] N (got " + std::to_string(o.pretension) +
           ")";
  if (!(std::isfinite(o.tip_tolerance) && o.tip_tolerance > 0.0))
    return "tip_tolerance must be a positive length in metres (got " + std::to_string(o.tip_tolerance) + ")";
  if (auto problem = validateReachTolerance(o.reach_tolerance)) return problem;
  if (!(std::isfinite(o.tension_tolerance) && o.tension_tolerance > 0.0))
    return "tension_tolerance must be a positive number of newtons (got " + std::to_string(o.tension_tolerance) + ")";
  if (o.max_iterations < 1) return "max_iterations must be at least 1 (got " + std::to_string(o.max_iterations) + ")";
  if (o.restarts < 0) return "restarts must not be negative (got " + std::to_string(o.restarts) + ")";
  if (o.max_pieces < 1 || o.max_pieces > 16)
    return "max_pieces must be within [1, 16] (got " + std::to_string(o.max_pieces) + ")";
  return std::nullopt;
}

std::optional<std::string> parseRedundancy(const std::string& text, RefinerOptions& options) {
  if (text == "min_tension") {
    options.redundancy = Redundancy::kMinTension;
    return std::nullopt;
  }
  if (text == "min_change") {
    options.redundancy = Redundancy::kMinChange;
    return std::nullopt;
  }
  const std::string prefix = "pretension";
  if (text.compare(0, prefix.size(), prefix) == 0) {
    double level = 0.0;
    if (text.size() > prefix.size()) {
      const std::string value = text.substr(prefix.size() + 1);
      char* end = nullptr;
      level = text[prefix.size()] == '=' && !value.empty() ? std::strtod(value.c_str(), &end) : NAN;
      if (end == nullptr || *end != '\0' || !std::isfinite(level))
        return "redundancy '" + text + "': pretension=N needs a number of newtons N";
    }
    options.redundancy = Redundancy::kPretension;
    options.pretension = level;
    return std::nullopt;
  }
  return "redundancy '" + text + "' is not one of min_tension, min_change, pretension[=N]";
}

std::string redundancyName(const RefinerOptions& options) {
  switch (options.redundancy) {
    case Redundancy::kMinTension: return "min_tension";
    case Redundancy::kMinChange: return "min_change";
    case Redundancy::kPretension: {
      std::ostringstream out;
      out << "pretension=" << options.pretension;
      return out.str();
    }
  }
  return "";
}

const char* toString(RefineStatus status) {
  switch (status) {
    case RefineStatus::kReached: return "reached";
    case RefineStatus::kNearest: return "unreachable (nearest reachable tip)";
    case RefineStatus::kNotConverged: return "not converged";
    case RefineStatus::kSolverFailed: return "forward solver failed";
  }
  return "unknown";
}

// The forward model and the work counter of one refiner.
struct TipRefiner::Solver {
  std::unique_ptr<kt_cosserat_sim::ForwardSolver> forward;
  int solves = 0;
  std::string last_problem;
  Deadline deadline;

  std::optional<Vector3d> tip(const Vector4d& T) {
    if (deadline && std::chrono::steady_clock::now() >= *deadline)
      throw DeadlinePassed("the refiner's deadline passed");
    ++solves;
    const kt_cosserat_sim::RodSolution rod = forward->solve(T);
    if (!rod.converged || rod.p.empty()) {
      last_problem = rod.message.empty() ? std::string(kt_cosserat_sim::toString(rod.status)) : rod.message;
      return std::nullopt;
    }
    return rod.tipPosition();
  }
  // The tip of T applied from the friction state `state`.
  std::optional<Vector3d> tipFrom(const Vector4d& T, const kt_cosserat_sim::FrictionState& state) {
    forward->setFrictionState(state);
    return tip(T);
  }
};

namespace {

using Vector2d = Eigen::Vector2d;
// The model's tip for tensions in the box; nothing when the forward solver fails.
using TipFunction = std::function<std::optional<Vector3d>(const Vector4d&)>;
using SurfaceJacobian = Eigen::Matrix<double, 3, 2>;
// Where the answer's tensions may lie: [0, T_max]^4, or, with friction, one sliding-direction piece of it; and how
// far from stage A's surface the co-contractions can move the tip (stage B is tried within that distance).
struct Box {
  Vector4d lower, upper;
  double co_contraction_reach = kCoContractionReach;
};

// One start of the iteration of the file comment: stage A on the surface of the policy's co-contraction, then, when
// the goal is not reached there (or for kMinChange), stage B in all four tensions.
class Iteration {
 public:
  Iteration(const RefinerOptions& o, double max_tension, const Box& box, const Vector3d& r_d, const Vector4d& T_prev,
            TipFunction tip)
      : o_(o),
        max_(max_tension),
        lo_(box.lower),
        hi_(box.upper),
        co_contraction_reach_(box.co_contraction_reach),
        r_d_(r_d),
        T_prev_(T_prev),
        tip_(std::move(tip)) {}

  RefineResult run(const Vector4d& start) {
    RefineResult result;
    const Vector4d T0 = start.cwiseMax(lo_).cwiseMin(hi_);
    // Stage A's co-contraction c_k of each pair: 0, N, or the previous command's.
    for (int k = 0; k < 2; ++k) {
      const auto& pair = kPairs[static_cast<std::size_t>(k)];
      c_(k) = o_.redundancy == Redundancy::kMinTension   ? 0.0
              : o_.redundancy == Redundancy::kPretension ? o_.pretension
                                                         : std::min(T_prev_(pair[0]), T_prev_(pair[1]));
      // The range of d_k on the surface: T_a = c_k + d_k <= upper_a, T_b = c_k - d_k <= upper_b (always holding 0: an
      // upper bound below c_k, with friction, clamps the surface's tensions instead).
      d_lo_(k) = std::min(-(hi_(pair[1]) - c_(k)), 0.0);
      d_hi_(k) = std::max(hi_(pair[0]) - c_(k), 0.0);
      d_(k) = std::clamp(T0(pair[0]) - T0(pair[1]), d_lo_(k), d_hi_(k));
    }
    T_ = surfaceTensions(d_);
    result.tensions = T_;
    const std::optional<Vector3d> f0 = tip_(T_);
    if (!f0) {
      result.tip.setConstant(std::numeric_limits<double>::quiet_NaN());
      result.distance = std::numeric_limits<double>::quiet_NaN();
      result.status = RefineStatus::kSolverFailed;
      return result;
    }
    f_ = *f0;
    // Stage B also after stage A's iteration limit: near d_k = 0 (a pair's active tendon changes, a kink of T(d))
    // stage A converges slowly, stage B's tensions have no kink.
    bool converged = surfaceStage(result);
    const double distance = (r_d_ - f_).norm();
    if (distance <= co_contraction_reach_ && (o_.redundancy == Redundancy::kMinChange || distance > o_.tip_tolerance))
      converged = fullStage(result);
    return finish(result, converged ? RefineStatus::kReached : RefineStatus::kNotConverged,
                  converged ? "" : "iteration limit reached");
  }

 private:
  // T(d) of stage A: pair k = (a, b) carries T_a = c_k + max(d_k, 0), T_b = c_k + max(-d_k, 0).
  Vector4d surfaceTensions(const Vector2d& d) const {
    Vector4d T;
    for (int k = 0; k < 2; ++k) {
      const auto& pair = kPairs[static_cast<std::size_t>(k)];
      T(pair[0]) = c_(k) + std::max(d(k), 0.0);
      T(pair[1]) = c_(k) + std::max(-d(k), 0.0);
    }
    return T.cwiseMax(lo_).cwiseMin(hi_);
  }

  // Stage A: min |e(T(d))|^2 over d in [d_lo, d_hi] (|d_k| <= max - c_k without friction), Levenberg-Marquardt (step
  // (2) in two variables). Its Jacobian df/dd by forward differences, away from d_k = 0 (the active tendon kept), then
  // Broyden updates. Ends when |e| <= tip_tolerance, when the predicted tip change |J delta| is below tip_tolerance /
  // 10, or when no step lowers |e| even with a fresh Jacobian. Returns whether it ended so (not at the iteration
  // limit).
  bool surfaceStage(RefineResult& result) {
    if (!surfaceJacobian()) return false;
    double mu = kInitialDamping * (Jd_.transpose() * Jd_).trace() / 2.0;
    for (int k = 0; k < o_.max_iterations; ++k, ++result.iterations) {
      const Vector3d e = r_d_ - f_;
      const double distance = e.norm();
      if (distance <= o_.tip_tolerance) return true;
      bool accepted = false;
      for (int attempt = 0; attempt <= kMaxHalvings && !accepted; ++attempt) {
        const Vector2d delta = boxLeastSquares<2>(Jd_, e, mu, Vector2d(d_lo_ - d_), Vector2d(d_hi_ - d_));
        if ((Jd_ * delta).norm() <= 0.1 * o_.tip_tolerance) {
          if (surface_fresh_) return true;  // stationary
          if (!surfaceJacobian()) return false;
          continue;
        }
        const Vector2d d_trial = d_ + delta;
        const Vector4d T_trial = surfaceTensions(d_trial);
        const std::optional<Vector3d> f_trial = tip_(T_trial);
        if (f_trial) {
          const bool was_fresh = surface_fresh_;
          Jd_ += ((*f_trial - f_) - Jd_ * delta) * delta.transpose() / delta.squaredNorm();
          surface_fresh_ = false;
          const double trial_distance = (r_d_ - *f_trial).norm();
          if (trial_distance < distance) {
            accepted = true;
            d_ = d_trial;
            T_ = T_trial;
            f_ = *f_trial;
            mu = std::max(mu / 10.0, 1e-300);
            if (distance - trial_distance < std::max(kStallDistance, kStallFraction * distance)) {
              if (was_fresh) return true;  // stalled with a measured Jacobian: stationary
              if (!surfaceJacobian()) return false;
            }
            break;
          }
        }
        mu = std::max(10.0 * mu, kRejectedDamping * (Jd_.transpose() * Jd_).trace() / 2.0);
        if (!surface_fresh_ && !surfaceJacobian()) return false;
      }
      if (!accepted) return true;  // no descent from here even with a fresh Jacobian: stationary
    }
    return false;
  }

  // df/dd_k by a forward difference that keeps pair k's active tendon (2 solves).
  bool surfaceJacobian() {
    for (int k = 0; k < 2; ++k) {
      double h = d_(k) >= 0.0 ? kStepTension : -kStepTension;
      if (d_(k) + h > d_hi_(k) || d_(k) + h < d_lo_(k)) h = -h;
      Vector2d d = d_;
      d(k) += h;
      // With friction a piece's bound can hold the active tendon (released at its base tension): the other way,
      // or the column would be zero and stage A could not move d_k.
      if (surfaceTensions(d) == T_) {
        h = -h;
        d(k) = d_(k) + h;
      }
      const std::optional<Vector3d> f = tip_(surfaceTensions(d));
      if (!f) return false;
      Jd_.col(k) = (*f - f_) / h;
    }
    surface_fresh_ = true;
    return true;
  }

  // Stage B, steps (1)-(4) of the file comment from stage A's result. Its first Jacobian reuses stage A's df/dd
  // for the active tendon of each pair and measures the co-contractions (2 solves).
  bool fullStage(RefineResult& result) {
    for (int k = 0; k < 2; ++k) {
      const auto& pair = kPairs[static_cast<std::size_t>(k)];
      const int active = d_(k) >= 0.0 ? pair[0] : pair[1], other = d_(k) >= 0.0 ? pair[1] : pair[0];
      J_.col(active) = (d_(k) >= 0.0 ? 1.0 : -1.0) * Jd_.col(k);
      J_.col(other).setZero();
    }
    if (!measureCoContraction()) return false;
    double mu = -1.0;  // set on the first phase-(2) step
    int settling = 0;  // steps of the secondary objective with the tip already within tip_tolerance
    for (int k = 0; k < o_.max_iterations; ++k, ++result.iterations) {
      const Vector3d e = r_d_ - f_;
      const double distance = e.norm();
      if (distance <= o_.tip_tolerance && ++settling > kSettlingSteps) return true;
      std::optional<Vector4d> D = linearisedGoalStep(e);
      const bool phase1 = D.has_value();
      const auto leastSquaresStep = [&] {
        if (mu < 0.0) mu = kInitialDamping * (J_.transpose() * J_).trace() / 4.0;
        return boxLeastSquares<4>(J_, e, mu, Vector4d(lo_ - T_), Vector4d(hi_ - T_));
      };
      if (!phase1) D = leastSquaresStep();
      if (phase1 ? distance <= o_.tip_tolerance && D->lpNorm<Eigen::Infinity>() <= o_.tension_tolerance
                 : (J_ * *D).norm() <= 0.1 * o_.tip_tolerance)
        return true;
      // Trial steps: a fresh Jacobian first, then halving.
      bool accepted = false;
      for (int attempt = 0; attempt <= kMaxHalvings + 1 && !accepted; ++attempt) {
        const Vector4d T_trial = (T_ + *D).cwiseMax(lo_).cwiseMin(hi_);
        const std::optional<Vector3d> f_trial = tip_(T_trial);
        if (f_trial) {
          const double trial_distance = (r_d_ - *f_trial).norm();
          const Vector4d s = T_trial - T_;
          if (s.squaredNorm() > 0.0) J_ += ((*f_trial - f_) - J_ * s) * s.transpose() / s.squaredNorm();
          const bool fresh = jacobian_fresh_;
          jacobian_fresh_ = false;
          if (trial_distance < distance || (phase1 && trial_distance <= kSecondarySlack)) {
            accepted = true;
            T_ = T_trial;
            f_ = *f_trial;
            if (!phase1) {
              mu = std::max(mu / 10.0, 1e-300);
              if (distance - trial_distance < std::max(kStallDistance, kStallFraction * distance) && fresh) return true;
            }
            break;
          }
        }
        if (!phase1) mu = std::max(10.0 * mu, kRejectedDamping * (J_.transpose() * J_).trace() / 4.0);
        if (attempt == 0) {
          if (!freshJacobian()) return false;
          const std::optional<Vector4d> D1 = linearisedGoalStep(e);
          D = phase1 && D1 ? *D1 : leastSquaresStep();
        } else {
          *D *= 0.5;
        }
      }
      if (!accepted) return true;  // no descent even with a fresh Jacobian and short steps: stationary
    }
    return false;
  }

  RefineResult& finish(RefineResult& result, RefineStatus status, const std::string& message) {
    result.tensions = T_;
    result.tip = f_;
    result.distance = (r_d_ - f_).norm();
    result.reachable = withinReach(o_, result.distance);
    result.status = status == RefineStatus::kReached && !result.reachable ? RefineStatus::kNearest : status;
    result.message = message;
    return result;
  }

  // Step (1) of the file comment, or nothing when the linearised goal is outside the box (or J is rank-deficient).
  std::optional<Vector4d> linearisedGoalStep(const Vector3d& e) const {
    // n: the 4-D cross product of J's rows, n_i = (-1)^i det(J without column i), normalised; D0 = J^T (J J^T)^-1 e.
    Vector4d n;
    for (int i = 0; i < 4; ++i) {
      Eigen::Matrix3d minor;
      for (int c = 0, k = 0; c < 4; ++c)
        if (c != i) minor.col(k++) = J_.col(c);
      n(i) = (i % 2 ? -1.0 : 1.0) * minor.determinant();
    }
    const Eigen::Matrix3d JJt = J_ * J_.transpose();
    // |n|^2 = det(J J^T) (Cauchy-Binet): the product of the squared singular values; rank-deficient below 1e-18 s1^6.
    if (!(n.squaredNorm() > 1e-18 * std::pow(JJt.trace(), 3))) return std::nullopt;
    n.normalize();
    const Vector4d D0 = J_.transpose() * JJt.inverse() * e;
    return nullSpaceStep(o_, T_, T_prev_, D0, n, lo_, hi_);
  }

  // Step (4) of the file comment: 6 solves from (T_, f_).
  bool freshJacobian() {
    if (jacobian_fresh_) return true;
    for (int i = 0; i < 4; ++i) {
      // Inside the box: with friction a piece's bound is a base tension, across which the tip has a kink.
      const double h = T_(i) + kStepTension <= hi_(i) ? kStepTension : -kStepTension;
      Vector4d T = T_;
      T(i) += h;
      const std::optional<Vector3d> f = tip_(T);
      if (!f) return false;
      J_.col(i) = (*f - f_) / h;
    }
    if (!measureCoContraction()) return false;
    jacobian_fresh_ = true;
    return true;
  }

  // The co-contraction directions g_1 = (1,0,1,0), g_2 = (0,1,0,1) measured and imposed on J (2 solves).
  bool measureCoContraction() {
    for (const auto& pair : kPairs) {
      Vector4d g = Vector4d::Zero();
      g(pair[0]) = g(pair[1]) = 1.0;
      const double h = T_(pair[0]) + kStepCommonMode <= hi_(pair[0]) && T_(pair[1]) + kStepCommonMode <= hi_(pair[1])
                           ? kStepCommonMode
                           : -kStepCommonMode;
      // A limb pinned at both bounds of this pair (or, with friction, a piece too narrow for the step).
      if (T_(pair[0]) + h < lo_(pair[0]) || T_(pair[1]) + h < lo_(pair[1])) continue;
      const std::optional<Vector3d> f = tip_(T_ + h * g);
      if (!f) return false;
      const Vector3d measured = (*f - f_) / h;
      J_ += (measured - J_ * g) * g.transpose() / g.squaredNorm();
    }
    return true;
  }

  const RefinerOptions& o_;
  double max_;        // the box of the forward model, where the finite differences may step
  Vector4d lo_, hi_;  // the box of the answer (Box)
  double co_contraction_reach_;
  Vector3d r_d_;
  Vector4d T_prev_;
  TipFunction tip_;
  Vector2d c_ = Vector2d::Zero(), d_ = Vector2d::Zero(), d_lo_ = Vector2d::Zero(), d_hi_ = Vector2d::Zero();
  Vector4d T_ = Vector4d::Zero();
  Vector3d f_ = Vector3d::Zero();
  SurfaceJacobian Jd_ = SurfaceJacobian::Zero();
  Jacobian J_ = Jacobian::Zero();
  bool jacobian_fresh_ = false, surface_fresh_ = false;  // J_, Jd_ measured at T_ (not Broyden-updated since)
};

// The nearest-tip search of the file comment on one tip function: the iteration from T0, then, for an unreachable
// answer, the restarts. The result's solves are left to the caller (it owns the solver's counter).
RefineResult search(const RefinerOptions& options, double max_tension, const Box& box, const Vector3d& r_d,
                    const Vector4d& T0, const Vector4d& T_prev, const TipFunction& tip) {
  RefineResult best = Iteration(options, max_tension, box, r_d, T_prev, tip).run(T0);
  // An answer within the reach tolerance but farther than kSettledDistance is retried too: the goal counts as
  // reached, and its nearest tip is the one reported.
  const double retry_beyond = std::min(std::max(options.tip_tolerance, kSettledDistance),
                                       std::max(options.tip_tolerance, options.reach_tolerance));
  const auto settled = [&] { return best.reachable && best.distance <= retry_beyond; };
  if (best.status == RefineStatus::kSolverFailed || settled() || options.restarts == 0) return best;
  // Other starts against local minima of |e| (the map d -> tip folds: in water a bend of constant direction
  // curls the tip back along its path), until one reaches the goal or `restarts` are used: the previous command;
  // the first answer with each pair difference shifted by kLocalShift (near a fold the goal can lie just beyond
  // the edge of the sheet found first and on another sheet close by: seen 0.79 mm from the first answer, 0.4 N
  // away); then the best points, from separate neighbourhoods, of a coarse grid of pair differences without
  // co-contraction (kStartGrid^2 solves in serpentine order, each warm-starting the next).
  const auto fromDifferences = [](double d1, double d2) {
    return Vector4d(std::max(d1, 0.0), std::max(d2, 0.0), std::max(-d1, 0.0), std::max(-d2, 0.0));
  };
  int iterations = best.iterations, used = 0;
  std::vector<Vector4d> tried;
  const auto tryStart = [&](const Vector4d& start) {
    if (settled() || used >= options.restarts) return;
    ++used;
    tried.push_back(start);
    RefineResult candidate = Iteration(options, max_tension, box, r_d, T_prev, tip).run(start);
    iterations += candidate.iterations;
    if (candidate.status != RefineStatus::kSolverFailed && candidate.distance < best.distance) best = candidate;
  };
  if ((T_prev - T0).lpNorm<Eigen::Infinity>() > 1e-3) tryStart(T_prev);
  const double d1 = best.tensions(0) - best.tensions(2), d2 = best.tensions(1) - best.tensions(3);
  for (const Vector2d& shift : {Vector2d(-1, 0), Vector2d(1, 0), Vector2d(0, -1), Vector2d(0, 1)})
    tryStart(fromDifferences(d1 + kLocalShift * shift(0), d2 + kLocalShift * shift(1)));
  if (!settled() && used < options.restarts) {
    struct GridPoint {
      double distance;
      Vector4d T;
    };
    std::vector<GridPoint> grid;
    for (int i = 0; i < kStartGrid; ++i)
      for (int step = 0; step < kStartGrid; ++step) {
        const int j = i % 2 ? kStartGrid - 1 - step : step;
        const Vector4d T = fromDifferences(max_tension * (2.0 * i / (kStartGrid - 1) - 1.0),
                                           max_tension * (2.0 * j / (kStartGrid - 1) - 1.0));
        if (const std::optional<Vector3d> f = tip(T)) grid.push_back({(*f - r_d).norm(), T});
      }
    std::sort(grid.begin(), grid.end(), [](const GridPoint& a, const GridPoint& b) { return a.distance < b.distance; });
    const double spacing = 2.0 * max_tension / (kStartGrid - 1);
    for (const GridPoint& g : grid) {
      bool separate = true;
      for (const Vector4d& s : tried) separate = separate && (g.T - s).lpNorm<Eigen::Infinity>() > 1.5 * spacing;
      if (separate) tryStart(g.T);
    }
  }
  best.iterations = iterations;
  return best;
}

// The piece of the box where tendon i slides as sliding[i] when applied from `state` (file comment, "Tendon
// friction"): pulled T_i >= b_i, released T_i <= b_i, the side of a direction other than the state's open (T_i = b_i
// keeps the state's direction), kKinkMargin off b_i. sliding is made valid first: a tendon at zero tension is pulled
// (from zero a tension can only rise; at zero the direction does not matter), one at T_max released.
Box frictionPiece(const kt_cosserat_sim::FrictionState& state, kt_cosserat_sim::SlidingDirections& sliding,
                  double max_tension) {
  using kt_cosserat_sim::TendonSliding;
  Box box{Vector4d::Zero(), Vector4d::Constant(max_tension)};
  for (int i = 0; i < 4; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double b = state.base_tensions(i);
    if (b == 0.0) sliding[k] = TendonSliding::kPulled;
    if (b == max_tension) sliding[k] = TendonSliding::kReleased;
    if (b == 0.0) continue;  // [0, T_max]
    const double margin = sliding[k] == state.sliding[k] ? 0.0 : kKinkMargin;
    if (sliding[k] == TendonSliding::kPulled)
      box.lower(i) = std::min(b + margin, max_tension);
    else
      box.upper(i) = std::max(b - margin, 0.0);
  }
  // A pair whose tendons slide opposite ways: its co-contraction no longer cancels (the released tendon's tension
  // grows along it, the pulled one's decays), and can move the tip by centimetres (measured with the full-sliding law
  // of before the stick rule: 5 cm for 4 N at mu = 0.2), so stage B may be needed anywhere.
  for (const auto& pair : kPairs)
    if (sliding[static_cast<std::size_t>(pair[0])] != sliding[static_cast<std::size_t>(pair[1])] &&
        box.upper(pair[0]) > 0.0 && box.upper(pair[1]) > 0.0)
      box.co_contraction_reach = std::numeric_limits<double>::infinity();
  return box;
}

// A piece's answer within tip_tolerance of the goal (a stage can also end stationary a little farther, within
// reach_tolerance, which counts as reached; with friction the next piece may do better).
bool hit(const RefinerOptions& o, const RefineResult& r) {
  return r.status == RefineStatus::kReached && r.distance <= o.tip_tolerance;
}

// The answer of a pass is better than the best so far: a hit before not, then the lower secondary objective among
// hits, the smaller distance among the others.
bool better(const RefinerOptions& o, const RefineResult& a, const RefineResult& b, const Vector4d& T_prev) {
  const bool a_reached = hit(o, a), b_reached = hit(o, b);
  if (a_reached != b_reached) return a_reached;
  if (a_reached) return secondary(o, a.tensions, T_prev) < secondary(o, b.tensions, T_prev);
  return a.distance < b.distance;
}

// Every piece of sliding directions from `state`: the tendons with tension may slide either way, from zero tension a
// tendon can only be pulled.
std::vector<kt_cosserat_sim::SlidingDirections> slidingPieces(const kt_cosserat_sim::FrictionState& state) {
  using kt_cosserat_sim::TendonSliding;
  std::vector<kt_cosserat_sim::SlidingDirections> pieces;
  for (int mask = 0; mask < 16; ++mask) {
    kt_cosserat_sim::SlidingDirections sliding = state.sliding;
    bool valid = true;
    for (int i = 0; i < 4; ++i) {
      if (!(mask & (1 << i))) continue;
      valid = valid && state.base_tensions(i) > 0.0;
      auto& direction = sliding[static_cast<std::size_t>(i)];
      direction = direction == TendonSliding::kPulled ? TendonSliding::kReleased : TendonSliding::kPulled;
    }
    if (valid) pieces.push_back(sliding);
  }
  return pieces;
}

struct RankedPiece {
  double predicted;  // m, |f(b) + J_sigma D - r_d|
  kt_cosserat_sim::SlidingDirections sliding;
  Box box;
  Vector4d start;  // b + D
};

// The pieces ranked by the linearised answer of each at the state, f(b) + J_sigma D = r_d with D on the piece's side
// of b (the box QP of step (2)); J_sigma's column i is tendon i's one-sided difference on its side of b_i (pulling
// on, or releasing, which first only slides the tendon near the base): 1 + up to 8 solves for all pieces. Nothing
// when the state's own tip f(b) does not solve.
std::optional<std::vector<RankedPiece>> rankPieces(const kt_cosserat_sim::FrictionState& state, const Vector3d& r_d,
                                                   const TipFunction& tip, double max_tension) {
  using kt_cosserat_sim::TendonSliding;
  const Vector4d& b = state.base_tensions;
  const std::optional<Vector3d> f_b = tip(b);
  if (!f_b) return std::nullopt;
  Jacobian J_pull = Jacobian::Zero(), J_release = Jacobian::Zero();
  for (int i = 0; i < 4; ++i) {
    for (const double h : {kStepTension, -kStepTension}) {
      if (b(i) + h < 0.0 || b(i) + h > max_tension) continue;
      Vector4d T = b;
      T(i) += h;
      const std::optional<Vector3d> f = tip(T);
      if (f) (h > 0.0 ? J_pull : J_release).col(i) = (*f - *f_b) / h;
    }
  }
  std::vector<RankedPiece> ranked;
  for (kt_cosserat_sim::SlidingDirections sliding : slidingPieces(state)) {
    const Box box = frictionPiece(state, sliding, max_tension);
    Jacobian J;
    for (int i = 0; i < 4; ++i)
      J.col(i) = sliding[static_cast<std::size_t>(i)] == TendonSliding::kPulled ? J_pull.col(i) : J_release.col(i);
    const double mu = kInitialDamping * (J.transpose() * J).trace() / 4.0;
    const Vector3d e = r_d - *f_b;
    const Vector4d D = boxLeastSquares<4>(J, e, mu, Vector4d(box.lower - b), Vector4d(box.upper - b));
    ranked.push_back({(J * D - e).norm(), sliding, box, b + D});
  }
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const RankedPiece& x, const RankedPiece& y) { return x.predicted < y.predicted; });
  return ranked;
}

}  // namespace

TipRefiner::TipRefiner(const kt_cosserat_sim::LimbModel& model, const kt_cosserat_sim::SolverOptions& solver,
                       const RefinerOptions& options)
    : options_(options),
      max_tension_(model.max_tension),
      friction_(model.tendon_friction > 0.0),
      solver_(std::make_unique<Solver>()) {
  if (auto problem = kt_cosserat_sim::validate(model)) throw std::invalid_argument("limb model: " + *problem);
  if (auto problem = kt_cosserat_sim::validate(solver)) throw std::invalid_argument("solver options: " + *problem);
  if (auto problem = validate(options, model.max_tension)) throw std::invalid_argument("refiner: " + *problem);
  solver_->forward = kt_cosserat_sim::makeForwardSolver(model, solver);
}

void TipRefiner::setRedundancy(Redundancy redundancy, double pretension) {
  RefinerOptions next = options_;
  next.redundancy = redundancy;
  next.pretension = pretension;
  if (auto problem = validate(next, max_tension_)) throw std::invalid_argument("refiner: " + *problem);
  options_ = next;
}

TipRefiner::~TipRefiner() = default;

void setTip(RefineResult& r, const Eigen::Vector3d& r_d, const Eigen::Vector3d& tip, const RefinerOptions& options) {
  r.tip = tip;
  r.distance = (r_d - tip).norm();
  r.reachable = withinReach(options, r.distance);
  if (r.status == RefineStatus::kReached || r.status == RefineStatus::kNearest)
    r.status = r.reachable ? RefineStatus::kReached : RefineStatus::kNearest;
}

void TipRefiner::setDeadline(const Deadline& deadline) { solver_->deadline = deadline; }
void TipRefiner::setSolverTolerance(double tolerance) { solver_->forward->setTolerance(tolerance); }
TipRefiner::TipRefiner(TipRefiner&&) noexcept = default;
TipRefiner& TipRefiner::operator=(TipRefiner&&) noexcept = default;

// The friction state's base tensions in the box, its profile one the solver can take (ForwardSolver::
// setFrictionState checks it; the solver keeps it, which changes nothing: every solve sets its own state).
void TipRefiner::checkState(const kt_cosserat_sim::FrictionState& state, const char* caller) {
  if (auto problem = kt_cosserat_sim::validateTensions(state.base_tensions, max_tension_))
    throw std::invalid_argument(std::string(caller) + ": the friction state's base tensions: " + *problem);
  try {
    solver_->forward->setFrictionState(state);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string(caller) + ": the friction state: " + e.what());
  }
}

std::optional<Eigen::Vector3d> TipRefiner::tip(const Eigen::Vector4d& tensions,
                                               const kt_cosserat_sim::FrictionState& state,
                                               kt_cosserat_sim::FrictionState* after) {
  if (auto problem = kt_cosserat_sim::validateTensions(tensions, max_tension_)) throw std::invalid_argument(*problem);
  checkState(state, "tip");
  const std::optional<Vector3d> f = solver_->tipFrom(tensions, state);
  if (f && after) *after = solver_->forward->frictionState();
  return f;
}

// The pieces of sliding directions (file comment, "Tendon friction"), ranked, then searched in that order.
RefineResult TipRefiner::refineWithFriction(const Vector3d& r_d, const Vector4d& T0, const Vector4d& T_prev,
                                            const kt_cosserat_sim::FrictionState& state) {
  using kt_cosserat_sim::SlidingDirections;
  using kt_cosserat_sim::TendonSliding;
  // Every trial from `state` itself: on a piece, nextFrictionState gives the piece's directions.
  const TipFunction tip = [this, &state](const Vector4d& T) { return solver_->tipFrom(T, state); };
  RefineResult failed;
  failed.tensions = T0.cwiseMax(0.0).cwiseMin(max_tension_);
  failed.tip.setConstant(std::numeric_limits<double>::quiet_NaN());
  failed.distance = std::numeric_limits<double>::quiet_NaN();
  const std::optional<std::vector<RankedPiece>> ranked_pieces = rankPieces(state, r_d, tip, max_tension_);
  if (!ranked_pieces) return failed;
  const std::vector<RankedPiece>& ranked = *ranked_pieces;

  // Round 1: the pieces in that order without restarts, until one reaches the goal; a reached answer held at an edge
  // next to a base tension is also tried across it (the secondary objective may be lower there). Round 2, when none
  // reached it: with the restarts, on the piece of the nearest answer first, then on the others in order, until one
  // reaches it (an unreachable goal: its nearest tip over every piece).
  RefinerOptions first_round = options_;
  first_round.restarts = 0;
  int iterations = 0, passes = 0;
  std::optional<RefineResult> best;
  std::optional<RankedPiece> best_piece;
  std::vector<SlidingDirections> tried;
  const auto searchPiece = [&](const RankedPiece& piece, const RefinerOptions& options, const Vector4d& start) {
    ++passes;
    RefineResult pass = search(options, max_tension_, piece.box, r_d, start, T_prev, tip);
    iterations += pass.iterations;
    if (pass.status != RefineStatus::kSolverFailed && (!best || better(options_, pass, *best, T_prev))) {
      best = pass;
      best_piece = piece;
    }
    return pass;
  };
  for (const RankedPiece& piece : ranked) {
    if (passes >= options_.max_pieces) break;
    if (std::find(tried.begin(), tried.end(), piece.sliding) != tried.end()) continue;
    tried.push_back(piece.sliding);
    const RefineResult pass = searchPiece(piece, first_round, piece.start);
    if (!hit(options_, pass)) continue;
    SlidingDirections across = piece.sliding;
    for (int i = 0; i < 4; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const bool pulled = piece.sliding[k] == TendonSliding::kPulled;
      const bool at_edge = pulled ? piece.box.lower(i) > 0.0 && pass.tensions(i) <= piece.box.lower(i)
                                  : piece.box.upper(i) > 0.0 && pass.tensions(i) >= piece.box.upper(i);
      if (at_edge) across[k] = pulled ? TendonSliding::kReleased : TendonSliding::kPulled;
    }
    const Box across_box = frictionPiece(state, across, max_tension_);
    if (std::find(tried.begin(), tried.end(), across) == tried.end()) {
      tried.push_back(across);
      searchPiece(RankedPiece{0.0, across, across_box, pass.tensions}, first_round, pass.tensions);
    }
    break;
  }
  if (best && !hit(options_, *best) && options_.restarts > 0) {
    const RankedPiece nearest = *best_piece;
    searchPiece(nearest, options_, best->tensions);
    for (const RankedPiece& piece : ranked) {
      if (hit(options_, *best)) break;
      if (piece.sliding != nearest.sliding) searchPiece(piece, options_, piece.start);
    }
  }
  if (!best) return failed;
  best->iterations = iterations;
  best->direction_passes = passes;
  return *best;
}

RefineResult TipRefiner::refine(const Eigen::Vector3d& r_d, const Eigen::Vector4d& T0, const Eigen::Vector4d& T_prev,
                                const kt_cosserat_sim::FrictionState& state) {
  if (!finite(r_d)) throw std::invalid_argument("refine: the goal (" + describe(r_d) + ") is not finite");
  if (!finite(T0)) throw std::invalid_argument("refine: the initial tensions (" + describe(T0) + ") are not finite");
  if (!finite(T_prev))
    throw std::invalid_argument("refine: the previous tensions (" + describe(T_prev) + ") are not finite");
  checkState(state, "refine");
  const int solves_before = solver_->solves;
  RefineResult result;
  if (!friction_) {
    // Without friction the tip does not depend on the state: the solver runs as it always did (no state set).
    result = search(options_, max_tension_, Box{Vector4d::Zero(), Vector4d::Constant(max_tension_)}, r_d, T0, T_prev,
                    [this](const Vector4d& T) { return solver_->tip(T); });
    result.direction_passes = 1;
  } else {
    result = refineWithFriction(r_d, T0, T_prev, state);
  }
  if (result.status == RefineStatus::kSolverFailed && result.message.empty())
    result.message =
        "the forward model failed for the initial tensions " + describe(result.tensions) + ": " + solver_->last_problem;
  if (friction_ && result.status != RefineStatus::kSolverFailed) {
    // The state the answer leaves, with the tension profile its solve records (tendon_friction.hpp): one more solve
    // from `state`, whose tip is the one reported.
    if (const std::optional<Vector3d> f = solver_->tipFrom(result.tensions, state)) {
      setTip(result, r_d, *f, options_);
      result.friction_state = solver_->forward->frictionState();
    }
  } else {
    result.friction_state = kt_cosserat_sim::nextFrictionState(state, result.tensions);
  }
  result.solves = solver_->solves - solves_before;
  return result;
}

}  // namespace kt_inverse
