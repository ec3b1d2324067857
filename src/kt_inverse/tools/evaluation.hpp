// The paper's evaluation (section V) on the test split of a kt_dataset file, for any of the three models:
//   Table II  force error: |T_d - T(n+1)| per tendon (N), the model fed the dataset's own states (teacher forcing);
//   Table III positioning error: |tip - r_d| per axis (m; printed in mm), closed loop through the simulator (the
//             applied tensions and the simulator's tip become the next state, IkRollout);
//   Table III with refinement: the same closed loop with every step refined on the limb model (TipRefiner), the
//             refinement's time per goal and the tensions (mean, co-contraction) with and without it;
//   runtime   the model's time per prediction (µs, the teacher-forced pass) and per closed-loop step;
//   Fig. 5    desired and achieved tips of the first test episodes.
#pragma once

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

#include "dataset.hpp"
#include "kt_inverse/tension_predictor.hpp"
#include "kt_inverse/tip_refiner.hpp"
#include "model_flags.hpp"
#include "output_file.hpp"

namespace kt_inverse {

/// Mean and (population) standard deviation of the absolute error of each component.
struct AbsErrorStats {
  Eigen::VectorXd mean, std;
  long count = 0;
};

struct EvaluationOptions {
  int max_episodes = 0;     ///< test episodes used (0: all)
  int figure_episodes = 1;  ///< test episodes whose tips go into the figure
  /// The refiner of the "with refinement" rows; none: those rows are not evaluated.
  std::optional<RefinerOptions> refine = RefinerOptions{};
};

/// The applied tensions of a closed loop (N): the mean tension, and the mean co-contraction
/// min(T1, T3) + min(T2, T4) (the common mode that does not bend the rod, paid in load and wear).
struct TensionStats {
  double mean = 0, co_contraction = 0;
  long count = 0;
};

struct ModelEvaluation {
  std::string variant, model_file;
  int episodes = 0;          ///< test episodes evaluated
  int skipped_episodes = 0;  ///< test episodes with a step the dataset's solver did not solve
  AbsErrorStats force;       ///< 4 components, N
  /// The error of the antagonistic differences T1 - T3 and T2 - T4 (N): what bends the rod. The common modes
  /// T1 + T3 and T2 + T4 only compress the inextensible rod, the tip does not show them, so no model can learn them
  /// from the tip (see the README).
  AbsErrorStats force_difference;
  AbsErrorStats position;    ///< 3 components, m
  double mean_distance = 0;  ///< mean Euclidean positioning error, m
  long failed_solves = 0;    ///< closed-loop steps the simulator could not solve (not in `position`)
  double predict_us_mean = 0, predict_us_std = 0, predict_us_median = 0;
  double loop_us_mean = 0;  ///< prediction + simulation per closed-loop step
  TensionStats tensions;    ///< of the closed loop without refinement
  /// The closed loop with every step refined (EvaluationOptions::refine).
  struct Refined {
    std::string redundancy;                      ///< redundancyName of the refiner's options
    AbsErrorStats position;                      ///< 3 components, m
    double mean_distance = 0, max_distance = 0;  ///< m, over the reached goals (all test goals are reachable)
    long unreachable = 0;                        ///< steps the refiner reported unreachable
    long failed_solves = 0;
    double refine_us_median = 0, refine_us_p99 = 0, solves_mean = 0;  ///< refinement per goal
    TensionStats tensions;
  };
  std::optional<Refined> refined;
  std::vector<Eigen::Vector3d> figure_desired, figure_achieved;
  /// Per closed-loop step: episode, step n, goal r_d = r(n+1), achieved tip, predicted and applied tensions.
  struct Step {
    int episode, step;
    Eigen::Vector3d goal, tip;
    Eigen::Vector4d predicted, applied;
    bool solved;
  };
  std::vector<Step> steps;
};

/// Evaluates one model; `flags` must be the simulator settings the dataset was generated with.
ModelEvaluation evaluateModel(std::unique_ptr<TensionPredictor> predictor, const std::string& model_file,
                              const kt_cosserat_sim::cli::Dataset& data, const kt_cosserat_sim::cli::ModelFlags& flags,
                              const EvaluationOptions& options);

/// Markdown: Tables II and III (mm) and the runtime comparison, each beside the paper's figures.
std::string formatEvaluationReport(const std::vector<ModelEvaluation>& results, const std::string& dataset);

/// The closed-loop steps as CSV (header line first; m and N), written with output_file.hpp's rules.
void writeRolloutCsv(const kt_cosserat_sim::cli::OutputTarget& target, const ModelEvaluation& result);

}  // namespace kt_inverse
