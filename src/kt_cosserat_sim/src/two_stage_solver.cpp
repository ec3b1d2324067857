#include "kt_cosserat_sim/two_stage_solver.hpp"

#include "kt_cosserat_sim/base_frame.hpp"

#include <algorithm>
#include <cmath>
#include <Eigen/Dense>
#include <sstream>
#include <stdexcept>

namespace kt_cosserat_sim {
namespace {

// Largest change of a tension (N) across which an earlier solution and its iteration history are reused.
constexpr double kWarmStartTensionChange = 1.0;
// Converged solves kept as warm starts with friction. A maneuver search alternates between commands far apart in
// tension (the pull and the release of each trial): with one kept solve 78 % of its solves started from the straight
// rod, at 9.4 fixed-point iterations each (measured), and four cut its time per solve by a third. Without friction one
// is kept: the frictionless refinement gained nothing measurable from more, and its answers stay those of before,
// bit for bit.
constexpr std::size_t kFrictionWarmStarts = 4;

struct Twist {
  Eigen::Vector3d v;
  Eigen::Vector3d w;
};

// xi = (v, u) of eq. 1: p' = R v, R' = R [u]x with v = (1 + epsilon_3) e3 and u = (1 + epsilon_3) kappa.
Twist twistOf(const SectionStrain& strain) {
  return {strain.stretch * Eigen::Vector3d::UnitZ(), strain.stretch * strain.kappa};
}

// [xi_a, xi_b] of se(3) in (v, w) coordinates.
Twist bracket(const Twist& a, const Twist& b) { return {a.w.cross(b.v) - b.w.cross(a.v), a.w.cross(b.w)}; }

// Anderson mixing's history: the differences of the last kAndersonHistory residuals (columns of dF) and of their
// images (dG), the newest last.
constexpr int kAndersonHistory = 5;

void remember(Eigen::MatrixXd& dF, Eigen::MatrixXd& dG, const Eigen::VectorXd& df, const Eigen::VectorXd& dg) {
  if (dF.cols() == kAndersonHistory) {
    dF.leftCols(kAndersonHistory - 1) = dF.rightCols(kAndersonHistory - 1).eval();
    dG.leftCols(kAndersonHistory - 1) = dG.rightCols(kAndersonHistory - 1).eval();
  } else {
    dF.conservativeResize(Eigen::NoChange, dF.cols() + 1);
    dG.conservativeResize(Eigen::NoChange, dG.cols() + 1);
  }
  dF.rightCols<1>() = df;
  dG.rightCols<1>() = dg;
}

// The next iterate: y - dG gamma with gamma the least squares min |f - dF gamma| (y = G(x), f = y - x), by its normal
// equations (at most kAndersonHistory unknowns), lightly regularised against nearly parallel columns; y itself
// without a history.
Eigen::VectorXd mixed(const Eigen::MatrixXd& dF, const Eigen::MatrixXd& dG, const Eigen::VectorXd& y,
                      const Eigen::VectorXd& f) {
  if (dF.cols() == 0) return y;
  Eigen::MatrixXd normal = dF.transpose() * dF;
  normal.diagonal().array() += 1e-12 * normal.trace();
  const Eigen::VectorXd gamma = normal.ldlt().solve(dF.transpose() * f);
  return y - dG * gamma;
}

}  // namespace

TwoStageSolver::TwoStageSolver(const LimbModel& model, const SolverOptions& options)
    : ForwardSolver(model.max_tension, 2 * static_cast<std::size_t>(std::max(options.nodes - 1, 0)) + 1),
      rod_(model),
      options_(options) {
  if (auto problem = validate(model)) throw std::invalid_argument(*problem);
  if (auto problem = validate(options)) throw std::invalid_argument(*problem);
  h_ = model.geometry.length / (options.nodes - 1);
  const int points = 2 * (options.nodes - 1) + 1;
  sections_.reserve(points);
  weight_beyond_.reserve(points);
  for (int j = 0; j < points; ++j) {
    const double s = (j == points - 1) ? model.geometry.length : 0.5 * h_ * j;
    sections_.push_back(rod_.section(s));
    weight_beyond_.push_back(rod_.weightBeyond(s));
  }
  warm_starts_ = model.tendon_friction > 0.0 ? kFrictionWarmStarts : 1;
  warm_.reserve(warm_starts_);
  const double largest_offset = std::max(model.geometry.tendon_offset_base, model.geometry.tendon_offset_tip);
  tension_scale_ = largest_offset > 0.0 ? largest_offset : 1.0;
}

TwoStageSolver::State TwoStageSolver::straightState() const {
  State state;
  state.strain.assign(sections_.size(), SectionStrain{});
  state.pose.resize(sections_.size());
  const Eigen::Matrix3d R0 = baseOrientation();
  for (std::size_t j = 0; j < sections_.size(); ++j) {
    state.pose[j].R = R0;
    state.pose[j].p = sections_[j].s * R0.col(2);
  }
  return state;
}

void TwoStageSolver::resetWarmStart() {
  warm_.clear();
  anderson_ = AndersonHistory{};
}

TwoStageSolver::WarmStart* TwoStageSolver::nearestWarmStart(const Tensions& tensions) {
  WarmStart* nearest = nullptr;
  double nearest_change = 0.0;
  for (WarmStart& start : warm_) {
    const double change = (tensions - start.tensions).lpNorm<Eigen::Infinity>();
    if (change > kWarmStartTensionChange) continue;
    // Ties go to the most recent, the one a sequence of nearby commands continues.
    if (!nearest || change < nearest_change || (change == nearest_change && start.last_used > nearest->last_used)) {
      nearest = &start;
      nearest_change = change;
    }
  }
  return nearest;
}

TwoStageSolver::WarmStart& TwoStageSolver::warmStartSlot(WarmStart* start) {
  if (start) return *start;
  if (warm_.size() < warm_starts_) return warm_.emplace_back();
  return *std::min_element(warm_.begin(), warm_.end(),
                           [](const WarmStart& a, const WarmStart& b) { return a.last_used < b.last_used; });
}

// Distal net weight of [s_j, L] and its moment about p(s_j), in the section frame:
//   F_g(s) = W(s) g,   M_g(s) = int_s^L (p(sigma) - p(s)) x w(sigma) g dsigma = (Q(s) - W(s) p(s)) x g,
// with Q(s) = int_s^L w p dsigma accumulated tip to base by Simpson's rule over each interval.
void TwoStageSolver::computeLoads(const State& state, std::vector<SectionLoad>& loads) const {
  const std::size_t points = sections_.size();
  loads.resize(points);
  const Eigen::Vector3d& g = rod_.gravityDirection();
  Eigen::Vector3d Q_end = Eigen::Vector3d::Zero();
  auto store = [&](std::size_t j, const Eigen::Vector3d& Q) {
    const Eigen::Matrix3d& R = state.pose[j].R;
    const Eigen::Vector3d F_g = weight_beyond_[j] * g;
    const Eigen::Vector3d M_g = (Q - weight_beyond_[j] * state.pose[j].p).cross(g);
    loads[j].force = R.transpose() * F_g;
    loads[j].moment = R.transpose() * M_g;
  };
  store(points - 1, Q_end);
  for (std::size_t j0 = points - 3;; j0 -= 2) {
    const Eigen::Vector3d f0 = sections_[j0].weight * state.pose[j0].p;
    const Eigen::Vector3d f1 = sections_[j0 + 1].weight * state.pose[j0 + 1].p;
    const Eigen::Vector3d f2 = sections_[j0 + 2].weight * state.pose[j0 + 2].p;
    const double H = sections_[j0 + 2].s - sections_[j0].s;
    // Quadratic through the three points, integrated over the second half and over the whole interval.
    store(j0 + 1, Q_end + H / 24.0 * (-f0 + 8.0 * f1 + 5.0 * f2));
    Q_end += H / 6.0 * (f0 + 4.0 * f1 + f2);
    store(j0, Q_end);
    if (j0 == 0) break;
  }
}

// The capstan law T_i(s) = T_i(0) exp(-/+ mu theta_i(s)) (tendon_friction.hpp) on the fine grid, theta_i summed
// over the angles between the successive unit tangents R t_i of the tendon path, with the stick rule against the
// previous profile: a tendon whose base tension is unchanged keeps it, another slides only where the law lies below
// (released) or above (pulled) it. Without a previous profile every tendon slides along its whole length.
void TwoStageSolver::capstanProfile(const State& state, const Tensions& tensions, const FrictionState& previous,
                                    const SlidingDirections& sliding, std::vector<Tensions>& tension) const {
  tension.assign(sections_.size(), tensions);
  const double mu = rod_.model().tendon_friction;
  if (mu == 0.0) return;
  // The tendons whose sliding tension is needed, with their wrap angle: not one at 0 N (its sliding tension is
  // 0 e^{-/+mu theta} = 0) nor one that keeps its previous profile.
  std::array<bool, kTendonCount> slides;
  for (int i = 0; i < kTendonCount; ++i)
    slides[i] = tensions(i) != 0.0 && (previous.profile.empty() || tensions(i) != previous.base_tensions(i));
  const bool any_slides = std::find(slides.begin(), slides.end(), true) != slides.end();
  Tensions theta = Tensions::Zero();
  std::array<Eigen::Vector3d, kTendonCount> last_tangent;
  std::array<Eigen::Vector3d, kTendonCount> tangents;
  for (std::size_t j = 0; j < sections_.size(); ++j) {
    if (any_slides) tangents = tendonTangents(sections_[j], state.strain[j]);
    for (int i = 0; i < kTendonCount; ++i) {
      double capstan = 0.0;
      if (slides[i]) {
        const Eigen::Vector3d t = state.pose[j].R * tangents[i];
        if (j > 0) theta(i) += std::atan2(last_tangent[i].cross(t).norm(), last_tangent[i].dot(t));
        last_tangent[i] = t;
        capstan = capstanTension(tensions(i), sliding[i], mu, theta(i));
      }
      if (previous.profile.empty()) {
        tension[j](i) = capstan;
      } else if (tensions(i) == previous.base_tensions(i)) {
        tension[j](i) = previous.profile[j](i);
      } else {
        tension[j](i) = stickSlipTension(capstan, sliding[i], previous.profile[j](i));
      }
    }
  }
}

bool TwoStageSolver::solveStrains(const std::vector<Tensions>& tension, const std::vector<SectionLoad>& loads,
                                  StrainGuess guess, State& state, RodSolution& solution) const {
  const LimbModel& model = rod_.model();
  const std::size_t last = sections_.size() - 1;
  for (std::size_t j = last + 1; j-- > 0;) {
    if (guess == StrainGuess::kFromNeighbours && j + 2 <= last) {
      // Linear extrapolation from the two distal points just solved: the strain varies smoothly along s.
      state.strain[j].kappa = 2.0 * state.strain[j + 1].kappa - state.strain[j + 2].kappa;
      state.strain[j].stretch = 2.0 * state.strain[j + 1].stretch - state.strain[j + 2].stretch;
    }
    double residual = 0.0;
    const SectionSolveResult result = solveSectionStrain(sections_[j], tension[j], loads[j], model.axial_law,
                                                         options_.min_stretch, state.strain[j], residual);
    solution.residual = std::max(solution.residual, residual);
    if (result == SectionSolveResult::kStretchOutOfRange) {
      solution.status = SolveStatus::kExtensibleLawInvalid;
      std::ostringstream out;
      out << "extensible law out of range at s = " << sections_[j].s
          << " m: 1 + epsilon_3 = " << state.strain[j].stretch << " (minimum " << options_.min_stretch << ")";
      solution.message = out.str();
      return false;
    }
    if (result == SectionSolveResult::kNotConverged) {
      solution.status = SolveStatus::kNotConverged;
      std::ostringstream out;
      out << "cut equilibrium did not converge at s = " << sections_[j].s << " m";
      solution.message = out.str();
      return false;
    }
  }
  return true;
}

void TwoStageSolver::integratePoses(State& state) const {
  const std::size_t points = sections_.size();
  state.pose[0].R = baseOrientation();
  state.pose[0].p.setZero();
  for (std::size_t j0 = 0; j0 + 2 < points; j0 += 2) {
    const Twist x0 = twistOf(state.strain[j0]);
    const Twist xm = twistOf(state.strain[j0 + 1]);
    const Twist x1 = twistOf(state.strain[j0 + 2]);
    const double H = sections_[j0 + 2].s - sections_[j0].s;
    const Twist c01 = bracket(x0, x1);
    const Twist c0m = bracket(x0, xm);
    const RigidTransform& g0 = state.pose[j0];
    // Fourth-order Magnus step over the interval.
    state.pose[j0 + 2] = g0 * expTwist(H / 6.0 * (x0.v + 4.0 * xm.v + x1.v) + H * H / 12.0 * c01.v,
                                       H / 6.0 * (x0.w + 4.0 * xm.w + x1.w) + H * H / 12.0 * c01.w);
    // Midpoint pose, used by the weight quadrature only: the quadratic strain interpolant over the first half.
    state.pose[j0 + 1] = g0 * expTwist(H / 24.0 * (5.0 * x0.v + 8.0 * xm.v - x1.v) + H * H / 48.0 * c0m.v,
                                       H / 24.0 * (5.0 * x0.w + 8.0 * xm.w - x1.w) + H * H / 48.0 * c0m.w);
  }
}

RodSolution TwoStageSolver::solveValid(const Tensions& tensions, const FrictionState& previous, FrictionState& next) {
  const SlidingDirections& sliding = next.sliding;
  RodSolution solution;
  solution.tensions = tensions;
  // Warm start from the nearest earlier solve along a sequence of nearby commands; after a jump of the tensions (the
  // dataset's uniform draws) the straight rod with neighbour-extrapolated strains is the better start (measured: 8.5
  // against 9.6 iterations).
  WarmStart* start = nearestWarmStart(tensions);
  State state = start ? start->state : straightState();
  // Differences of earlier gravity iterates approximate the Jacobian of the fixed-point map; near the earlier solve
  // its history still holds, after a jump it does not. A tendon that turned round has another fixed-point map: the
  // history of the old one does not hold.
  const bool friction = rod_.model().tendon_friction > 0.0;
  if (start && (!friction || sliding == start->sliding)) {
    anderson_ = std::move(start->anderson);
  } else {
    anderson_ = AndersonHistory{};
  }
  std::vector<SectionLoad> loads(sections_.size());
  std::vector<Tensions> tension;
  capstanProfile(state, tensions, previous, sliding, tension);
  const bool gravity = rod_.model().environment.hasGravity() && weight_beyond_.front() != 0.0;
  if (!gravity && !friction) {
    solution.iterations = 1;
    if (!solveStrains(tension, loads, StrainGuess::kFromNeighbours, state, solution)) return solution;
    integratePoses(state);
  } else if (!iterateFixedPoint(tensions, previous, sliding, state, loads, tension, solution)) {
    anderson_ = AndersonHistory{};  // like the warm start, the history only survives successful solves
    return solution;
  }
  RodSolution assembled = assemble(tensions, state, loads, tension);
  assembled.iterations = solution.iterations;
  assembled.residual = solution.residual;
  WarmStart& slot = warmStartSlot(start);
  slot.state = std::move(state);
  slot.tensions = tensions;
  slot.sliding = sliding;
  slot.anderson = std::move(anderson_);
  slot.last_used = ++solve_count_;
  // The profile is the limb's memory for the stick rule; without friction there is none to keep.
  if (friction) {
    next.profile = std::move(tension);
  } else {
    next.profile.clear();
  }
  return assembled;
}

// The fixed point (loads, tension) = G(loads, tension), G = the distal loads and the capstan tension profile of the
// shape that the loads and tensions produce (stages one and two), accelerated with Anderson mixing over the last few
// iterates (Walker & Ni 2011): the plain iteration converges linearly at a rate of about 0.4 for this limb, Anderson
// mixing in a few iterations. Without gravity the loads stay zero; without friction the profile is constant and not
// part of the iterate.
bool TwoStageSolver::iterateFixedPoint(const Tensions& tensions, const FrictionState& previous,
                                       const SlidingDirections& sliding, State& state, std::vector<SectionLoad>& loads,
                                       std::vector<Tensions>& tension, RodSolution& solution) {
  const std::size_t points = sections_.size();
  const bool extensible = rod_.model().axial_law == AxialLaw::kExtensible;
  const bool gravity = rod_.model().environment.hasGravity() && weight_beyond_.front() != 0.0;
  const bool friction = rod_.model().tendon_friction > 0.0;
  const Eigen::Index per_point = extensible ? 6 : 3;
  const Eigen::Index profile_start = per_point * static_cast<Eigen::Index>(points);
  const Eigen::Index profile_size = friction ? kTendonCount * static_cast<Eigen::Index>(points) : 0;
  auto pack = [&](const std::vector<SectionLoad>& l, const std::vector<Tensions>& T, Eigen::VectorXd& x) {
    x.resize(profile_start + profile_size);
    for (std::size_t j = 0; j < points; ++j) {
      x.segment<3>(per_point * j) = l[j].moment;
      if (extensible) x.segment<3>(per_point * j + 3) = l[j].force;
      if (friction) x.segment<kTendonCount>(profile_start + kTendonCount * j) = tension_scale_ * T[j];
    }
  };
  auto unpack = [&](const Eigen::VectorXd& x, std::vector<SectionLoad>& l, std::vector<Tensions>& T) {
    for (std::size_t j = 0; j < points; ++j) {
      l[j].moment = x.segment<3>(per_point * j);
      if (extensible) l[j].force = x.segment<3>(per_point * j + 3);
      // Mixing may extrapolate a tension below zero, where no tendon can be: its cut equation has no solution.
      if (friction) T[j] = (x.segment<kTendonCount>(profile_start + kTendonCount * j) / tension_scale_).cwiseMax(0.0);
    }
  };
  // The largest change of a moment, or of a tension times the lever arm (the moment it makes), N m.
  auto largestMomentChange = [&](const Eigen::VectorXd& f) {
    double largest = 0.0;
    for (std::size_t j = 0; j < points; ++j) largest = std::max(largest, f.segment<3>(per_point * j).norm());
    if (friction) largest = std::max(largest, f.tail(profile_size).lpNorm<Eigen::Infinity>());
    return largest;
  };

  if (gravity) computeLoads(state, loads);
  Eigen::VectorXd x, y, f, y_previous, f_previous;
  pack(loads, tension, x);
  Eigen::MatrixXd& dF = anderson_.dF;
  Eigen::MatrixXd& dG = anderson_.dG;
  if (dF.rows() != x.size()) {
    dF.resize(x.size(), 0);
    dG.resize(x.size(), 0);
  }
  std::vector<SectionLoad> shape_loads(points);
  std::vector<Tensions> shape_tension;
  double previous_residual = 0.0;
  for (int iteration = 1; iteration <= options_.max_iterations; ++iteration) {
    solution.iterations = iteration;
    solution.residual = 0.0;
    unpack(x, loads, tension);
    const StrainGuess guess = iteration == 1 ? StrainGuess::kFromNeighbours : StrainGuess::kPrevious;
    if (!solveStrains(tension, loads, guess, state, solution)) return false;
    integratePoses(state);
    if (gravity) computeLoads(state, shape_loads);
    capstanProfile(state, tensions, previous, sliding, shape_tension);
    pack(shape_loads, shape_tension, y);
    f = y - x;
    // The shape is in equilibrium with `loads`; its own distal loads differ from them by the residual.
    solution.residual = std::max(solution.residual, largestMomentChange(f));
    if (solution.residual < options_.tolerance) {
      loads.swap(shape_loads);
      tension.swap(shape_tension);
      return true;
    }
    // With friction a mixed step can overshoot to a profile far from that of any shape (a released tension grows with
    // the wrap it causes): when the residual grows, the history is dropped and half the plain step is taken.
    const bool overshot = friction && iteration > 1 && solution.residual > previous_residual;
    previous_residual = solution.residual;
    if (overshot) {
      dF.resize(x.size(), 0);
      dG.resize(x.size(), 0);
      y_previous = y;
      f_previous = f;
      x += 0.5 * f;
      continue;
    }
    if (iteration > 1) remember(dF, dG, f - f_previous, y - y_previous);
    y_previous = y;
    f_previous = f;
    x = mixed(dF, dG, y, f);
  }
  solution.status = SolveStatus::kNotConverged;
  std::ostringstream out;
  out << (friction ? "gravity and friction iteration" : "gravity iteration") << " did not converge in "
      << options_.max_iterations << " iterations (residual " << solution.residual << " N m)";
  solution.message = out.str();
  return false;
}

RodSolution TwoStageSolver::assemble(const Tensions& tensions, const State& state,
                                     const std::vector<SectionLoad>& loads,
                                     const std::vector<Tensions>& tension) const {
  RodSolution solution;
  solution.status = SolveStatus::kConverged;
  solution.converged = true;
  solution.tensions = tensions;
  const std::size_t nodes = static_cast<std::size_t>(options_.nodes);
  solution.s.reserve(nodes);
  for (auto& path : solution.tendon_paths) path.reserve(nodes);
  for (std::size_t k = 0; k < nodes; ++k) {
    const std::size_t j = 2 * k;
    const CrossSection& section = sections_[j];
    const RigidTransform& pose = state.pose[j];
    const SectionStrain& strain = state.strain[j];
    solution.s.push_back(section.s);
    solution.p.push_back(pose.p);
    solution.R.push_back(pose.R);
    solution.u.push_back(strain.kappa);
    solution.stretch.push_back(strain.stretch);
    const auto tangents = tendonTangents(section, strain);
    Eigen::Vector3d n_body = loads[j].force;
    // Eq. 2 integrated over [s, L] with the local tension T_i(s) at the cut (section_equilibrium.hpp).
    for (int i = 0; i < kTendonCount; ++i) {
      n_body -= tension[j](i) * tangents[i];
      solution.tendon_paths[i].push_back(pose.p + pose.R * section.r[i]);
    }
    solution.tendon_tension.push_back(tension[j]);
    solution.n.push_back(pose.R * n_body);
    solution.m.push_back(pose.R * section.K.cwiseProduct(strain.kappa));
  }
  return solution;
}

}  // namespace kt_cosserat_sim
