// Goals that a limb with tendon friction reaches, for the closed-loop tests and bench of ClosedLoopIk: tips of a
// limb of its own (a forward solver carrying its friction state from rest) after tension histories of three kinds in
// turn: every tendon released to 0 N and then pulled to new tensions, a jump to new tensions from wherever the limb
// is, and a small walk step (N(0, 0.5 N) per tendon). Each new set pulls one tendon of each pair to [0, 7] N and the
// other to [0, 1.5] N. Deterministic for a seed. No ROS.
#pragma once

#include "kt_cosserat_sim/forward_solver.hpp"

#include <Eigen/Core>

#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace kt_inverse {
namespace test {

class FrictionGoals {
 public:
  FrictionGoals(const kt_cosserat_sim::LimbModel& limb, unsigned seed)
      : solver_(kt_cosserat_sim::makeForwardSolver(limb, kt_cosserat_sim::SolverOptions{})), random_(seed) {}

  /// The next goal (m, limb_base); `history` names how it was made.
  Eigen::Vector3d next(std::string* history = nullptr) {
    const int kind = count_++ % 3;
    if (kind == 0) apply(Eigen::Vector4d::Zero());
    if (kind < 2) {
      tensions_ = fresh();
    } else {
      std::normal_distribution<double> step(0.0, 0.5);
      for (int i = 0; i < 4; ++i) tensions_(i) = std::clamp(tensions_(i) + step(random_), 0.0, 8.0);
    }
    if (history) *history = kind == 0 ? "release, pull" : kind == 1 ? "jump" : "walk step";
    return apply(tensions_);
  }

 private:
  Eigen::Vector4d fresh() {
    std::uniform_real_distribution<double> taut(0.0, 7.0), slack(0.0, 1.5), coin(0.0, 1.0);
    Eigen::Vector4d T;
    for (int pair = 0; pair < 2; ++pair) {
      const bool first = coin(random_) < 0.5;
      T(first ? pair : pair + 2) = taut(random_);
      T(first ? pair + 2 : pair) = slack(random_);
    }
    return T;
  }
  Eigen::Vector3d apply(const Eigen::Vector4d& T) {
    const kt_cosserat_sim::RodSolution s = solver_->solve(T);
    if (!s.converged) throw std::runtime_error("FrictionGoals: the limb failed to solve: " + s.message);
    return s.tipPosition();
  }

  std::unique_ptr<kt_cosserat_sim::ForwardSolver> solver_;
  std::mt19937 random_;
  Eigen::Vector4d tensions_ = Eigen::Vector4d::Zero();
  int count_ = 0;
};

}  // namespace test
}  // namespace kt_inverse
