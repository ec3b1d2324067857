// Closed-loop correction of kt_inverse_node's commands when the limb differs from the IK model (a real limb, or the
// simulated one with other parameters): the model alone puts the tip where the *model* says, and repeating the
// model's answer from the measured state changes nothing. The corrector moves the point the model is asked to reach
// (its aim) so that the *measured* tip reaches the goal. ROS-free, no model inside: it sees only where the model
// put its tip and where the tip was measured.
//
// The plant, as the corrector sees it: m = h(p), the measured tip m when the model's tip is p (h = identity on a
// matched limb). The goal g is reached when h(p) = g. Each correction is a damped quasi-Newton (Broyden) step
//
//   p_{k+1} = p_k + gain * B_k^{-1} (g - m_k),                    clamped to |p_{k+1} - g| <= max_correction,
//
// where B_k ~ dh/dp is the secant estimate of the mismatch, B_0 = I (then the step is the integral of the measured
// error: p_{k+1} = g + gain * sum_j (g - m_j) for an unclamped, reachable aim), updated after every measurement by
// Broyden's rank-one formula (Nocedal & Wright, Numerical Optimization, eq. 11.28)
//
//   B_{k+1} = B_k + (dm - B_k dp) dp^T / (dp^T dp),    dp = p_{k+1} - p_k,  dm = m_{k+1} - m_k.
//
// Why a secant and not the integral alone: with a Young's modulus 20 % off the model, h scales the bending by
// about 0.8 or 1.25, so the integral reduces the error by only a factor |1 - 1/1.25| = 0.2..0.25 per step; the
// secant learns that scale in the direction the tip moves and converges superlinearly. Safeguards (stability):
// - an update is skipped when the aim moved less than min_secant_step (the difference would be noise) or when it
//   would make B singular or unreasonable (a singular value outside [kMinGain, kMaxGain]: a limb cannot respond to
//   a tip displacement 5 times more or less than the model predicts, or with its mirror image (det B < 0),
//   without something else being wrong);
// - when the measured error grew, B returns to the identity (the estimate was wrong) for the next step;
// - the aim never leaves the ball of radius max_correction around the goal, whatever the measurements say.
// B describes the limb, not the goal, so it is kept from one waypoint to the next (reset() forgets it): the next
// goal's first correction already uses it.
#pragma once

#include <Eigen/Core>

#include <optional>

namespace kt_inverse {
namespace inverse_node {

struct FeedbackOptions {
  double gain = 1.0;                // fraction of the quasi-Newton step taken, in (0, 1]
  double max_correction = 0.05;     // m; the aim stays within this distance of the goal
  double min_secant_step = 1.0e-6;  // m; smaller aim changes do not update the mismatch estimate
};

class ClosedLoopCorrector {
 public:
  /// The extreme singular values accepted for the mismatch estimate B (dimensionless).
  static constexpr double kMinGain = 0.2;
  static constexpr double kMaxGain = 5.0;

  /// Throws std::invalid_argument for a gain outside (0, 1], a max_correction that is not positive and finite or a
  /// negative / non-finite min_secant_step.
  explicit ClosedLoopCorrector(const FeedbackOptions& options);

  /// A new goal g (m): its first command aims at g itself. Returns that aim.
  Eigen::Vector3d start(const Eigen::Vector3d& goal);

  /// The model's tip p_k of the command that was executed (the IK model's answer for the last aim) and the tip m_k
  /// measured after it; returns the next aim p_{k+1}. Throws std::invalid_argument for non-finite points and
  /// std::logic_error before start().
  Eigen::Vector3d correct(const Eigen::Vector3d& model_tip, const Eigen::Vector3d& measured_tip);

  /// Forgets the mismatch estimate (B = I) and the goal.
  void reset();

  const Eigen::Matrix3d& mismatch() const { return B_; }
  const FeedbackOptions& options() const { return options_; }

 private:
  struct Sample {
    Eigen::Vector3d model_tip, measured_tip;
  };
  void updateSecant(const Sample& next);

  FeedbackOptions options_;
  Eigen::Matrix3d B_ = Eigen::Matrix3d::Identity();
  std::optional<Eigen::Vector3d> goal_;
  std::optional<Sample> last_;  // the previous (p, m) of this goal
};

}  // namespace inverse_node
}  // namespace kt_inverse
