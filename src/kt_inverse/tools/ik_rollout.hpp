// The closed loop of the paper's evaluation (section V) and of kt_ik: the model predicts T_d from the current
// state s(n) = [r(n), T(n)] and the goal r_d(n); T_d is clamped into [0, max_tension]; optionally the TipRefiner
// makes it exact on the model (T_d its warm start, T(n) the previous command); the simulator applies the result;
// the applied tensions and the simulator's tip become the next state. With tendon friction the simulator's friction
// state (sliding directions, base tensions, tension profiles) is carried from step to step as well, and the refiner
// works from it.
#pragma once

#include <Eigen/Core>

#include <memory>
#include <optional>
#include <string>

#include "kt_cosserat_sim/forward_solver.hpp"
#include "kt_inverse/tension_predictor.hpp"
#include "kt_inverse/tip_refiner.hpp"
#include "model_flags.hpp"

namespace kt_inverse {

struct RolloutStep {
  bool solved = false;
  std::string problem;        ///< why the simulator gave no shape (solved = false); the state is then unchanged
  Eigen::Vector4d predicted;  ///< the model's T_d (N), before clamping
  Eigen::Vector4d tensions;   ///< the applied tensions (N): T_d clamped, or the refiner's
  Eigen::Vector3d tip;        ///< the simulator's tip (m, limb_base)
  /// With refinement: the refiner's answer (reachable, nearest tip, distance, work) and its time (µs).
  std::optional<RefineResult> refined;
  double refine_us = 0.0;
};

class IkRollout {
 public:
  /// Throws std::invalid_argument for an invalid model (ModelFlags::validate) or refiner options and
  /// std::runtime_error when the simulator cannot solve the rest state. With `refine` set, every step is refined on
  /// the same limb model as the simulator's.
  IkRollout(std::unique_ptr<TensionPredictor> predictor, const kt_cosserat_sim::cli::ModelFlags& flags,
            const std::optional<RefinerOptions>& refine = std::nullopt);

  /// Switches the refinement given to the constructor off or back on (std::logic_error when none was given).
  void setRefining(bool on);
  /// Back to the rest state: tensions 0, the rest tip, the model's history cleared, the friction state at rest
  /// (FrictionState{}).
  void reset();
  /// One waypoint. goal must be finite (std::invalid_argument otherwise). The refinement starts from the simulator's
  /// friction state, and the simulator's solve advances it; a step the simulator cannot solve leaves it (and the
  /// state) unchanged.
  RolloutStep step(const Eigen::Vector3d& goal);

  const Eigen::Vector3d& tip() const { return tip_; }
  const Eigen::Vector4d& tensions() const { return tensions_; }
  const Eigen::Vector3d& restTip() const { return rest_tip_; }
  /// The simulator's friction state: the one the next step's command is applied from.
  const kt_cosserat_sim::FrictionState& frictionState() const { return solver_->frictionState(); }
  double limbLength() const { return length_; }
  bool refines() const { return refiner_.has_value() && refining_; }
  TensionPredictor& predictor() { return *predictor_; }

 private:
  std::unique_ptr<TensionPredictor> predictor_;
  std::unique_ptr<kt_cosserat_sim::ForwardSolver> solver_;
  std::optional<TipRefiner> refiner_;
  bool refining_ = true;
  double max_tension_;
  double length_;
  Eigen::Vector3d rest_tip_, tip_;
  Eigen::Vector4d tensions_;
};

}  // namespace kt_inverse
