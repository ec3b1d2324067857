// The paper's evaluation (section V) on the test split of a kt_dataset file, for any of the three models, per
// protocol (the episode's /mode: iid, the paper's, and the trajectory protocols walk, point_to_point, reversal):
//   Table II  force error: |T_d - T(n+1)| per tendon and for the pair differences (N), the model fed the dataset's
//             own states (teacher forcing);
//   Table III positioning error: |tip - r_d| per axis (m; printed in mm), mean, p95 and max distance, closed loop
//             through the simulator (the applied tensions and the simulator's tip become the next state, IkRollout,
//             which also carries the simulator's tendon friction state from step to step);
//   Table III with refinement: the same closed loop with every step refined on the limb model (TipRefiner), the
//             refinement's time per goal;
//   tensions  of the applied closed-loop tensions and of the dataset's own: mean, co-contraction, and smoothness,
//             the mean and max |T(n) - T(n-1)| per step;
//   runtime   the model's time per prediction (µs, the teacher-forced pass) and per closed-loop step;
//   Fig. 5    desired and achieved tips of the first test episodes (the points; scripts/kt_plot_tip_scatter draws
//             them).
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "kt_common/output_file.hpp"
#include "kt_cosserat_sim/dataset.hpp"
#include "kt_cosserat_sim/model_flags.hpp"
#include "kt_inverse/maneuver_experience.hpp"
#include "kt_inverse/tension_predictor.hpp"
#include "kt_inverse/tip_refiner.hpp"

namespace kt_inverse {

using kt_cosserat_sim::cli::TensionMode;

/// Mean and (population) standard deviation of the absolute error of each component.
struct AbsErrorStats {
  Eigen::VectorXd mean, std;
  long count = 0;
};

struct EvaluationOptions {
  int max_episodes = 0;     ///< test episodes used per protocol (0: all)
  int figure_episodes = 1;  ///< test episodes (of the protocol of Tables II-III) whose tips go into the figure
  /// The protocols evaluated, in this order; empty: every protocol of the test split, in code order.
  std::vector<TensionMode> protocols;
  /// The refiner of the "with refinement" rows; none: those rows are not evaluated.
  std::optional<RefinerOptions> refine = RefinerOptions{};
  /// With tendon friction, what the refinement's approach-maneuver planner starts from, as kt_ik's: these solved
  /// maneuvers when there are any (ManeuverPlanner::learn; not of the evaluated limb: the evaluation throws), else
  /// the limb's shipped experience (learnShippedExperience) unless `shipped_experience` is false, else an empty
  /// memory. Every model's planner starts from the same.
  std::vector<SolvedManeuver> experience;
  bool shipped_experience = true;
  /// Called after each evaluated or skipped test episode with the episodes done and the total (a whole test split
  /// takes minutes).
  std::function<void(int done, int total)> progress;
};

/// A tension sequence (N): the mean tension, the mean co-contraction min(T1, T3) + min(T2, T4) (the common mode that
/// does not bend the rod, paid in load and wear), and its smoothness: |T(n) - T(n-1)| per step and tendon, the
/// previous tensions of a sequence's first step being the rest state's (0).
struct TensionStats {
  double mean = NAN, co_contraction = NAN;
  Eigen::Vector4d change_mean = Eigen::Vector4d::Constant(NAN);  ///< mean |ΔT| per tendon
  Eigen::Vector4d change_max = Eigen::Vector4d::Constant(NAN);   ///< max |ΔT| per tendon
  long count = 0;                                                ///< steps
  double changeMean() const { return change_mean.mean(); }       ///< pooled over the tendons (equal counts)
  double changeMax() const { return change_max.maxCoeff(); }
};

/// Positioning error of a closed loop over its solved steps (m).
struct PositionStats {
  AbsErrorStats axes;  ///< 3 components
  double mean_distance = NAN, p95_distance = NAN, max_distance = NAN;
  long failed_solves = 0;  ///< steps the simulator could not solve (not in the figures above)
};

/// One closed loop (raw or refined) over a protocol's episodes.
struct LoopEvaluation {
  PositionStats position;
  TensionStats tensions;  ///< of the applied tensions of the solved steps
  long unreachable = 0;   ///< refined loop: steps the refiner reported unreachable (beyond the reach tolerance)
};

/// Everything evaluated on the test episodes of one protocol.
struct ProtocolEvaluation {
  TensionMode protocol = TensionMode::kIid;
  int episodes = 0;          ///< test episodes evaluated
  int skipped_episodes = 0;  ///< test episodes with a step the dataset's solver did not solve
  /// Test episodes with a step the model refuses (TensionPredictor::predict threw: a tip of the dataset beyond the
  /// model's range, a non-finite prediction), teacher forced or in a closed loop: in no table (ModelEvaluation::
  /// refusals says why).
  int refused_episodes = 0;
  AbsErrorStats force;  ///< teacher forced, 4 components, N
  /// The error of the antagonistic differences T1 - T3 and T2 - T4 (N): what bends the rod. The common modes
  /// T1 + T3 and T2 + T4 only compress the inextensible rod, the tip does not show them, so no model can learn them
  /// from the tip of an iid step (see the README).
  AbsErrorStats force_difference;
  TensionStats reference;  ///< the dataset's own tensions of the goals (steps 1..), beside the loops'
  LoopEvaluation closed_loop;
  std::optional<LoopEvaluation> refined;  ///< EvaluationOptions::refine
};

struct ModelEvaluation {
  std::string name;  ///< the model's name in the report and in output file names (outputNames); the variant if unset
  std::string variant, model_file;
  std::vector<ProtocolEvaluation> protocols;  ///< in the order of EvaluationOptions::protocols
  /// The protocol of Tables II-III (the paper's, iid, when evaluated; otherwise the first) and of Fig. 5.
  std::size_t tables_protocol = 0;
  const ProtocolEvaluation& tables() const { return protocols[tables_protocol]; }
  double predict_us_mean = 0, predict_us_std = 0, predict_us_median = 0;  ///< all protocols
  double loop_us_mean = 0;  ///< prediction + simulation per closed-loop step, all protocols
  /// The refinement's cost per goal over all protocols (EvaluationOptions::refine).
  struct RefinementCost {
    std::string redundancy;  ///< redundancyName of the refiner's options
    double refine_us_median = 0, refine_us_p99 = 0, solves_mean = 0;
    double reach_tolerance = 0;  ///< m, RefinerOptions::reach_tolerance: farther goals are counted unreachable
    /// With tendon friction: the solved maneuvers the planner started from (EvaluationOptions::experience) and the
    /// note of where they came from ("" when none were asked for).
    std::optional<std::size_t> experience;
    std::string experience_note;
  };
  std::optional<RefinementCost> refinement;
  std::vector<Eigen::Vector3d> figure_desired, figure_achieved;
  /// Per refused test episode (ProtocolEvaluation::refused_episodes), in order: "test episode E (protocol): step n
  /// (teacher forced|closed loop|refined loop): <the model's problem>".
  std::vector<std::string> refusals;
  /// Per closed-loop step: episode, its protocol, step n, goal r_d = r(n+1), achieved tip, predicted and applied
  /// tensions.
  struct Step {
    int episode;
    TensionMode protocol;
    int step;
    Eigen::Vector3d goal, tip;
    Eigen::Vector4d predicted, applied;
    bool solved;
  };
  std::vector<Step> steps;
};

/// The protocols of the test split (code order) with their episode counts.
std::vector<std::pair<TensionMode, int>> testProtocols(const kt_cosserat_sim::cli::Dataset& data);

/// Parses --protocol's value: "all" (empty result) or a comma-separated list of iid, walk, point_to_point, reversal
/// without repetition. Nothing, with `error` set, for an unknown name (mixture included: it is a mix of these).
std::optional<std::vector<TensionMode>> parseProtocols(const std::string& text, std::string& error);

/// The protocols to evaluate: `requested`, or every protocol of the test split when empty. Throws
/// std::runtime_error naming a requested protocol that no test episode of the dataset has.
std::vector<TensionMode> selectProtocols(const kt_cosserat_sim::cli::Dataset& data,
                                         const std::vector<TensionMode>& requested);

/// The simulator of an evaluation. The dataset's limb (its limb_yaml, format >= 2; tendon friction included) stands
/// in for the library's defaults unless --limb was given, and the model flags apply on top of either (explicit flags
/// win), so that a dataset made with friction is never simulated without it unless a flag says so — which is then
/// warned about (`differences`) and written in the report (`description`).
struct EvaluationSimulator {
  kt_cosserat_sim::cli::ModelFlags flags;
  std::string description;  ///< one Markdown line: which limb, its tendon friction, the differences from the data's
  std::string differences;  ///< describeDifferences(dataset, evaluated), empty when the same or unknown
};
EvaluationSimulator resolveSimulator(const kt_cosserat_sim::cli::Dataset& data, const std::string& data_path,
                                     const kt_cosserat_sim::cli::ModelFlags& given);

/// The output names of the models (report rows, rollout_<name>.csv, fig5_<name>.csv and .png): the variant when it is
/// the only model of that variant, else <variant>_<file stem> (characters other than [A-Za-z0-9._-] as '_'), and where
/// that still repeats, <variant>_<file stem>_<k> with k the model's position (1-based) in `files`. Throws
/// std::runtime_error in the contrived case that a name still repeats (a stem that ends in such a _<k>).
std::vector<std::string> outputNames(const std::vector<std::string>& variants, const std::vector<std::string>& files);

/// Evaluates one model; `flags` must be the simulator settings the dataset was generated with (resolveSimulator).
/// A test episode with an input the model refuses is skipped whole and listed in `refusals`. Throws
/// std::runtime_error for a protocol absent from the test split or without a usable episode.
ModelEvaluation evaluateModel(std::unique_ptr<TensionPredictor> predictor, const std::string& model_file,
                              const kt_cosserat_sim::cli::Dataset& data, const kt_cosserat_sim::cli::ModelFlags& flags,
                              const EvaluationOptions& options);

/// Markdown: Tables II and III (mm) and the runtime comparison, each beside the paper's figures, on the protocol of
/// Tables II-III; then the per-protocol tables (force, positioning raw and refined, tensions and smoothness).
/// `simulator`: resolveSimulator's description, a line under the title (none when empty).
std::string formatEvaluationReport(const std::vector<ModelEvaluation>& results, const std::string& dataset,
                                   const std::string& simulator = "");

/// The closed-loop steps as CSV (header line first; m and N), written with output_file.hpp's rules.
void writeRolloutCsv(const kt_common::OutputTarget& target, const ModelEvaluation& result);

/// Fig. 5's points as CSV (header line first; m), written with output_file.hpp's rules: per goal of
/// ModelEvaluation::figure_desired, the goal, the tip reached and their distance (goal_x,goal_y,goal_z,tip_x,tip_y,
/// tip_z,error). scripts/kt_plot_tip_scatter draws the figure from it.
void writeTipScatterCsv(const kt_common::OutputTarget& target, const ModelEvaluation& result);

/// Every figure of the evaluations in long format, one per line: model_file, variant, protocol (or "all" for the
/// runtimes), loop (teacher_forced, closed_loop, refined), metric, value, unit (SI: m, N, s, or 1 for counts).
/// The metrics are listed in docs/models_and_evaluation.md ("Protocols").
std::string formatSummaryCsv(const std::vector<ModelEvaluation>& results);

}  // namespace kt_inverse
