// Online refit of the IK model to the limb it drives, from the commands sent and the tips measured after them: the
// closed loop's memory of the limb across goals (closed_loop_ik.hpp). ROS-free.
//
// Why: with tendon friction a goal's corrections aim the IK model at a shifted target (the measured offset), which
// converges by a constant factor per maneuver (a limb with Young's modulus x1.2: about 6x per maneuver, three commands
// each), and every new goal starts from the unadapted model again. The mismatch of a limb and its model is mostly a few
// material parameters, the same for every goal, and the commands and tips of the goals so far determine them: this is
// kt_calibrate's fit in time order with the friction state carried (calibration.hpp), run on the closed loop's own
// record. The refitted model then plans the next commands, so a goal after the refit lands where the limb goes.
//
// What is fitted: Young's modulus E, and also the tendon friction mu once the record holds at least
// kSamplesPerParameter samples per unknown and a release (mu is seen only where a tendon is released); E alone
// before that. The fit starts from the current model (warm) and is accepted only when it lowers the record's mean tip
// error. The record starts at rest (after construction and reset()) and keeps at most max_samples commands: when it
// is full it drops its oldest commands up to a release to rest (the zero command, after which the limb is at rest
// whatever came before), so that the replay from rest stays exact.
#pragma once

#include "kt_cosserat_sim/limb_parameters.hpp"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace kt_inverse {
namespace inverse_node {

struct AdaptationOptions {
  bool enabled = true;   // false: the IK model stays as configured
  int max_samples = 60;  // commands kept in the record (each refit replays them all: ~0.2 ms each, ~20 replays)
};

/// The problem with the options, or nothing.
std::optional<std::string> validate(const AdaptationOptions& options);

/// One refit's outcome.
struct Refit {
  kt_cosserat_sim::LimbModel model;  // the refitted IK model
  double error_before = 0.0;         // m, mean |measured - model tip| over the record's measured commands
  double error_after = 0.0;          // m, the same with the refitted model
  std::string fitted;                // "youngs_modulus" or "youngs_modulus,tendon_friction"
};

class ModelAdaptation {
 public:
  /// Throws std::invalid_argument for invalid options or an invalid model / solver.
  ModelAdaptation(const kt_cosserat_sim::LimbModel& model, const kt_cosserat_sim::SolverOptions& solver,
                  const AdaptationOptions& options);

  /// A command sent to the limb (N), in order; its tip is not measured yet.
  void commanded(const Eigen::Vector4d& tensions);
  /// The tip the limb was measured at (m) after the last command: it answers that command. Ignored before any
  /// command and for a non-finite tip.
  void measured(const Eigen::Vector3d& tip);
  /// The limb is at rest: the record starts again.
  void reset() { record_.clear(); }

  /// Refits the model to the record (see the file comment), from `current` (the model in use). Nothing when adaptation
  /// is off, the record cannot determine the fit, or the fit does not lower the record's mean error.
  std::optional<Refit> refit(const kt_cosserat_sim::LimbModel& current) const;

  /// The commands of the record, oldest first (from rest): a replay of them gives the friction state now.
  std::vector<Eigen::Vector4d> commands() const;

 private:
  struct Entry {
    Eigen::Vector4d tensions;
    std::optional<Eigen::Vector3d> tip;
  };
  void trim();

  kt_cosserat_sim::SolverOptions solver_;
  AdaptationOptions options_;
  std::vector<Entry> record_;
};

}  // namespace inverse_node
}  // namespace kt_inverse
