// Closed-loop correction of kt_inverse_node's commands when the limb differs from the IK model (a real limb, or the
// simulated one with other parameters): the model alone puts the tip where the *model* says, and repeating the
// model's answer from the measured state changes nothing. The corrector changes the command from the *measured*
// tip error until the measured tip reaches the goal. ROS-free, no model inside: it is given the model's Jacobian.
//
// Why in tension space, on the pair differences: the tip moves on a surface (only d1 = T1 - T3 and d2 = T2 - T4
// bend the rod; a pair's co-contraction moves the tip by about 1e-5 m/N), and a limb that differs from the model
// has another surface, millimetres away. A goal the limb reaches is then off the model's surface, and correcting
// by moving the model's goal would keep asking the model for points it cannot reach. Steps in d = (d1, d2) instead
// move the limb along its own surface, and least squares ignores the part of the error normal to it.
//
// The plant, as the corrector sees it: m = H(d), the measured tip for the differential tensions d (N). Each
// correction is a damped Gauss-Newton step with a secant (Broyden) estimate J_k ~ dH/dd (3 x 2, m/N),
//
//   d_{k+1} = d_k + gain * J_k^+ (g - m_k),       |d_{k+1} - d_k| <= radius, the tensions within [0, T_max],
//
// J_0 = the model's Jacobian at the first command (the model's local response is the best first guess of the
// limb's), updated after every measurement by Broyden's rank-one formula (Nocedal & Wright, Numerical Optimization,
// eq. 11.28)
//
//   J_{k+1} = J_k + (dm - J_k dd) dd^T / (dd^T dd),    dd = d_{k+1} - d_k,  dm = m_{k+1} - m_k,
//
// which learns the mismatch (a Young's modulus 20 % off scales the response by about 1/1.2 or 1/0.8) in the
// direction the tip moves, so that the error falls superlinearly instead of by a constant factor. Safeguards
// (stability), as in a trust-region method: a step is at most `radius` long (starting at max_step; a longer
// Gauss-Newton step is replaced by the Levenberg-Marquardt step of that length); a step after which the measured error
// grew is undone: the next one starts again from the best command so far with a quarter of the radius (the limb is at
// steady state, so going back is possible), and a successful one doubles it (up to max_step). An update of J is skipped
// when the step was below min_secant_step (the difference would be noise) or when it would take a singular value of J
// outside [kMinGain, kMaxGain] times the model's (a limb that responds five times more than its model is not a
// mismatch to learn). The lower bound is far lower: near a fold of the limb's tip surface (strongly bent shapes, where
// more bending curls the tip back) the limb's response in one direction passes through zero, and a softer model can
// respond ten times more there (measured: 0.0023 against 0.026 m/N for the tip of (0, 2, 4, 7) N on a limb with
// Young's modulus x1.2). Refusing that secant keeps the model's Jacobian, whose step points the wrong way, and
// repeats the failed command; the bound only has to keep the estimate of rank 2, the trust region bounds the step a
// weak direction asks for. Each pair's co-contraction is held at the level the redundancy resolution chose
// (`co_contraction` of start()): T_i = c + max(d, 0), T_{i+2} = c + max(-d, 0).
#pragma once

#include <Eigen/Core>

#include <optional>

namespace kt_inverse {
namespace inverse_node {

struct FeedbackOptions {
  double gain = 1.0;              // fraction of the Gauss-Newton step taken, in (0, 1]
  double max_step = 1.0;          // N; largest change of the pair differences per correction (trust region)
  double min_secant_step = 1e-4;  // N; smaller steps do not update the Jacobian estimate
};

using TipJacobian = Eigen::Matrix<double, 3, 2>;  // d tip / d (T1 - T3, T2 - T4), m/N

class ClosedLoopCorrector {
 public:
  /// The accepted singular values of the estimate relative to the model's (dimensionless).
  static constexpr double kMinGain = 0.01;
  static constexpr double kMaxGain = 5.0;

  /// Throws std::invalid_argument for a gain outside (0, 1], a max_step or max_tension (N) that is not positive and
  /// finite, or a negative / non-finite min_secant_step.
  ClosedLoopCorrector(const FeedbackOptions& options, double max_tension);

  /// A new goal g (m): `command` is its first command (N, within the box), `model_jacobian` the IK model's tip
  /// Jacobian there, `co_contraction` (N, per pair) the level each pair is held at by the corrections. Throws
  /// std::invalid_argument for non-finite or out-of-range input, or a Jacobian of rank below 2.
  void start(const Eigen::Vector3d& goal, const Eigen::Vector4d& command, const TipJacobian& model_jacobian,
             const Eigen::Vector2d& co_contraction);

  /// The tip measured (m) after the last command; returns the next command (N, within [0, max_tension]). Throws
  /// std::invalid_argument for a non-finite tip and std::logic_error before start().
  Eigen::Vector4d correct(const Eigen::Vector3d& measured_tip);

  /// Forgets the goal.
  void reset() { state_.reset(); }

  /// The current Jacobian estimate (the model's after start()).
  const TipJacobian& jacobian() const { return jacobian_; }
  const FeedbackOptions& options() const { return options_; }

 private:
  struct Best {
    Eigen::Vector2d difference;  // d of the command with the smallest measured error so far, N
    Eigen::Vector3d tip;         // its measured tip, m
    double error;                // its |g - m|, m
  };
  struct State {
    Eigen::Vector3d goal;
    TipJacobian model_jacobian;
    Eigen::Vector2d co_contraction;
    Eigen::Vector2d difference;                                 // d of the last command, N
    Eigen::Vector2d last_difference = Eigen::Vector2d::Zero();  // d of the command before it, N
    std::optional<Eigen::Vector3d> last_tip;                    // m measured after the command before it
    std::optional<Best> best;
    double radius = 0.0;  // N, the trust region of the next step
  };
  Eigen::Vector4d tensions(const Eigen::Vector2d& difference) const;
  void updateSecant(const Eigen::Vector2d& dd, const Eigen::Vector3d& dm);
  // The damped Gauss-Newton step for the tip error `error` (m) within |step| <= radius (N).
  Eigen::Vector2d trustRegionStep(const Eigen::Vector3d& error, double radius) const;

  FeedbackOptions options_;
  double max_tension_;
  TipJacobian jacobian_ = TipJacobian::Zero();
  std::optional<State> state_;
};

}  // namespace inverse_node
}  // namespace kt_inverse
