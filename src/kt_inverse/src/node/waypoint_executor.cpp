#include "waypoint_executor.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace kt_inverse {
namespace inverse_node {
namespace {

const ExecutorOptions& checked(const ExecutorOptions& o) {
  if (o.steps_per_waypoint < 1) throw std::invalid_argument("steps_per_waypoint must be at least 1");
  if (!(o.tolerance > 0.0)) throw std::invalid_argument("tolerance must be positive");
  if (!(o.max_tension > 0.0)) throw std::invalid_argument("max_tension must be positive");
  if (!(o.command_match_tolerance >= 0.0)) throw std::invalid_argument("command_match_tolerance must be >= 0");
  if (!(o.state_timeout > 0.0)) throw std::invalid_argument("state_timeout must be positive");
  if (o.max_path_poses < 1 || o.max_path_poses > kMaxPathPosesLimit) {
    throw std::invalid_argument("max_path_poses must be in [1, " + std::to_string(kMaxPathPosesLimit) + "]");
  }
  if (o.average_samples < 1 || o.average_samples > 1000) {
    throw std::invalid_argument("average_samples must be in [1, 1000]");
  }
  if (!(o.settle_time >= 0.0) || !std::isfinite(o.settle_time)) {
    throw std::invalid_argument("settle_time must be non-negative and finite");
  }
  return o;
}

}  // namespace

std::optional<std::string> pathProblem(std::size_t poses, std::size_t max_poses) {
  if (poses <= max_poses) return std::nullopt;
  return "the goal_path has " + std::to_string(poses) + " poses, more than max_path_poses " +
         std::to_string(max_poses) + ": refused whole, none queued";
}

std::optional<std::string> goalProblem(const Eigen::Vector3d& target, double max_distance) {
  std::ostringstream out;
  out.precision(6);
  if (!target.allFinite()) {
    out << "goal (" << target.x() << ", " << target.y() << ", " << target.z() << ") m is not finite";
    return out.str();
  }
  // The norm of finite coordinates can overflow to inf; then it is above any max_distance as well.
  const double distance = target.norm();
  if (!(distance <= max_distance)) {
    out << "goal (" << target.x() << ", " << target.y() << ", " << target.z() << ") m is " << distance
        << " m from the base, beyond max_goal_distance " << max_distance << " m";
    return out.str();
  }
  return std::nullopt;
}

WaypointExecutor::WaypointExecutor(std::unique_ptr<TensionPredictor> predictor, const ExecutorOptions& options,
                                   PendingCommands pending, WaypointStarts starts, Clock clock)
    : predictor_(std::move(predictor)),
      options_(checked(options)),
      pending_(std::move(pending)),
      starts_(std::move(starts)),
      clock_(std::move(clock)),
      queue_(options.queue_size) {
  if (!predictor_) throw std::invalid_argument("WaypointExecutor needs a predictor");
  answers_.reserve(static_cast<std::size_t>(options_.average_samples));
  scratch_.reserve(static_cast<std::size_t>(options_.average_samples));
}

std::optional<WaypointExecutor::Result> WaypointExecutor::addWaypoints(std::vector<Waypoint> waypoints,
                                                                       std::int64_t now_ns) {
  if (!latest_) return std::nullopt;
  Result result;
  if (waypoints.empty()) return result;
  if ((result.refused = pathProblem(waypoints.size(), options_.max_path_poses))) return result;
  queued_ += waypoints.size();
  if (const std::optional<std::vector<Waypoint>> dropped = queue_.push(std::move(waypoints))) {
    result.dropped = dropped->size();
    queued_ -= dropped->size();
  }
  if (!active_) startNext(now_ns, result);
  return result;
}

WaypointExecutor::Result WaypointExecutor::onMeasurement(const Measurement& m, std::int64_t now_ns) {
  latest_ = m;
  Result result;
  if (active_) {
    if (m.stamp_ns <= command_ns_) return result;  // still the limb before the last command
    const bool answers = (m.tension - command_tension_).cwiseAbs().maxCoeff() <= options_.command_match_tolerance;
    const bool overdue = static_cast<double>(now_ns - command_ns_) > options_.state_timeout * 1e9;
    if (!answers && !overdue) return result;  // a republished state of the old shape
    if (static_cast<double>(m.stamp_ns - command_ns_) < options_.settle_time * 1e9) return result;  // still moving
    answers_.push_back(m);
    if (answers_.size() < static_cast<std::size_t>(options_.average_samples)) return result;
    // The median of the answers is the measurement of this command: the next step starts from it.
    for (int i = 0; i < 3; ++i) latest_->tip(i) = median([i](const Measurement& a) { return a.tip(i); });
    for (int i = 0; i < 4; ++i) latest_->tension(i) = median([i](const Measurement& a) { return a.tension(i); });
    result.progress = Progress{*active_, latest_->tip, steps_done_};
    const double error = (latest_->tip - active_->target).norm();
    const bool plan_left = pending_ && pending_() > 0;
    if (error > toleranceOf(*active_) && (steps_done_ < commandsOf(*active_) || plan_left)) {
      step(now_ns, result);
      return result;
    }
    result.finished_error = error;
    result.finished_tip = latest_->tip;
    result.ended = *active_;
    // The tolerance it was judged by: the next waypoint may start with another (setStepOptions) before the caller
    // reports this one.
    result.ended->tolerance = toleranceOf(*active_);
    result.ended_steps = steps_done_;
    active_.reset();
  }
  startNext(now_ns, result);
  return result;
}

WaypointExecutor::Result WaypointExecutor::cancel(std::uint64_t request, std::int64_t now_ns) {
  Result result;
  if (request == 0) return result;
  const auto ours = [request](const Waypoint& w) { return w.request == request; };
  const bool running = active_ && ours(*active_);
  if (running) {
    result.cancelled = *active_;
    result.cancelled_steps = steps_done_;
    active_.reset();
  }
  const auto in_current = std::remove_if(current_.begin(), current_.end(), ours);
  queued_ -= static_cast<std::size_t>(current_.end() - in_current);
  current_.erase(in_current, current_.end());
  for (const std::vector<Waypoint>& removed :
       queue_.removeIf([&](const std::vector<Waypoint>& r) { return !r.empty() && ours(r.front()); })) {
    queued_ -= removed.size();
    if (!result.cancelled) result.cancelled = removed.front();
  }
  if (running) startNext(now_ns, result);
  return result;
}

void WaypointExecutor::setStepOptions(int steps_per_waypoint, double tolerance) {
  ExecutorOptions next = options_;
  next.steps_per_waypoint = steps_per_waypoint;
  next.tolerance = tolerance;
  options_ = checked(next);
}

void WaypointExecutor::reset() {
  predictor_->reset();
  queue_.clear();
  current_.clear();
  queued_ = 0;
  active_.reset();
  steps_done_ = 0;
}

template <typename Coordinate>
double WaypointExecutor::median(Coordinate coordinate) {
  scratch_.clear();
  for (const Measurement& a : answers_) scratch_.push_back(coordinate(a));
  const std::size_t n = scratch_.size(), mid = n / 2;
  std::nth_element(scratch_.begin(), scratch_.begin() + mid, scratch_.end());
  if (n % 2 == 1) return scratch_[mid];
  // Even count: the mean of the two middle values; the lower one is the largest of the lower half.
  return 0.5 * (scratch_[mid] + *std::max_element(scratch_.begin(), scratch_.begin() + mid));
}

void WaypointExecutor::startNext(std::int64_t now_ns, Result& result) {
  if (current_.empty()) {
    if (queue_.empty()) return;
    std::vector<Waypoint> request = queue_.pop();
    current_.assign(request.begin(), request.end());
  }
  active_ = current_.front();
  current_.pop_front();
  --queued_;
  steps_done_ = 0;
  if (starts_) starts_(*active_);
  step(now_ns, result);
}

void WaypointExecutor::step(std::int64_t now_ns, Result& result) {
  try {
    const Eigen::Vector4d T = predictor_->predict(latest_->tip, latest_->tension, active_->target);
    if (!T.allFinite()) throw std::runtime_error("the model predicted non-finite tensions");
    ++steps_done_;
    command_ns_ = clock_ ? clock_() : now_ns;
    answers_.clear();
    command_tension_ = clampTensions(T, options_.max_tension);
    result.command = Command{command_tension_, *active_, steps_done_};
  } catch (const std::exception& e) {
    // A model that cannot step (an input out of its range, a non-finite output) must not stop the node. The
    // predictor rolled the failed step back (tension_predictor.hpp), so the next waypoint continues the history.
    result.error = e.what();
    result.ended = *active_;
    result.ended_steps = steps_done_;
    active_.reset();
  }
}

}  // namespace inverse_node
}  // namespace kt_inverse
