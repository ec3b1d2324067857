// Calibration of the limb model from measurements : bounded nonlinear least squares over a chosen
// subset of the limb's parameters, through the forward model, with Ceres Solver. ROS-free (Ceres, Eigen, the
// forward solver); kt_calibrate is its command-line tool, docs/calibration.md its reference.
//
// Problem. Samples k = 1..N are pairs (T_k, q_k): four tendon tensions and the tip measured in the measurement frame.
// With the parameters theta (fitted subset of E, |r_i(0)|, |r_i(L)|, rho, the tendon friction mu, and the mount
// (R, t), the pose of limb_base in the measurement frame), the prediction is q^_k = R p_k(L; T_k, theta) + t, p(L)
// the backbone end of the forward solver (the two-stage scheme of the paper, section III-B, or the limb file's
// solver). Residuals e_k = q^_k - q_k in millimetres, minimised as sum_k rho(|e_k|^2) / 2 with rho the identity or a
// robust loss (Huber, Cauchy). Without the mount, R = I and t = 0: the tips are in limb_base.
//
// Friction. Without tendon friction (mu = 0 and not fitted) the samples are independent: one residual block per
// sample, each a cold solve. With it the tip depends on the history, so the samples are holds in time order from
// rest, replayed through one solver that carries the friction state from hold to hold (ForwardSolver::solve), and
// all 3N residuals are one block: every evaluation is a replay of the whole sequence, and the Jacobian takes one or
// two replays per model parameter (central differences, one-sided at a bound: mu in [0, 1]).
//
// Scaling. Every fitted scalar v is the solver's variable x = 1 + (v - v0) / s, x = 1 at the start v0, with s = v0
// for the model parameters (x = v / v0) except mu (s = 1: its start may be 0), s = L (the limb's length) for the
// mount's translation and s = 1 rad for its rotation (R = R0 exp([delta]x), delta = x - 1 about the start R0's axes).
// All variables are O(1), which is also what the central differences need: their step is relative, 1e-4 |x| (1e-4
// of each value; the solver's own tolerance moves the tip by about 5e-9 m, a 1e-6 relative step would drown the
// derivative in it).
//
// Identifiability. At the solution the Jacobian, columns normalised, must have a reciprocal condition number of at
// least kMinReciprocalCondition; otherwise the fit is refused with the entangled parameters (the singular vector of
// the smallest singular value) instead of numbers. mu is seen only where a tendon is released (the gap between the
// pulled and the released branch): a recording without a release is refused before the fit. Standard errors are
// sqrt(diag((J^T J)^-1) s^2), s^2 = 2 cost / (3N - P), from ceres::Covariance.
#pragma once

#include "kt_cosserat_sim/limb_file.hpp"
#include "kt_cosserat_sim/limb_parameters.hpp"

#include <Eigen/Geometry>

#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace kt_cosserat_sim {
namespace calibration {

// One measurement: tensions (N) and the measured tip (m) in the measurement frame (limb_base when the mount is not
// fitted). `where` names it in messages ("line 12", "hold 3 at t = 4.5 s"). A sample without a tip (has_tip false:
// a hold of a recording too short to settle) is a command the limb went through: it enters the replay of a fit with
// friction, no residual.
struct Sample {
  Tensions tensions = Tensions::Zero();
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();
  std::string where;
  bool has_tip = true;
};

enum class Parameter { kYoungsModulus, kTendonOffsetBase, kTendonOffsetTip, kDensity, kTendonFriction, kMount };

// The --fit names: youngs_modulus, tendon_offset_base, tendon_offset_tip, density, tendon_friction, mount.
const char* toString(Parameter parameter);
// Parses a comma-separated list of those names (no repetition, at least one); throws std::invalid_argument.
std::vector<Parameter> parseFitList(const std::string& text);
// Scalar unknowns of the list (the mount counts 6: translation and rotation).
int scalarCount(const std::vector<Parameter>& fit);
// Whether the fit replays the samples in time order carrying the friction state (tendon_friction fitted, or the
// start limb has friction) rather than solving them independently.
bool replaysInTimeOrder(const LimbFile& start, const std::vector<Parameter>& fit);

enum class LossKind { kSquared, kHuber, kCauchy };
struct Loss {
  LossKind kind = LossKind::kSquared;
  double scale = 0.0;  // m, tip error where the robust loss starts to down-weight (Huber, Cauchy)
};
// "squared", "huber:A" or "cauchy:A", A in metres, positive and finite; throws std::invalid_argument.
Loss parseLoss(const std::string& text);

// Minimum samples per scalar unknown (each sample gives three residuals: at least 9 residuals per unknown).
constexpr int kSamplesPerParameter = 3;
// At most this many samples: a fit of three parameters takes about 1.5 ms per sample and iteration on one core
// (measured with 500), so 100 000 samples take about 3 minutes an iteration. With friction an iteration replays the
// sequence 1 + 2P times (P model parameters) at about 0.17 ms per hold (measured with 300).
constexpr std::size_t kMaxSamples = 100000;
// Below this reciprocal condition number of the column-normalised Jacobian the parameters are not determined (see
// docs/calibration.md for the measured values it separates).
constexpr double kMinReciprocalCondition = 1e-3;
// Relative step of the central differences in the scaled variables.
constexpr double kRelativeStep = 1e-4;
// Fitting tendon_friction needs a release: some tendon's tension at least this far (N) below a value it had at an
// earlier sample. Smaller drops (a load cell's noise between holds) show no hysteresis above the tip noise.
constexpr double kMinFrictionRelease = 0.1;

struct Progress {
  int iteration = 0;
  double cost = 0.0;            // Ceres' cost, 1/2 sum rho(|e|^2), mm^2
  double mean_tip_error = 0.0;  // m, over the samples used, at the current parameters
  double seconds = 0.0;         // since the start of the fit
};

struct CalibrationOptions {
  std::vector<Parameter> fit;
  Loss loss;
  int threads = 1;
  int max_iterations = 100;
  // Share of the samples that may fail to solve with the start limb (dropped with a warning); above it, refused.
  double max_failed_fraction = 0.05;
  std::function<void(const Progress&)> progress;    // called once per iteration, when set
  std::function<void(const std::string&)> warning;  // dropped samples, parameters at a bound; when set
};

// The first problem of the options (fit list empty or repeated, threads < 1, ...), or nothing.
std::optional<std::string> validate(const CalibrationOptions& options);

struct FittedValue {
  std::string key;  // as in the limb file ("material/youngs_modulus") or "mount/x", "mount/roll", ...
  std::string unit;
  double start = 0.0;
  double value = 0.0;
  double standard_error = 0.0;
  double lower = 0.0;  // bounds, same unit
  double upper = 0.0;
  bool at_bound = false;
};

struct ResidualStats {
  std::size_t count = 0;
  double mean = 0.0;  // m, of |e_k|
  double p95 = 0.0;   // nearest rank
  double max = 0.0;
};
ResidualStats residualStats(const std::vector<double>& errors);

struct CalibrationResult {
  LimbFile limb;                           // the start limb with the fitted values
  std::optional<Eigen::Isometry3d> mount;  // when fitted: pose of limb_base in the measurement frame
  std::vector<FittedValue> values;
  std::vector<std::size_t> used;      // indices of the samples in the fit
  std::vector<std::size_t> dropped;   // samples with a tip that the start limb did not solve
  std::vector<double> errors_before;  // per used sample, m, at the start (mount at its start)
  std::vector<double> errors_after;   // per used sample, m, fitted; NaN where the fitted limb fails
  ResidualStats before;
  ResidualStats after;
  double reciprocal_condition = 0.0;  // of the column-normalised Jacobian at the solution
  int iterations = 0;
  double seconds = 0.0;
  std::string termination;  // Ceres' message
};

// A refusal: the data cannot give the asked-for fit (too few samples, invalid values, too many failed solves,
// parameters not determined). The message says which and why.
class CalibrationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Checks the samples (count, finite values, tensions in [0, max_tension], tips within reach; with tendon_friction
// fitted, a release) and the options, fits, and checks identifiability. With friction (replaysInTimeOrder) the
// samples are in time order from rest; a hold the start limb does not solve is still commanded in every replay. The
// mount starts at the rigid alignment (Umeyama, no scale) of the start limb's tips onto the measured ones. Throws
// CalibrationError for a refusal, std::invalid_argument for invalid options.
CalibrationResult calibrate(const LimbFile& start, const std::vector<Sample>& samples,
                            const CalibrationOptions& options);

// The mount as a URDF origin: xyz and roll-pitch-yaw (fixed axes x, y, z: R = Rz(yaw) Ry(pitch) Rx(roll)).
struct UrdfOrigin {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
};
UrdfOrigin toUrdfOrigin(const Eigen::Isometry3d& pose);
// `<origin xyz="..." rpy="..."/>` with 17 significant digits.
std::string formatUrdfOrigin(const UrdfOrigin& origin);

}  // namespace calibration
}  // namespace kt_cosserat_sim
