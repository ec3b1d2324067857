// Parameters of kt_inverse_node, loaded once from the node's private namespace at start-up and validated as a
// whole (see loadFromROS), in the style of limb_sim_node's parameters.
#pragma once

#include "closed_loop_corrector.hpp"
#include "model_adaptation.hpp"
#include "model_limb_check.hpp"
#include "waypoint_executor.hpp"

#include "kt_inverse/default_model.hpp"
#include "kt_inverse/maneuver_planner.hpp"
#include "kt_inverse/model_config.hpp"
#include "kt_inverse/tip_refiner.hpp"

#include "kt_cosserat_sim/ros_parameter_reader.hpp"

#include <optional>
#include <stdexcept>
#include <string>

namespace kt_inverse {
namespace inverse_node {

class ClosedLoopIk;
class LiveInverseModel;

struct InverseNodeParameters {
  ModelKind variant = kDefaultVariant;  // with model_file: the file's kind (adoptModelVariant)
  std::string model_file;  // a file or a shipped model's name (resolveModelPath); empty: shippedModelPath(variant)
  int steps_per_waypoint = 1;
  double tolerance = 0.002;    // m
  double max_tension = 10.0;   // N
  int goal_queue_size = 16;    // requests (a goal, or a whole goal_path) waiting while one runs
  int max_path_poses = 10000;  // poses of one goal_path; a longer path is refused whole (in [1, kMaxPathPosesLimit])
  int trail_length = 200;      // measured tips in the "tip_trail" marker
  std::string base_frame = "limb_base";
  double tf_timeout = 0.0;  // s a goal's transform may wait for tf; short, it runs in the subscriber callback
  double command_match_tolerance = 1e-6;  // N; a limb state answers a command when it reports these tensions
  double state_timeout = 1.0;             // s; after this any newer limb state answers the command
  int average_samples = 1;   // limb states answering a command whose median is judged (noisy measured tips)
  double settle_time = 0.0;  // s after a command before the states answering it count (a real limb's motion)
  // m; goals farther than this from base_frame's origin are rejected before the model. Twice the length of the
  // shipped limb (0.6 m): a goal beyond its reach still runs (the model gives its best tensions), an absurd one
  // (1e38 m) would only drive the model outside anything it was trained on.
  double max_goal_distance = 1.2;
  // Exact IK (closed_loop_ik.hpp): the model's answer refined on the IK model below (TipRefiner, with `refiner`'s
  // redundancy resolution and pretension), then corrected from the measured tip (`feedback`) for up to
  // steps_per_waypoint - 1 correction steps. false: the learned model's raw output (the paper's).
  bool refine = true;
  RefinerOptions refiner;
  FeedbackOptions feedback;
  // With tendon friction: the IK model refitted online to the limb from the commands and measured tips
  // (model_adaptation.hpp; ~feedback/adapt, ~feedback/adapt_samples).
  AdaptationOptions adaptation;
  // With tendon friction: approach maneuvers (several commands per goal, ManeuverPlanner); off where intermediate
  // motion is not allowed (every goal then gets single commands).
  bool maneuvers = true;
  // With maneuvers: the solved maneuvers the planners start from (kt_ik --save-experience's file, which must be of
  // the IK model's limb); empty: the shipped experience of the IK model's limb, if there is one; "none": without.
  std::string maneuver_experience;
  // The IK model: the limb as kt_inverse_node believes it is, read from ~model/ with limb.yaml's keys (absent ones:
  // the library's defaults, which are limb.yaml's); apart from limb_sim_node's, so that a mismatch can be set up.
  // Its max_tension is the node's max_tension (the box of the refinement).
  kt_cosserat_sim::LimbModel model;
  kt_cosserat_sim::SolverOptions solver;

  /// model_file resolved (resolveModelPath: throws std::invalid_argument for an unknown name), or the shipped model
  /// of the variant when it is empty.
  std::string modelPath() const;
  ExecutorOptions executorOptions() const;
  /// `model` with max_tension as its tension box (the refinement's).
  kt_cosserat_sim::LimbModel ikModel() const;
  /// The planner's options: maneuvers on or off.
  ManeuverOptions maneuverOptions() const;
  /// Describes the first problem found (the model file unreadable included), or nothing when the set is usable.
  std::optional<std::string> validate() const;
  /// validate() without the model file (it is not read): the check of a set changed while the node runs.
  std::optional<std::string> validateValues() const;
};

/// With model_file empty and an IK model (`model`) with tendon friction, sets model_file to the shipped model of
/// `variant` trained for that friction (defaultModelFor) and returns why, for the log; nothing for a frictionless IK
/// model (the variant's shipped model, as always) or a given model_file. loadFromROS calls it after validate().
std::optional<std::string> chooseDefaultModel(InverseNodeParameters& parameters);

/// With model_file set, sets `variant` to the model file's kind (readWeights; throws what it throws) and returns a
/// note for the log when that changed it; nothing without model_file. loadFromROS calls it after validate().
std::optional<std::string> adoptModelVariant(InverseNodeParameters& parameters);

/// The solved maneuvers the planners start from (maneuver_experience): for a planner that makes maneuvers (refine,
/// maneuvers, an IK model with tendon friction) the file's, or with maneuver_experience empty the shipped one of the
/// IK model's limb (learnShippedExperience: none when none is of it); none otherwise or for "none". The note is for
/// the log (empty when nothing was looked for). Throws std::runtime_error naming the file when it cannot be read or
/// is not of the IK model's limb (ManeuverPlanner::learn).
LearnedExperience loadManeuverExperience(const InverseNodeParameters& parameters);

/// The inverse model the parameters describe, a LiveInverseModel (live_inverse_model.hpp: ClosedLoopIk over the
/// learned model when `refine`, else the learned model alone; its settings change while the node runs). `live` is set
/// to it (owned by the result); `limb_check` to the comparison of the limb the model file records with the IK model
/// (`model`); `experience` to loadManeuverExperience's, which the planner starts from. Throws what the loaders and
/// constructors throw.
std::unique_ptr<TensionPredictor> makeInverseModel(const InverseNodeParameters& parameters, LiveInverseModel*& live,
                                                   ModelLimbCheck& limb_check, LearnedExperience& experience);

// The shared exception of the nodes' parameter reading (wrong type, unknown variant, failed validation).
using ParameterError = kt_cosserat_sim::ros_params::ParameterError;

/// Reads every parameter from `private_nh` (absent ones keep the defaults), warns about unknown keys (typos) and
/// throws ParameterError on a parameter of the wrong type, an unknown variant or a set that fails validate(). With
/// model_file set, the variant is the model file's kind (adoptModelVariant).
InverseNodeParameters loadFromROS(const ros::NodeHandle& private_nh);

}  // namespace inverse_node
}  // namespace kt_inverse
