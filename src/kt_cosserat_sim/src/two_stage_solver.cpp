#include "kt_cosserat_sim/two_stage_solver.hpp"

#include "kt_cosserat_sim/base_frame.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace kt_cosserat_sim {
namespace {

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


}  // namespace

TwoStageSolver::TwoStageSolver(const LimbModel& model, const SolverOptions& options) : rod_(model), options_(options) {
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
  warm_ = straightState();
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

void TwoStageSolver::resetWarmStart() { warm_ = straightState(); }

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

bool TwoStageSolver::solveStrains(const Tensions& tensions, const std::vector<SectionLoad>& loads, State& state,
                                  RodSolution& solution) const {
  const LimbModel& model = rod_.model();
  for (std::size_t j = sections_.size(); j-- > 0;) {
    double residual = 0.0;
    const SectionSolveResult result = solveSectionStrain(sections_[j], tensions, loads[j], model.axial_law,
                                                         options_.min_stretch, state.strain[j], residual);
    solution.residual = std::max(solution.residual, residual);
    if (result == SectionSolveResult::kStretchOutOfRange) {
      solution.status = SolveStatus::kExtensibleLawInvalid;
      std::ostringstream out;
      out << "extensible law out of range at s = " << sections_[j].s << " m: 1 + epsilon_3 = "
          << state.strain[j].stretch << " (minimum " << options_.min_stretch << ")";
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

RodSolution TwoStageSolver::solve(const Tensions& tensions) {
  RodSolution solution;
  solution.tensions = tensions;
  if (auto problem = validateTensions(tensions, rod_.model().max_tension)) {
    solution.status = SolveStatus::kInvalidInput;
    solution.message = *problem;
    return solution;
  }
  State state = warm_;
  std::vector<SectionLoad> loads(sections_.size());
  std::vector<SectionLoad> next_loads;
  const bool gravity = rod_.model().environment.hasGravity() && weight_beyond_.front() != 0.0;
  if (gravity) computeLoads(state, loads);

  solution.status = SolveStatus::kNotConverged;
  for (int iteration = 1; iteration <= options_.max_iterations; ++iteration) {
    solution.iterations = iteration;
    solution.residual = 0.0;
    if (!solveStrains(tensions, loads, state, solution)) return solution;
    integratePoses(state);
    if (!gravity) {
      solution.status = SolveStatus::kConverged;
      break;
    }
    // Equilibrium residual of the new shape: the change of the distal moment it implies.
    computeLoads(state, next_loads);
    double load_change = 0.0;
    for (std::size_t j = 0; j < loads.size(); ++j) {
      load_change = std::max(load_change, (next_loads[j].moment - loads[j].moment).norm());
    }
    loads.swap(next_loads);
    solution.residual = std::max(solution.residual, load_change);
    if (load_change < options_.tolerance) {
      solution.status = SolveStatus::kConverged;
      break;
    }
  }
  if (solution.status != SolveStatus::kConverged) {
    std::ostringstream out;
    out << "gravity iteration did not converge in " << options_.max_iterations << " iterations (residual "
        << solution.residual << " N m)";
    solution.message = out.str();
    return solution;
  }
  RodSolution assembled = assemble(tensions, state, loads);
  assembled.iterations = solution.iterations;
  assembled.residual = solution.residual;
  warm_ = std::move(state);
  return assembled;
}

RodSolution TwoStageSolver::assemble(const Tensions& tensions, const State& state,
                                     const std::vector<SectionLoad>& loads) const {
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
    for (int i = 0; i < kTendonCount; ++i) {
      n_body -= tensions(i) * tangents[i];
      solution.tendon_paths[i].push_back(pose.p + pose.R * section.r[i]);
    }
    solution.n.push_back(pose.R * n_body);
    solution.m.push_back(pose.R * section.K.cwiseProduct(strain.kappa));
  }
  return solution;
}

}  // namespace kt_cosserat_sim
