#include "kt_cosserat_sim/calibration.hpp"

#include "kt_cosserat_sim/model_flags.hpp"

#include "kt_common/quantile.hpp"
#include "kt_cosserat_sim/forward_solver.hpp"

#include <ceres/ceres.h>
#include <Eigen/SVD>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <iomanip>
#include <memory>
#include <sstream>
#include <thread>

namespace kt_cosserat_sim {
namespace calibration {
namespace {

constexpr double kMillimetresPerMetre = 1000.0;  // residuals are in mm: a cost of O(1) at the noise level
// Bounds of the scaled variables of the model parameters (x = v / v0): E and the density within [0.1, 10] and
// [0.5, 2] of the start; the offsets from 0.1 of the start up to 0.98 of the section's radius (validate() requires
// them strictly inside it).
constexpr double kYoungsLower = 0.1, kYoungsUpper = 10.0;
constexpr double kDensityLower = 0.5, kDensityUpper = 2.0;
constexpr double kOffsetLower = 0.1, kOffsetRadiusShare = 0.98;
// The friction coefficient's range, the limb model's (validate()).
constexpr double kFrictionLower = 0.0, kFrictionUpper = 1.0;
// The mount may move by up to two limb lengths and turn by up to 1 rad about each axis from its start.
constexpr double kMountTranslationRange = 2.0;  // limb lengths
constexpr double kMountRotationRange = 1.0;     // rad
// Tips beyond this many limb lengths from the base (or, with the mount fitted, from the tips' centroid) cannot be
// the limb's: a wrong unit (mm) or a wrong frame.
constexpr double kMaxTipReach = 1.5;
constexpr double kMaxTipSpread = 2.0;

// v = start + scale (x - 1) of the scaled variable x.
struct ModelEntry {
  Parameter parameter;
  std::string key;
  double start;  // v0, SI
  double scale;  // s: v0, or 1 for mu
  double lower;  // bounds of v, SI
  double upper;

  double value(double x) const { return start + scale * (x - 1.0); }
  double variable(double v) const { return 1.0 + (v - start) / scale; }
};

// The fitted subset: which scaled variable is which parameter, and how a point of the variables becomes a limb.
class ParameterMap {
 public:
  ParameterMap(const LimbFile& start, const std::vector<Parameter>& fit) : start_(start) {
    const LimbGeometry& g = start.model.geometry;
    for (Parameter p : fit) {
      switch (p) {
        case Parameter::kYoungsModulus: {
          const double E = start.model.material.youngs_modulus;
          model_.push_back({p, "material/youngs_modulus", E, E, kYoungsLower * E, kYoungsUpper * E});
          break;
        }
        case Parameter::kTendonOffsetBase:
          addOffset(p, "geometry/tendon_offset_base", g.tendon_offset_base, 0.5 * g.base_diameter);
          break;
        case Parameter::kTendonOffsetTip:
          addOffset(p, "geometry/tendon_offset_tip", g.tendon_offset_tip, 0.5 * g.tip_diameter);
          break;
        case Parameter::kDensity: {
          const double rho = start.model.material.density;
          model_.push_back({p, "material/density", rho, rho, kDensityLower * rho, kDensityUpper * rho});
          break;
        }
        case Parameter::kTendonFriction:
          model_.push_back({p, "tendon_friction", start.model.tendon_friction, 1.0, kFrictionLower, kFrictionUpper});
          break;
        case Parameter::kMount: mount_ = true; break;
      }
    }
  }

  const std::vector<ModelEntry>& model() const { return model_; }
  bool hasMount() const { return mount_; }
  double length() const { return start_.model.geometry.length; }

  LimbFile limb(const double* x) const {
    LimbFile limb = start_;
    for (std::size_t k = 0; k < model_.size(); ++k) value(limb.model, model_[k].parameter) = model_[k].value(x[k]);
    return limb;
  }

  // x = 1 + (t - t0) / L for the translation, x = 1 + delta for the rotation R = R0 exp([delta]x).
  Eigen::Isometry3d mount(const Eigen::Isometry3d& start, const double* x) const {
    const Eigen::Vector3d t =
        start.translation() + length() * (Eigen::Vector3d(x[0], x[1], x[2]) - Eigen::Vector3d::Ones());
    const Eigen::Vector3d delta = Eigen::Vector3d(x[3], x[4], x[5]) - Eigen::Vector3d::Ones();
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation() = t;
    pose.linear() = start.linear() * rotation(delta);
    return pose;
  }

  static Eigen::Matrix3d rotation(const Eigen::Vector3d& delta) {
    const double angle = delta.norm();
    if (angle == 0.0) return Eigen::Matrix3d::Identity();
    return Eigen::AngleAxisd(angle, delta / angle).toRotationMatrix();
  }

 private:
  void addOffset(Parameter p, const char* key, double start, double radius) {
    if (!(start > 0.0)) {
      throw CalibrationError(std::string(key) +
                             " is 0 in the start limb: it cannot be fitted (it is scaled by its "
                             "start value); start from a positive offset");
    }
    // A start beyond 0.98 of the radius (valid, if unusual) stays inside the bounds.
    model_.push_back({p, key, start, start, kOffsetLower * start, std::max(kOffsetRadiusShare * radius, start)});
  }

  static double& value(LimbModel& model, Parameter p) {
    switch (p) {
      case Parameter::kYoungsModulus: return model.material.youngs_modulus;
      case Parameter::kTendonOffsetBase: return model.geometry.tendon_offset_base;
      case Parameter::kTendonOffsetTip: return model.geometry.tendon_offset_tip;
      case Parameter::kDensity: return model.material.density;
      case Parameter::kTendonFriction: return model.tendon_friction;
      case Parameter::kMount: break;
    }
    throw std::logic_error("the mount is not a model parameter");
  }

  LimbFile start_;
  std::vector<ModelEntry> model_;
  bool mount_ = false;
};

// The tip p(L) in limb_base of a cold solve (every evaluation from the straight rod: the result depends on the
// parameters only, not on the order of evaluation, which the central differences and the threads need).
std::optional<Eigen::Vector3d> solveTip(const LimbFile& limb, const Tensions& tensions, std::string* message) {
  try {
    const std::unique_ptr<ForwardSolver> solver = makeForwardSolver(limb.model, limb.solver, limb.solver_kind);
    const RodSolution solution = solver->solve(tensions);
    if (solution.converged) return solution.tipPosition();
    if (message) *message = solution.message.empty() ? toString(solution.status) : solution.message;
  } catch (const std::invalid_argument& e) {
    if (message) *message = e.what();
  }
  return std::nullopt;
}

// e = R p(L) + t - q, in mm. Parameter blocks: the model's scaled variables (when any are fitted), then the mount's.
class TipResidual {
 public:
  TipResidual(const ParameterMap& map, const Eigen::Isometry3d& mount_start, const Sample& sample)
      : map_(map), mount_start_(mount_start), sample_(sample) {}

  bool operator()(double const* const* x, double* residual) const {
    const std::size_t n = map_.model().size();
    const double* model_x = n > 0 ? x[0] : nullptr;
    // The rod depends on the model block only: the mount's central differences (12 evaluations) reuse it.
    if (!tip_ || !std::equal(model_x, model_x + n, last_model_x_.begin())) {
      tip_ = solveTip(map_.limb(model_x), sample_.tensions, nullptr);
      last_model_x_.assign(model_x, model_x + n);
    }
    if (!tip_) return false;
    Eigen::Vector3d predicted = *tip_;
    if (map_.hasMount()) predicted = map_.mount(mount_start_, x[n > 0 ? 1 : 0]) * predicted;
    Eigen::Vector3d::Map(residual) = kMillimetresPerMetre * (predicted - sample_.tip);
    return true;
  }

 private:
  const ParameterMap& map_;
  Eigen::Isometry3d mount_start_;
  Sample sample_;
  mutable std::vector<double> last_model_x_;
  mutable std::optional<Eigen::Vector3d> tip_;
};

using Tips = std::vector<std::optional<Eigen::Vector3d>>;

// The tips p(L) in limb_base of the samples commanded in order from rest through one solver, as the limb went
// through them: each solve warm-starts from the previous one and carries its friction state (a failed solve leaves
// both as they were and gives no tip). Deterministic for the parameters, so the differences see the parameters only.
// `messages`, when given, gets each failure's reason.
Tips replayTips(const LimbFile& limb, const std::vector<Sample>& samples, std::vector<std::string>* messages) {
  Tips tips(samples.size());
  if (messages) messages->assign(samples.size(), std::string());
  std::unique_ptr<ForwardSolver> solver;
  try {
    solver = makeForwardSolver(limb.model, limb.solver, limb.solver_kind);
  } catch (const std::invalid_argument& e) {
    if (messages) messages->assign(samples.size(), e.what());
    return tips;
  }
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const RodSolution solution = solver->solve(samples[k].tensions);
    if (solution.converged) {
      tips[k] = solution.tipPosition();
    } else if (messages) {
      (*messages)[k] = solution.message.empty() ? toString(solution.status) : solution.message;
    }
  }
  return tips;
}

// All residuals of a fit with friction, e_k = R p_k(L) + t - q_k in mm for the used samples, by one replay
// (replayTips) of every sample; parameter blocks as TipResidual's. The Jacobian is its own finite differences: one
// replay per side of each model variable, central with the step of kRelativeStep |x| (at least kRelativeStep), one-
// sided where a side would leave the variable's bounds (mu = 0 is a valid start and a valid answer; the solver
// refuses mu < 0); the replays of a Jacobian run on `threads` threads. The mount's columns reuse the replayed tips.
class ReplayCost : public ceres::CostFunction {
 public:
  ReplayCost(const ParameterMap& map, const Eigen::Isometry3d& mount_start, const std::vector<Sample>& samples,
             const std::vector<std::size_t>& used, int threads)
      : map_(map), mount_start_(mount_start), samples_(samples), used_(used), threads_(threads) {
    for (const ModelEntry& e : map.model()) {
      lower_.push_back(e.variable(e.lower));
      upper_.push_back(e.variable(e.upper));
    }
    if (!lower_.empty()) mutable_parameter_block_sizes()->push_back(static_cast<int>(lower_.size()));
    if (map.hasMount()) mutable_parameter_block_sizes()->push_back(6);
    set_num_residuals(static_cast<int>(3 * used.size()));
  }

  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    const std::size_t n = lower_.size();
    const std::vector<double> model_x = n > 0 ? std::vector<double>(x[0], x[0] + n) : std::vector<double>();
    const double* mount_x = map_.hasMount() ? x[n > 0 ? 1 : 0] : nullptr;
    // Ceres evaluates the Jacobian at the point whose residuals it has just evaluated: that replay is kept.
    if (!evaluated_ || model_x != last_model_x_) {
      last_tips_ = replay(model_x);
      last_model_x_ = model_x;
      evaluated_ = true;
    }
    if (!last_tips_) return false;
    predict(*last_tips_, mount_x, residuals);
    if (jacobians == nullptr) return true;
    const int rows = num_residuals();
    Eigen::VectorXd plus(rows), minus(rows);
    if (n > 0 && jacobians[0] != nullptr) {
      std::vector<std::vector<double>> points;
      std::vector<double> steps;
      for (std::size_t k = 0; k < n; ++k) {
        const double h = kRelativeStep * std::max(1.0, std::abs(model_x[k]));
        std::vector<double> hi = model_x, lo = model_x;
        hi[k] = model_x[k] + h <= upper_[k] ? model_x[k] + h : model_x[k];
        lo[k] = model_x[k] - h >= lower_[k] ? model_x[k] - h : model_x[k];
        steps.push_back(hi[k] - lo[k]);
        points.push_back(hi);
        points.push_back(lo);
      }
      const std::vector<std::optional<Tips>> sides = replayAll(points, model_x);
      for (std::size_t k = 0; k < n; ++k) {
        const std::optional<Tips>& hi = sides[2 * k];
        const std::optional<Tips>& lo = sides[2 * k + 1];
        if (!(hi && lo && steps[k] > 0.0)) return false;
        predict(*hi, mount_x, plus.data());
        predict(*lo, mount_x, minus.data());
        for (int r = 0; r < rows; ++r) jacobians[0][r * n + k] = (plus(r) - minus(r)) / steps[k];
      }
    }
    if (mount_x != nullptr && jacobians[n > 0 ? 1 : 0] != nullptr) {
      double* J = jacobians[n > 0 ? 1 : 0];
      for (int k = 0; k < 6; ++k) {
        const double h = kRelativeStep * std::max(1.0, std::abs(mount_x[k]));
        double moved[6];
        std::copy(mount_x, mount_x + 6, moved);
        moved[k] = mount_x[k] + h;
        predict(*last_tips_, moved, plus.data());
        moved[k] = mount_x[k] - h;
        predict(*last_tips_, moved, minus.data());
        for (int r = 0; r < rows; ++r) J[r * 6 + k] = (plus(r) - minus(r)) / (2.0 * h);
      }
    }
    return true;
  }

 private:
  // The replay at a point of the model variables; nothing when a used sample fails there.
  std::optional<Tips> replay(const std::vector<double>& model_x) const {
    Tips tips = replayTips(map_.limb(model_x.data()), samples_, nullptr);
    for (std::size_t k : used_) {
      if (!tips[k]) return std::nullopt;
    }
    return tips;
  }

  // The replays of `points`, on up to threads_ threads; a point equal to `here` (a one-sided difference) reuses the
  // replay kept there.
  std::vector<std::optional<Tips>> replayAll(const std::vector<std::vector<double>>& points,
                                             const std::vector<double>& here) const {
    std::vector<std::optional<Tips>> results(points.size());
    std::vector<std::exception_ptr> errors(points.size());
    const auto work = [&](std::size_t first, std::size_t stride) {
      for (std::size_t j = first; j < points.size(); j += stride) {
        try {
          results[j] = points[j] == here ? last_tips_ : replay(points[j]);
        } catch (...) {
          errors[j] = std::current_exception();
        }
      }
    };
    const std::size_t threads = std::min<std::size_t>(static_cast<std::size_t>(threads_), points.size());
    std::vector<std::thread> pool;
    for (std::size_t t = 1; t < threads; ++t) pool.emplace_back(work, t, threads);
    work(0, std::max<std::size_t>(threads, 1));
    for (std::thread& thread : pool) thread.join();
    for (const std::exception_ptr& error : errors) {
      if (error) std::rethrow_exception(error);
    }
    return results;
  }

  void predict(const Tips& tips, const double* mount_x, double* residuals) const {
    const Eigen::Isometry3d mount =
        mount_x != nullptr ? map_.mount(mount_start_, mount_x) : Eigen::Isometry3d::Identity();
    for (std::size_t i = 0; i < used_.size(); ++i) {
      const std::size_t k = used_[i];
      Eigen::Vector3d::Map(residuals + 3 * i) = kMillimetresPerMetre * (mount * *tips[k] - samples_[k].tip);
    }
  }

  const ParameterMap& map_;
  Eigen::Isometry3d mount_start_;
  const std::vector<Sample>& samples_;
  std::vector<std::size_t> used_;
  int threads_;
  std::vector<double> lower_, upper_;  // bounds of the model variables
  mutable bool evaluated_ = false;
  mutable std::vector<double> last_model_x_;
  mutable std::optional<Tips> last_tips_;
};

// Forwards to a cost function and keeps |e| of each sample of the last evaluation with a Jacobian (three residuals a
// sample): Ceres evaluates the Jacobian at each accepted point, so at the end of an iteration these are the current
// tip errors (the progress line needs them without solving the samples again).
class RecordingCost : public ceres::CostFunction {
 public:
  RecordingCost(std::unique_ptr<ceres::CostFunction> cost, double* errors_mm)
      : cost_(std::move(cost)), errors_(errors_mm) {
    *mutable_parameter_block_sizes() = cost_->parameter_block_sizes();
    set_num_residuals(cost_->num_residuals());
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const bool ok = cost_->Evaluate(parameters, residuals, jacobians);
    if (ok && jacobians != nullptr) {
      for (int i = 0; i < num_residuals() / 3; ++i) errors_[i] = Eigen::Vector3d::Map(residuals + 3 * i).norm();
    }
    return ok;
  }

 private:
  std::unique_ptr<ceres::CostFunction> cost_;
  double* errors_;
};

class ProgressCallback : public ceres::IterationCallback {
 public:
  ProgressCallback(const std::vector<double>& errors_mm, std::function<void(const Progress&)> report)
      : errors_(errors_mm), report_(std::move(report)) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    double sum = 0.0;
    for (double e : errors_) sum += e;
    Progress progress;
    progress.iteration = summary.iteration;
    progress.cost = summary.cost;
    progress.mean_tip_error = sum / static_cast<double>(errors_.size()) / kMillimetresPerMetre;
    progress.seconds = summary.cumulative_time_in_seconds;
    report_(progress);
    return ceres::SOLVER_CONTINUE;
  }

 private:
  const std::vector<double>& errors_;
  std::function<void(const Progress&)> report_;
};

std::unique_ptr<ceres::LossFunction> makeLoss(const Loss& loss) {
  const double a = loss.scale * kMillimetresPerMetre;
  switch (loss.kind) {
    case LossKind::kSquared: return nullptr;
    case LossKind::kHuber: return std::make_unique<ceres::HuberLoss>(a);
    case LossKind::kCauchy: return std::make_unique<ceres::CauchyLoss>(a);
  }
  return nullptr;
}

// What to record so that the data determine tendon_friction, for its refusals.
const char* const kFrictionRecordingHint =
    "record the holds in time order from rest with tendons pulled up and released again (e.g. cycles 0 -> 6 -> 0 N "
    "of each tendon, or a random walk of the tensions): friction shows as the gap between the tip reached by pulling "
    "a tendon to a tension and by releasing it to the same tension";

// Without a release mu only lowers the tension along a pulled tendon, which a softer limb or smaller offsets also do.
void checkRelease(const std::vector<Sample>& samples) {
  Tensions highest = Tensions::Zero();
  for (const Sample& s : samples) {
    if (((highest - s.tensions).array() >= kMinFrictionRelease).any()) return;
    highest = highest.cwiseMax(s.tensions);
  }
  std::ostringstream out;
  out << "the data cannot determine tendon_friction: no tendon is released (no tension falls " << kMinFrictionRelease
      << " N or more below a value it had at an earlier sample), so there is no hysteresis to see; "
      << kFrictionRecordingHint;
  throw CalibrationError(out.str());
}

void checkSamples(const LimbFile& start, const std::vector<Sample>& samples, const CalibrationOptions& options) {
  const int unknowns = scalarCount(options.fit);
  const std::size_t needed = static_cast<std::size_t>(kSamplesPerParameter * unknowns);
  const auto measured = static_cast<std::size_t>(
      std::count_if(samples.begin(), samples.end(), [](const Sample& s) { return s.has_tip; }));
  if (measured < needed) {
    std::ostringstream out;
    out << "too few samples: " << measured << " for " << unknowns << " unknown" << (unknowns == 1 ? "" : "s")
        << " (at least " << kSamplesPerParameter << " per unknown, " << needed << "; the mount counts 6)";
    throw CalibrationError(out.str());
  }
  if (samples.size() > kMaxSamples) {
    throw CalibrationError("too many samples: " + std::to_string(samples.size()) + " (at most " +
                           std::to_string(kMaxSamples) + ")");
  }
  const double L = start.model.geometry.length;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Sample& s : samples) {
    if (auto problem = validateTensions(s.tensions, start.model.max_tension)) {
      throw CalibrationError(s.where + ": " + *problem);
    }
    if (!s.has_tip) continue;
    if (!s.tip.allFinite()) throw CalibrationError(s.where + ": the tip is not finite");
    centroid += s.tip;
  }
  centroid /= static_cast<double>(measured);
  const bool mount = std::count(options.fit.begin(), options.fit.end(), Parameter::kMount) > 0;
  const Eigen::Vector3d origin = mount ? centroid : Eigen::Vector3d::Zero();
  const double reach = (mount ? kMaxTipSpread : kMaxTipReach) * L;
  for (const Sample& s : samples) {
    const double distance = (s.tip - origin).norm();
    if (s.has_tip && distance > reach) {
      std::ostringstream out;
      out << s.where << ": the tip is " << distance << " m from "
          << (mount ? "the tips' centroid" : "the base (limb_base; fit the mount for another frame)") << ", more than "
          << reach << " m for a limb of " << L << " m: tips must be in metres";
      throw CalibrationError(out.str());
    }
  }
  if (std::count(options.fit.begin(), options.fit.end(), Parameter::kTendonFriction) > 0) {
    if (start.solver_kind == SolverKind::kShooting) {
      throw CalibrationError(
          "tendon_friction cannot be fitted with solver/method shooting (frictionless tendons only): use two_stage");
    }
    checkRelease(samples);
  }
}

// The names of the scaled variables, in the order of the Jacobian's columns.
std::vector<std::string> variableNames(const ParameterMap& map) {
  std::vector<std::string> names;
  for (const ModelEntry& e : map.model()) names.push_back(toString(e.parameter));
  if (map.hasMount()) {
    for (const char* n : {"mount x", "mount y", "mount z", "mount rotation x", "mount rotation y", "mount rotation z"})
      names.emplace_back(n);
  }
  return names;
}

// Refuses when the column-normalised Jacobian is (nearly) rank-deficient, naming the parameters of the direction the
// data do not see. Returns the reciprocal condition number.
double checkIdentifiable(const Eigen::MatrixXd& J, const std::vector<std::string>& names) {
  Eigen::MatrixXd normalised = J;
  Eigen::VectorXd norms(J.cols());
  for (Eigen::Index c = 0; c < J.cols(); ++c) {
    norms(c) = J.col(c).norm();
    if (!(norms(c) > 0.0)) {
      const std::string& name = names[static_cast<std::size_t>(c)];
      throw CalibrationError(
          "the data do not determine " + name + ": the tips do not change with it" +
          (name == toString(Parameter::kTendonFriction) ? std::string("; ") + kFrictionRecordingHint : std::string()));
    }
    normalised.col(c) /= norms(c);
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(normalised, Eigen::ComputeThinV);
  const Eigen::VectorXd& sigma = svd.singularValues();
  const double rcond = sigma(sigma.size() - 1) / sigma(0);
  if (rcond >= kMinReciprocalCondition) return rcond;
  // The direction the tips barely see, back in the scaled variables (relative changes of the values), largest 1.
  Eigen::VectorXd direction = svd.matrixV().col(sigma.size() - 1).cwiseQuotient(norms);
  direction /= direction.cwiseAbs().maxCoeff();
  std::ostringstream out;
  out << "the data do not determine these parameters separately: the Jacobian's reciprocal condition number is "
      << std::setprecision(3) << rcond << " (at least " << kMinReciprocalCondition
      << " needed); the tips barely change when the values change together in the proportions";
  bool friction = false;
  for (Eigen::Index c = 0; c < direction.size(); ++c) {
    if (std::abs(direction(c)) < 0.01) continue;
    const std::string& name = names[static_cast<std::size_t>(c)];
    out << " " << std::showpos << std::setprecision(2) << direction(c) << std::noshowpos << " " << name;
    friction = friction || name == toString(Parameter::kTendonFriction);
  }
  const bool mount = std::find(names.begin(), names.end(), "mount x") != names.end();
  out << " (relative changes" << (mount ? "; the mount's translation in limb lengths, its rotation in rad" : "")
      << (friction ? "; tendon_friction in absolute change of mu" : "")
      << "); fit fewer of them or add samples that tell them apart";
  if (friction) out << "; for tendon_friction " << kFrictionRecordingHint;
  throw CalibrationError(out.str());
}

Eigen::MatrixXd denseJacobian(const ceres::CRSMatrix& crs) {
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r) {
    for (int k = crs.rows[static_cast<std::size_t>(r)]; k < crs.rows[static_cast<std::size_t>(r) + 1]; ++k) {
      J(r, crs.cols[static_cast<std::size_t>(k)]) = crs.values[static_cast<std::size_t>(k)];
    }
  }
  return J;
}

}  // namespace

const char* toString(Parameter parameter) {
  switch (parameter) {
    case Parameter::kYoungsModulus: return "youngs_modulus";
    case Parameter::kTendonOffsetBase: return "tendon_offset_base";
    case Parameter::kTendonOffsetTip: return "tendon_offset_tip";
    case Parameter::kDensity: return "density";
    case Parameter::kTendonFriction: return "tendon_friction";
    case Parameter::kMount: return "mount";
  }
  return "?";
}

std::vector<Parameter> parseFitList(const std::string& text) {
  const Parameter all[] = {Parameter::kYoungsModulus, Parameter::kTendonOffsetBase, Parameter::kTendonOffsetTip,
                           Parameter::kDensity,       Parameter::kTendonFriction,   Parameter::kMount};
  std::vector<Parameter> fit;
  std::stringstream in(text);
  std::string name;
  while (std::getline(in, name, ',')) {
    const auto known = std::find_if(std::begin(all), std::end(all), [&](Parameter p) { return name == toString(p); });
    if (known == std::end(all)) {
      throw std::invalid_argument(
          "unknown parameter '" + name +
          "' (youngs_modulus, tendon_offset_base, tendon_offset_tip, density, tendon_friction, mount)");
    }
    if (std::find(fit.begin(), fit.end(), *known) != fit.end()) {
      throw std::invalid_argument("parameter '" + name + "' given twice");
    }
    fit.push_back(*known);
  }
  if (fit.empty() || (!text.empty() && text.back() == ',')) {
    throw std::invalid_argument("the fit list '" + text + "' must name parameters separated by commas");
  }
  return fit;
}

int scalarCount(const std::vector<Parameter>& fit) {
  int count = 0;
  for (Parameter p : fit) count += p == Parameter::kMount ? 6 : 1;
  return count;
}

bool replaysInTimeOrder(const LimbFile& start, const std::vector<Parameter>& fit) {
  return start.model.tendon_friction > 0.0 || std::count(fit.begin(), fit.end(), Parameter::kTendonFriction) > 0;
}

Loss parseLoss(const std::string& text) {
  if (text == "squared") return {};
  const auto colon = text.find(':');
  const std::string kind = text.substr(0, colon);
  Loss loss;
  if (kind == "huber") {
    loss.kind = LossKind::kHuber;
  } else if (kind == "cauchy") {
    loss.kind = LossKind::kCauchy;
  } else {
    throw std::invalid_argument("unknown loss '" + text + "' (squared, huber:A or cauchy:A with A in metres)");
  }
  const std::string scale = colon == std::string::npos ? std::string() : text.substr(colon + 1);
  const std::optional<double> value = kt_common::parseFiniteDouble(scale);
  if (!value || *value <= 0.0) {
    throw std::invalid_argument("loss '" + text + "': the scale after ':' must be a positive number of metres");
  }
  loss.scale = *value;
  return loss;
}

std::optional<std::string> validate(const CalibrationOptions& options) {
  if (options.fit.empty()) return std::string("nothing to fit");
  for (std::size_t i = 0; i < options.fit.size(); ++i) {
    if (std::count(options.fit.begin(), options.fit.end(), options.fit[i]) > 1) {
      return std::string("parameter ") + toString(options.fit[i]) + " given twice";
    }
  }
  if (options.threads < 1 || options.threads > 256) return std::string("threads must be in [1, 256]");
  if (options.max_iterations < 1) return std::string("max_iterations must be at least 1");
  if (!(options.max_failed_fraction >= 0.0 && options.max_failed_fraction <= 1.0)) {
    return std::string("max_failed_fraction must be in [0, 1]");
  }
  if (options.loss.kind != LossKind::kSquared && !(std::isfinite(options.loss.scale) && options.loss.scale > 0.0)) {
    return std::string("the robust loss needs a positive, finite scale");
  }
  return std::nullopt;
}

ResidualStats residualStats(const std::vector<double>& errors) {
  std::vector<double> finite;
  for (double e : errors) {
    if (std::isfinite(e)) finite.push_back(e);
  }
  ResidualStats stats;
  stats.count = finite.size();
  if (finite.empty()) return stats;
  for (double e : finite) stats.mean += e;
  stats.mean /= static_cast<double>(finite.size());
  stats.p95 = kt_common::quantile(finite, 0.95);
  stats.max = *std::max_element(finite.begin(), finite.end());
  return stats;
}

namespace {

// The start limb's tips of the measured samples (independent solves, or one replay in time order with friction),
// which samples they leave in the fit and which are dropped (the start limb cannot solve them), refused when too
// many are dropped.
struct StartTips {
  std::vector<std::size_t> used, dropped;
  std::vector<Eigen::Vector3d> tips;  // of the used samples
};

StartTips solveStartTips(const LimbFile& start, const std::vector<Sample>& samples, const CalibrationOptions& options,
                         bool in_time_order) {
  StartTips out;
  std::vector<std::string> messages;
  const Tips replayed = in_time_order ? replayTips(start, samples, &messages) : Tips();
  std::size_t measured = 0;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    if (!samples[k].has_tip) continue;
    ++measured;
    std::string message;
    const std::optional<Eigen::Vector3d> tip =
        in_time_order ? replayed[k] : solveTip(start, samples[k].tensions, &message);
    if (tip) {
      out.used.push_back(k);
      out.tips.push_back(*tip);
    } else {
      out.dropped.push_back(k);
      if (in_time_order) message = messages[k];
      if (options.warning) options.warning(samples[k].where + ": the start limb does not solve it (" + message + ")");
    }
  }
  const double failed = static_cast<double>(out.dropped.size()) / static_cast<double>(measured);
  if (failed > options.max_failed_fraction) {
    std::ostringstream message;
    message << "the start limb does not solve " << out.dropped.size() << " of " << measured
            << " samples, more than the share " << options.max_failed_fraction << " that may be dropped";
    throw CalibrationError(message.str());
  }
  if (out.used.size() < static_cast<std::size_t>(kSamplesPerParameter * scalarCount(options.fit))) {
    throw CalibrationError("too few samples left after dropping those the start limb does not solve");
  }
  return out;
}

// The mount's start: the rigid alignment (Umeyama without scale) of the start tips onto the measured ones; the
// identity when the mount is not fitted.
Eigen::Isometry3d startMount(const ParameterMap& map, const StartTips& start, const std::vector<Sample>& samples) {
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();
  if (!map.hasMount()) return mount;
  Eigen::Matrix3Xd from(3, static_cast<Eigen::Index>(start.used.size()));
  Eigen::Matrix3Xd to(3, from.cols());
  for (std::size_t i = 0; i < start.used.size(); ++i) {
    from.col(static_cast<Eigen::Index>(i)) = start.tips[i];
    to.col(static_cast<Eigen::Index>(i)) = samples[start.used[i]].tip;
  }
  mount.matrix() = Eigen::umeyama(from, to, false);
  return mount;
}

ceres::Problem::Options problemOptions() {
  ceres::Problem::Options options;
  options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;  // `loss` is FitProblem's
  return options;
}

// The problem: scaled variables at 1, bounds, one residual block per used sample (all in one with friction). Its
// residual blocks point into its own members: it is neither copied nor moved.
class FitProblem {
 public:
  FitProblem(const ParameterMap& map, const Eigen::Isometry3d& mount_start, const std::vector<Sample>& samples,
             const std::vector<std::size_t>& used, const CalibrationOptions& options, bool in_time_order)
      : model_x(map.model().size(), 1.0),
        mount_x(map.hasMount() ? 6 : 0, 1.0),
        loss(makeLoss(options.loss)),
        current_errors_mm(used.size(), 0.0) {
    if (!model_x.empty()) blocks.push_back(model_x.data());
    if (!mount_x.empty()) blocks.push_back(mount_x.data());
    if (in_time_order) {
      auto cost = std::make_unique<ReplayCost>(map, mount_start, samples, used, options.threads);
      problem.AddResidualBlock(new RecordingCost(std::move(cost), current_errors_mm.data()), nullptr, blocks);
    }
    ceres::NumericDiffOptions diff_options;
    diff_options.relative_step_size = kRelativeStep;
    for (std::size_t i = 0; !in_time_order && i < used.size(); ++i) {
      auto cost = std::make_unique<ceres::DynamicNumericDiffCostFunction<TipResidual, ceres::CENTRAL>>(
          new TipResidual(map, mount_start, samples[used[i]]), ceres::TAKE_OWNERSHIP, diff_options);
      if (!model_x.empty()) cost->AddParameterBlock(static_cast<int>(model_x.size()));
      if (!mount_x.empty()) cost->AddParameterBlock(6);
      cost->SetNumResiduals(3);
      problem.AddResidualBlock(new RecordingCost(std::move(cost), &current_errors_mm[i]), loss.get(), blocks);
    }
    setBounds(map);
  }
  FitProblem(const FitProblem&) = delete;
  FitProblem& operator=(const FitProblem&) = delete;

  std::vector<double> model_x, mount_x;
  std::vector<double*> blocks;
  std::unique_ptr<ceres::LossFunction> loss;  // declared before `problem`, which uses it until destroyed
  std::vector<double> current_errors_mm;      // |e| of each used sample at the current point (RecordingCost)
  ceres::Problem problem{problemOptions()};

 private:
  void setBounds(const ParameterMap& map) {
    for (std::size_t k = 0; k < map.model().size(); ++k) {
      const ModelEntry& e = map.model()[k];
      problem.SetParameterLowerBound(model_x.data(), static_cast<int>(k), e.variable(e.lower));
      problem.SetParameterUpperBound(model_x.data(), static_cast<int>(k), e.variable(e.upper));
    }
    for (int k = 0; k < static_cast<int>(mount_x.size()); ++k) {
      const double range = k < 3 ? kMountTranslationRange : kMountRotationRange;
      problem.SetParameterLowerBound(mount_x.data(), k, 1.0 - range);
      problem.SetParameterUpperBound(mount_x.data(), k, 1.0 + range);
    }
  }
};

// Levenberg-Marquardt on the problem, reporting each iteration to options.progress; refuses an unusable solution.
ceres::Solver::Summary solve(FitProblem& fit, const CalibrationOptions& options, CalibrationResult& result) {
  ceres::Solver::Options solver_options;
  solver_options.minimizer_type = ceres::TRUST_REGION;
  solver_options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.num_threads = options.threads;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.logging_type = ceres::SILENT;
  std::unique_ptr<ProgressCallback> callback;
  if (options.progress) {
    callback = std::make_unique<ProgressCallback>(fit.current_errors_mm, options.progress);
    solver_options.callbacks.push_back(callback.get());
  }
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &fit.problem, &summary);
  result.iterations = static_cast<int>(summary.iterations.size()) - 1;
  result.termination = summary.message;
  if (!summary.IsSolutionUsable()) throw CalibrationError("the fit failed: " + summary.message);
  return summary;
}

// Residuals and Jacobian at the solution, without the loss: the tip errors and the identifiability check.
void checkSolution(FitProblem& fit, const ParameterMap& map, const CalibrationOptions& options,
                   CalibrationResult& result) {
  ceres::Problem::EvaluateOptions evaluate_options;
  evaluate_options.apply_loss_function = false;
  evaluate_options.num_threads = options.threads;
  std::vector<double> residuals;
  ceres::CRSMatrix crs;
  if (!fit.problem.Evaluate(evaluate_options, nullptr, &residuals, nullptr, &crs)) {
    throw CalibrationError("the fitted limb does not solve every sample");
  }
  for (std::size_t i = 0; i < result.used.size(); ++i) {
    result.errors_after.push_back(Eigen::Vector3d::Map(&residuals[3 * i]).norm() / kMillimetresPerMetre);
  }
  result.after = residualStats(result.errors_after);
  result.reciprocal_condition = checkIdentifiable(denseJacobian(crs), variableNames(map));
}

// Covariance of the scaled variables, times the residual variance s^2 = 2 cost / (3N - P) (mm^2).
Eigen::MatrixXd covariance(FitProblem& fit, const ceres::Solver::Summary& summary, const CalibrationOptions& options,
                           std::size_t used) {
  ceres::Covariance::Options covariance_options;
  covariance_options.algorithm_type = ceres::DENSE_SVD;
  covariance_options.num_threads = options.threads;
  ceres::Covariance covariance(covariance_options);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (std::size_t a = 0; a < fit.blocks.size(); ++a) {
    for (std::size_t b = a; b < fit.blocks.size(); ++b) {
      pairs.emplace_back(fit.blocks[a], fit.blocks[b]);  // (b, a) is a duplicate
    }
  }
  const int unknowns = scalarCount(options.fit);
  const std::vector<const double*> const_blocks(fit.blocks.begin(), fit.blocks.end());
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> C_row(unknowns, unknowns);
  if (!covariance.Compute(pairs, &fit.problem) || !covariance.GetCovarianceMatrix(const_blocks, C_row.data())) {
    throw CalibrationError("the covariance of the fitted parameters cannot be computed (rank-deficient Jacobian)");
  }
  const double dof = static_cast<double>(3 * used) - unknowns;
  return C_row * (2.0 * summary.final_cost / std::max(dof, 1.0));
}

// The fitted model parameters with their standard errors (C: the covariance of all scaled variables).
std::vector<FittedValue> modelValues(const ParameterMap& map, const std::vector<double>& model_x,
                                     const Eigen::MatrixXd& C) {
  std::vector<FittedValue> values;
  for (std::size_t k = 0; k < map.model().size(); ++k) {
    const ModelEntry& e = map.model()[k];
    FittedValue v;
    v.key = e.key;
    v.unit = e.parameter == Parameter::kYoungsModulus    ? "Pa"
             : e.parameter == Parameter::kDensity        ? "kg/m^3"
             : e.parameter == Parameter::kTendonFriction ? ""
                                                         : "m";
    v.start = e.start;
    v.value = e.value(model_x[k]);
    v.standard_error = e.scale * std::sqrt(C(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(k)));
    v.lower = e.lower;
    v.upper = e.upper;
    values.push_back(v);
  }
  return values;
}

// The fitted mount's six values (translation in m, rotation in rad from its start) with their standard errors.
std::vector<FittedValue> mountValues(const ParameterMap& map, const Eigen::Isometry3d& mount_start,
                                     const std::vector<double>& mount_x, const Eigen::MatrixXd& C) {
  std::vector<FittedValue> values;
  const Eigen::Index offset = static_cast<Eigen::Index>(map.model().size());
  const char* keys[] = {"mount/x", "mount/y", "mount/z", "mount/rotation_x", "mount/rotation_y", "mount/rotation_z"};
  for (int k = 0; k < 6; ++k) {
    const double scale = k < 3 ? map.length() : 1.0;
    const double range = (k < 3 ? kMountTranslationRange : kMountRotationRange) * scale;
    FittedValue v;
    v.key = keys[k];
    v.unit = k < 3 ? "m" : "rad";
    v.start = k < 3 ? mount_start.translation()(k) : 0.0;
    v.value = v.start + scale * (mount_x[static_cast<std::size_t>(k)] - 1.0);
    v.standard_error = scale * std::sqrt(C(offset + k, offset + k));
    v.lower = v.start - range;
    v.upper = v.start + range;
    values.push_back(v);
  }
  return values;
}

// Marks the values that ended at a bound, with a warning for each.
void flagBounds(std::vector<FittedValue>& values, const CalibrationOptions& options) {
  for (FittedValue& v : values) {
    const double margin = 1e-6 * (v.upper - v.lower);
    v.at_bound = v.value <= v.lower + margin || v.value >= v.upper - margin;
    if (v.at_bound && options.warning) {
      options.warning(v.key + " ended at its bound: the data ask for a value beyond [" + std::to_string(v.lower) +
                      ", " + std::to_string(v.upper) + "] " + v.unit);
    }
  }
}

void checkInputs(const LimbFile& start, const std::vector<Sample>& samples, const CalibrationOptions& options) {
  if (auto problem = validate(options)) throw std::invalid_argument(*problem);
  if (auto problem = validate(start.model)) throw std::invalid_argument("start limb: " + *problem);
  checkSamples(start, samples, options);
  // A robust loss weighs each sample's |e|^2; with friction all samples are one residual block, one rho.
  if (replaysInTimeOrder(start, options.fit) && options.loss.kind != LossKind::kSquared) {
    throw CalibrationError(
        "a robust loss is not available with tendon friction (all samples are one residual block "
        "of the replay); use the squared loss");
  }
}

}  // namespace

CalibrationResult calibrate(const LimbFile& start, const std::vector<Sample>& samples,
                            const CalibrationOptions& options) {
  checkInputs(start, samples, options);
  const ParameterMap map(start, options.fit);
  const auto clock_start = std::chrono::steady_clock::now();
  const bool in_time_order = replaysInTimeOrder(start, options.fit);
  const StartTips start_tips = solveStartTips(start, samples, options, in_time_order);
  CalibrationResult result;
  result.used = start_tips.used;
  result.dropped = start_tips.dropped;
  const Eigen::Isometry3d mount_start = startMount(map, start_tips, samples);
  for (std::size_t i = 0; i < result.used.size(); ++i) {
    result.errors_before.push_back((mount_start * start_tips.tips[i] - samples[result.used[i]].tip).norm());
  }
  result.before = residualStats(result.errors_before);

  FitProblem fit(map, mount_start, samples, result.used, options, in_time_order);
  const ceres::Solver::Summary summary = solve(fit, options, result);
  checkSolution(fit, map, options, result);
  const Eigen::MatrixXd C = covariance(fit, summary, options, result.used.size());

  result.limb = map.limb(fit.model_x.data());
  result.values = modelValues(map, fit.model_x, C);
  if (map.hasMount()) {
    result.mount = map.mount(mount_start, fit.mount_x.data());
    const std::vector<FittedValue> mount = mountValues(map, mount_start, fit.mount_x, C);
    result.values.insert(result.values.end(), mount.begin(), mount.end());
  }
  flagBounds(result.values, options);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  return result;
}

UrdfOrigin toUrdfOrigin(const Eigen::Isometry3d& pose) {
  const Eigen::Matrix3d R = pose.linear();
  UrdfOrigin origin;
  origin.xyz = pose.translation();
  // R = Rz(yaw) Ry(pitch) Rx(roll). Near pitch = +-pi/2 (the hanging mount of urdf/limb.urdf) yaw's entries R(0,0)
  // and R(1,0) are tiny and yaw is inaccurate (exactly there it is arbitrary: atan2(0, 0) = 0); roll is taken from
  // what yaw and pitch leave, which turns the same axis there and absorbs yaw's error.
  origin.rpy.y() = std::atan2(-R(2, 0), std::hypot(R(0, 0), R(1, 0)));
  origin.rpy.z() = std::atan2(R(1, 0), R(0, 0));
  const Eigen::Matrix3d rest = (Eigen::AngleAxisd(origin.rpy.z(), Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(origin.rpy.y(), Eigen::Vector3d::UnitY()))
                                   .toRotationMatrix()
                                   .transpose() *
                               R;
  origin.rpy.x() = std::atan2(rest(2, 1), rest(2, 2));
  return origin;
}

std::string formatUrdfOrigin(const UrdfOrigin& origin) {
  std::ostringstream out;
  out << std::setprecision(17) << "<origin xyz=\"" << origin.xyz.x() << " " << origin.xyz.y() << " " << origin.xyz.z()
      << "\" rpy=\"" << origin.rpy.x() << " " << origin.rpy.y() << " " << origin.rpy.z() << "\"/>";
  return out.str();
}

}  // namespace calibration
}  // namespace kt_cosserat_sim
