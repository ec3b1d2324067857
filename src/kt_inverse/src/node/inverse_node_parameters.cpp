#include "inverse_node_parameters.hpp"

#include "closed_loop_ik.hpp"
#include "kt_cosserat_sim/limb_sim_parameters.hpp"
#include "kt_inverse/default_model.hpp"
#include "kt_inverse/maneuver_experience.hpp"
#include "kt_inverse/weights_file.hpp"
#include "live_inverse_model.hpp"

#include <ros/console.h>
#include <ros/node_handle.h>

#include <cmath>
#include <sstream>
#include <vector>

namespace kt_inverse {
namespace inverse_node {
namespace {

using kt_cosserat_sim::ros_params::Reader;

std::string positiveFinite(const char* name, double value, const char* unit) {
  if (std::isfinite(value) && value > 0.0) return {};
  std::ostringstream out;
  out << name << " = " << value << " " << unit << " must be positive and finite";
  return out.str();
}

}  // namespace

std::string InverseNodeParameters::modelPath() const {
  return model_file.empty() ? shippedModelPath(variant) : resolveModelPath(model_file);
}

ExecutorOptions InverseNodeParameters::executorOptions() const {
  ExecutorOptions o;
  o.steps_per_waypoint = steps_per_waypoint;
  o.tolerance = tolerance;
  o.max_tension = max_tension;
  o.queue_size = static_cast<std::size_t>(goal_queue_size);
  o.max_path_poses = static_cast<std::size_t>(max_path_poses);
  o.command_match_tolerance = command_match_tolerance;
  o.state_timeout = state_timeout;
  o.average_samples = average_samples;
  o.settle_time = settle_time;
  return o;
}

kt_cosserat_sim::LimbModel InverseNodeParameters::ikModel() const {
  kt_cosserat_sim::LimbModel m = model;
  m.max_tension = max_tension;
  return m;
}

ManeuverOptions InverseNodeParameters::maneuverOptions() const {
  ManeuverOptions o;
  o.enabled = maneuvers;
  return o;
}

std::optional<std::string> InverseNodeParameters::validateValues() const {
  if (steps_per_waypoint < 1) {
    return "steps_per_waypoint = " + std::to_string(steps_per_waypoint) + " must be at least 1";
  }
  for (const std::string& problem :
       {positiveFinite("tolerance", tolerance, "m"), positiveFinite("max_tension", max_tension, "N"),
        positiveFinite("state_timeout", state_timeout, "s"),
        positiveFinite("max_goal_distance", max_goal_distance, "m")}) {
    if (!problem.empty()) return problem;
  }
  if (!(command_match_tolerance >= 0.0) || !std::isfinite(command_match_tolerance)) {
    std::ostringstream out;
    out << "command_match_tolerance = " << command_match_tolerance << " N must be non-negative and finite";
    return out.str();
  }
  if (average_samples < 1 || average_samples > 1000) {
    return "average_samples = " + std::to_string(average_samples) + " must be in [1, 1000]";
  }
  if (!(settle_time >= 0.0 && settle_time <= 60.0)) {
    std::ostringstream out;
    out << "settle_time = " << settle_time << " s must be in [0, 60]";
    return out.str();
  }
  if (goal_queue_size < 1) return "goal_queue_size = " + std::to_string(goal_queue_size) + " must be at least 1";
  if (max_path_poses < 1 || static_cast<std::size_t>(max_path_poses) > kMaxPathPosesLimit) {
    return "max_path_poses = " + std::to_string(max_path_poses) + " must be in [1, " +
           std::to_string(kMaxPathPosesLimit) + "]";
  }
  if (trail_length < 2) return "trail_length = " + std::to_string(trail_length) + " must be at least 2 (a line)";
  if (base_frame.empty() || base_frame.front() == '/') {
    return "base_frame = '" + base_frame + "' must be a non-empty tf2 frame id without a leading '/'";
  }
  if (!(tf_timeout >= 0.0 && tf_timeout <= 0.1)) {
    std::ostringstream out;
    out << "tf_timeout = " << tf_timeout << " s must be in [0, 0.1]: the goal callback must not block for long";
    return out.str();
  }
  if (!(model.max_tension >= max_tension)) {
    std::ostringstream out;
    out << "max_tension = " << max_tension << " N exceeds the IK model's model/max_tension = " << model.max_tension
        << " N";
    return out.str();
  }
  if (auto problem = kt_cosserat_sim::validate(model)) return "IK model (~model/): " + *problem;
  if (auto problem = kt_cosserat_sim::validate(solver)) return "IK model solver (~model/solver): " + *problem;
  if (auto problem = kt_inverse::validate(refiner, max_tension)) return "refinement: " + *problem;
  if (auto problem = inverse_node::validate(adaptation)) return "feedback/adapt_samples: " + *problem;
  try {
    ClosedLoopCorrector check(feedback, max_tension);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return std::nullopt;
}

std::optional<std::string> InverseNodeParameters::validate() const {
  if (auto problem = validateValues()) return problem;
  std::string path;
  try {
    path = modelPath();
  } catch (const std::invalid_argument& e) {
    return "model_file: " + std::string(e.what());
  }
  // readWeights refuses a FIFO, a device or a directory without opening it for blocking reads (a FIFO without a
  // writer would hold the start-up forever).
  try {
    readWeights(path);
  } catch (const std::runtime_error& e) {
    return "model file (variant " + variantName(variant) +
           (model_file.empty() ? ", the shipped model; set ~model_file" : "") + "): " + e.what();
  }
  return std::nullopt;
}

std::optional<std::string> chooseDefaultModel(InverseNodeParameters& p) {
  if (!p.model_file.empty()) return std::nullopt;
  DefaultModel chosen = defaultModelFor(p.model, p.variant);
  if (chosen.reason.empty()) return std::nullopt;
  p.model_file = chosen.path;
  return "~model_file empty, the IK model (~model/) has tendon friction: " + chosen.reason +
         "; ~model_file (model:=) chooses another";
}

std::optional<std::string> adoptModelVariant(InverseNodeParameters& p) {
  // ~variant picks the paper's shipped model when model_file is empty; a given model (a file or a shipped model's
  // name) brings its own, whatever the config and the launch files set ~variant to.
  if (p.model_file.empty()) return std::nullopt;
  const ModelKind kind = readWeights(p.modelPath()).kind;
  if (kind == p.variant) return std::nullopt;
  const std::string note = p.modelPath() + " holds a " + variantName(kind) + " model, the variant run (~variant " +
                           variantName(p.variant) + " only picks the shipped model when model_file is empty)";
  p.variant = kind;
  return note;
}

LearnedExperience loadManeuverExperience(const InverseNodeParameters& p) {
  const kt_cosserat_sim::LimbModel limb = p.ikModel();
  if (!p.refine || !p.maneuvers || limb.tendon_friction == 0.0 || p.maneuver_experience == "none") return {};
  ManeuverPlanner planner(limb, p.solver, p.refiner, p.maneuverOptions());  // checks the maneuvers on the IK model
  if (p.maneuver_experience.empty()) return learnShippedExperience(planner, limb);
  try {
    return learnExperienceFile(planner, p.maneuver_experience);
  } catch (const ExperienceError& e) {
    throw std::runtime_error(std::string("~maneuver_experience ") + e.what());
  }
}

std::unique_ptr<TensionPredictor> makeInverseModel(const InverseNodeParameters& p, LiveInverseModel*& live,
                                                   ModelLimbCheck& limb_check, LearnedExperience& experience) {
  const WeightsFile weights = readWeights(p.modelPath());
  limb_check = checkModelLimb(weights.metadata, p.model, p.modelPath());
  experience = loadManeuverExperience(p);
  auto model =
      std::make_unique<LiveInverseModel>(makePredictor(weights, p.modelPath(), p.variant), p, experience.maneuvers);
  live = model.get();
  return model;
}

InverseNodeParameters loadFromROS(const ros::NodeHandle& private_nh) {
  InverseNodeParameters p;
  Reader r(private_nh);
  std::string variant = variantName(p.variant);
  r.get("variant", variant);
  const std::optional<ModelKind> kind = parseVariant(variant);
  if (!kind) {
    throw ParameterError("parameter " + private_nh.resolveName("variant") + " = '" + variant +
                         "' must be 'window', 'stream' or 'ffnn'");
  }
  p.variant = *kind;
  r.get("model_file", p.model_file);
  r.get("steps_per_waypoint", p.steps_per_waypoint);
  r.get("tolerance", p.tolerance);
  r.get("max_tension", p.max_tension);
  r.get("goal_queue_size", p.goal_queue_size);
  r.get("max_path_poses", p.max_path_poses);
  r.get("trail_length", p.trail_length);
  r.get("base_frame", p.base_frame);
  r.get("tf_timeout", p.tf_timeout);
  r.get("command_match_tolerance", p.command_match_tolerance);
  r.get("state_timeout", p.state_timeout);
  r.get("average_samples", p.average_samples);
  r.get("settle_time", p.settle_time);
  r.get("max_goal_distance", p.max_goal_distance);
  r.get("refine", p.refine);
  std::string redundancy = redundancyName(p.refiner);
  r.get("redundancy", redundancy);
  r.get("pretension", p.refiner.pretension);
  r.get("reach_tolerance", p.refiner.reach_tolerance);  // m, validated with the refinement's options
  if (redundancy != "pretension") {
    if (const auto problem = parseRedundancy(redundancy, p.refiner)) {
      throw ParameterError("parameter " + private_nh.resolveName("redundancy") + ": " + *problem);
    }
  } else {
    p.refiner.redundancy = Redundancy::kPretension;  // the level is ~pretension
  }
  r.get("feedback/gain", p.feedback.gain);
  r.get("feedback/max_step", p.feedback.max_step);
  // The live parameters' server (cfg/InverseNode.cfg) names them feedback_gain / feedback_max_step; a restarted node
  // reads feedback/..., which the server keeps in step.
  r.expect("feedback_gain");
  r.expect("feedback_max_step");
  r.get("feedback/adapt", p.adaptation.enabled);
  r.get("feedback/adapt_samples", p.adaptation.max_samples);
  r.get("maneuvers", p.maneuvers);
  r.get("maneuver_experience", p.maneuver_experience);
  kt_cosserat_sim::SolverKind solver_kind = kt_cosserat_sim::SolverKind::kTwoStage;
  kt_cosserat_sim::limb_sim::readLimbModel(r, private_nh, "model/", p.model, p.solver, solver_kind);
  if (solver_kind != kt_cosserat_sim::SolverKind::kTwoStage) {
    throw ParameterError("parameter " + private_nh.resolveName("model/solver/method") +
                         " must be 'two_stage': the refinement solves the IK model with it");
  }
  r.requireDictionaries();
  for (const std::string& key : r.unknownKeys()) {
    ROS_WARN("kt_inverse_node: ignoring unknown parameter %s (typo?)", key.c_str());
  }
  if (auto problem = p.validate()) throw ParameterError("invalid parameters: " + *problem);
  if (auto note = chooseDefaultModel(p)) ROS_INFO("kt_inverse_node: %s", note->c_str());
  if (auto note = adoptModelVariant(p)) ROS_INFO("kt_inverse_node: %s", note->c_str());
  return p;
}

}  // namespace inverse_node
}  // namespace kt_inverse
