#include "evaluation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "ik_rollout.hpp"

namespace kt_inverse {
namespace {

using Clock = std::chrono::steady_clock;
using kt_cosserat_sim::cli::Dataset;

double microseconds(Clock::duration d) { return std::chrono::duration<double, std::micro>(d).count(); }

// Welford accumulation of |e| per component.
class AbsErrorAccumulator {
 public:
  explicit AbsErrorAccumulator(int n) : mean_(Eigen::VectorXd::Zero(n)), m2_(Eigen::VectorXd::Zero(n)) {}
  void add(const Eigen::VectorXd& error) {
    const Eigen::VectorXd a = error.cwiseAbs();
    ++count_;
    const Eigen::VectorXd delta = a - mean_;
    mean_ += delta / static_cast<double>(count_);
    m2_ += delta.cwiseProduct(a - mean_);
  }
  AbsErrorStats stats() const {
    AbsErrorStats s;
    s.count = count_;
    s.mean = mean_;
    s.std = count_ > 0 ? (m2_ / static_cast<double>(count_)).cwiseSqrt() : Eigen::VectorXd(m2_);
    return s;
  }

 private:
  Eigen::VectorXd mean_, m2_;
  long count_ = 0;
};

class TensionAccumulator {
 public:
  void add(const Eigen::Vector4d& T) {
    ++count_;
    sum_ += T.mean();
    co_ += std::min(T(0), T(2)) + std::min(T(1), T(3));
  }
  TensionStats stats() const {
    const double n = count_ > 0 ? static_cast<double>(count_) : NAN;
    return {sum_ / n, co_ / n, count_};
  }

 private:
  double sum_ = 0, co_ = 0;
  long count_ = 0;
};

// The q-quantile (0..1) of `values` (reordered), nearest rank.
double quantile(std::vector<double>& values, double q) {
  if (values.empty()) return NAN;
  const std::size_t k = std::min(values.size() - 1, static_cast<std::size_t>(q * static_cast<double>(values.size())));
  std::nth_element(values.begin(), values.begin() + static_cast<long>(k), values.end());
  return values[k];
}

bool usableEpisode(const Dataset& d, int e) {
  for (int s = 0; s < d.steps; ++s)
    if (!d.converged[d.stepIndex(e, s)] || !d.tip(e, s).allFinite()) return false;
  return true;
}

}  // namespace

ModelEvaluation evaluateModel(std::unique_ptr<TensionPredictor> predictor, const std::string& model_file,
                              const Dataset& data, const kt_cosserat_sim::cli::ModelFlags& flags,
                              const EvaluationOptions& options) {
  ModelEvaluation r;
  r.variant = variantName(predictor->kind());
  r.model_file = model_file;
  IkRollout rollout(std::move(predictor), flags, options.refine);
  TensionPredictor& model = rollout.predictor();
  TensionAccumulator tensions, refined_tensions;
  AbsErrorAccumulator refined_position(3);
  std::vector<double> refine_us;
  double refined_distance_sum = 0.0, refined_distance_max = 0.0, solves_sum = 0.0;
  long unreachable = 0, refined_failed = 0;

  AbsErrorAccumulator force(4), force_difference(2), position(3);
  std::vector<double> predict_us;
  double distance_sum = 0.0, loop_us_sum = 0.0;
  long loop_steps = 0;
  for (int e = 0; e < data.episodes; ++e) {
    if (data.split[static_cast<std::size_t>(e)] != 1) continue;
    if (options.max_episodes > 0 && r.episodes + r.skipped_episodes >= options.max_episodes) break;
    if (!usableEpisode(data, e)) {
      ++r.skipped_episodes;
      continue;
    }
    const bool in_figure = r.episodes < options.figure_episodes;
    ++r.episodes;

    // Table II: the dataset's states, the model's forces for the next tip.
    model.reset();
    for (int n = 0; n + 1 < data.steps; ++n) {
      const Clock::time_point t0 = Clock::now();
      const Eigen::Vector4d T_d = model.predict(data.tip(e, n), data.tension(e, n), data.tip(e, n + 1));
      predict_us.push_back(microseconds(Clock::now() - t0));
      const Eigen::Vector4d error = T_d - data.tension(e, n + 1);
      force.add(error);
      force_difference.add(Eigen::Vector2d(error(0) - error(2), error(1) - error(3)));
    }

    // Table III: closed loop from the rest state.
    rollout.setRefining(false);
    rollout.reset();
    for (int n = 0; n + 1 < data.steps; ++n) {
      const Eigen::Vector3d goal = data.tip(e, n + 1);
      const Clock::time_point t0 = Clock::now();
      const RolloutStep s = rollout.step(goal);
      loop_us_sum += microseconds(Clock::now() - t0);
      ++loop_steps;
      r.steps.push_back({e, n, goal, s.tip, s.predicted, s.tensions, s.solved});
      if (!s.solved) {
        ++r.failed_solves;
        continue;
      }
      position.add(s.tip - goal);
      distance_sum += (s.tip - goal).norm();
      tensions.add(s.tensions);
      if (in_figure) {
        r.figure_desired.push_back(goal);
        r.figure_achieved.push_back(s.tip);
      }
    }
    if (!options.refine) continue;

    // The same closed loop, every step refined.
    rollout.setRefining(true);
    rollout.reset();
    for (int n = 0; n + 1 < data.steps; ++n) {
      const Eigen::Vector3d goal = data.tip(e, n + 1);
      const RolloutStep s = rollout.step(goal);
      refine_us.push_back(s.refine_us);
      solves_sum += s.refined->solves;
      if (!s.refined->reachable) ++unreachable;
      if (!s.solved) {
        ++refined_failed;
        continue;
      }
      const double distance = (s.tip - goal).norm();
      refined_position.add(s.tip - goal);
      refined_distance_sum += distance;
      refined_distance_max = std::max(refined_distance_max, distance);
      refined_tensions.add(s.tensions);
    }
  }
  if (r.episodes == 0) throw std::runtime_error("no usable test episode in the dataset");
  r.force = force.stats();
  r.force_difference = force_difference.stats();
  r.position = position.stats();
  r.mean_distance = position.stats().count > 0 ? distance_sum / static_cast<double>(position.stats().count) : NAN;
  r.loop_us_mean = loop_us_sum / static_cast<double>(loop_steps);
  r.tensions = tensions.stats();
  if (options.refine) {
    ModelEvaluation::Refined& f = r.refined.emplace();
    f.redundancy = redundancyName(*options.refine);
    f.position = refined_position.stats();
    const double reached = static_cast<double>(f.position.count);
    f.mean_distance = f.position.count > 0 ? refined_distance_sum / reached : NAN;
    f.max_distance = refined_distance_max;
    f.unreachable = unreachable;
    f.failed_solves = refined_failed;
    f.solves_mean = refine_us.empty() ? NAN : solves_sum / static_cast<double>(refine_us.size());
    f.refine_us_median = quantile(refine_us, 0.5);
    f.refine_us_p99 = quantile(refine_us, 0.99);
    f.tensions = refined_tensions.stats();
  }
  double sum = 0.0, sq = 0.0;
  for (double t : predict_us) sum += t;
  r.predict_us_mean = sum / static_cast<double>(predict_us.size());
  for (double t : predict_us) sq += (t - r.predict_us_mean) * (t - r.predict_us_mean);
  r.predict_us_std = std::sqrt(sq / static_cast<double>(predict_us.size()));
  std::nth_element(predict_us.begin(), predict_us.begin() + static_cast<long>(predict_us.size() / 2), predict_us.end());
  r.predict_us_median = predict_us[predict_us.size() / 2];
  return r;
}

namespace {

std::string pm(double mean, double std, int decimals) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f ± %.*f", decimals, mean, decimals, std);
  return b;
}

}  // namespace

std::string formatEvaluationReport(const std::vector<ModelEvaluation>& results, const std::string& dataset) {
  std::ostringstream o;
  o << "Evaluation on the test split of " << dataset << "\n\n";
  o << "Table II: tendon force error, MAE ± std (N); the model given the dataset's states.\n\n"
    << "| Model | T1 | T2 | T3 | T4 | T1 - T3 | T2 - T4 | episodes |\n|:--|--:|--:|--:|--:|--:|--:|--:|\n"
    << "| paper: FFNN | 0.81 ± 0.7 | 0.82 ± 0.7 | 0.82 ± 0.7 | 0.81 ± 0.7 | | | |\n"
    << "| paper: KT | 0.55 ± 0.2 | 0.55 ± 0.2 | 0.55 ± 0.2 | 0.55 ± 0.2 | | | |\n";
  for (const ModelEvaluation& r : results) {
    o << "| " << r.variant;
    for (int i = 0; i < 4; ++i) o << " | " << pm(r.force.mean(i), r.force.std(i), 2);
    for (int i = 0; i < 2; ++i) o << " | " << pm(r.force_difference.mean(i), r.force_difference.std(i), 2);
    o << " | " << r.episodes << " |\n";
  }
  o << "\nTable III: positioning error, MAE ± std (mm); predicted forces applied by the simulator, closed loop.\n\n"
    << "| Model | x | y | z | mean distance | failed solves |\n|:--|--:|--:|--:|--:|--:|\n"
    << "| paper: FFNN | 6.1 ± 5.1 | 4.8 ± 3.7 | 4.9 ± 4.1 | | |\n"
    << "| paper: KT | 3.5 ± 3.1 | 2.5 ± 2.2 | 2.8 ± 2.5 | | |\n";
  for (const ModelEvaluation& r : results) {
    o << "| " << r.variant;
    for (int i = 0; i < 3; ++i) o << " | " << pm(1e3 * r.position.mean(i), 1e3 * r.position.std(i), 2);
    char d[32];
    std::snprintf(d, sizeof d, "%.2f", 1e3 * r.mean_distance);
    o << " | " << d << " | " << r.failed_solves << " |\n";
  }
  const auto refined = std::find_if(results.begin(), results.end(), [](const ModelEvaluation& r) { return r.refined; });
  if (refined != results.end()) {
    o << "\nTable III with refinement: positioning error, MAE ± std (mm); each step's prediction refined on the limb "
         "model (TipRefiner, "
      << refined->refined->redundancy << "), closed loop.\n\n"
      << "| Model | x | y | z | mean distance | max distance | unreachable | failed solves |\n"
      << "|:--|--:|--:|--:|--:|--:|--:|--:|\n";
    for (const ModelEvaluation& r : results) {
      if (!r.refined) continue;
      const ModelEvaluation::Refined& f = *r.refined;
      o << "| " << r.variant << " + refinement";
      for (int i = 0; i < 3; ++i) o << " | " << pm(1e3 * f.position.mean(i), 1e3 * f.position.std(i), 5);
      char d[96];
      std::snprintf(d, sizeof d, " | %.5f | %.5f | %ld | %ld |\n", 1e3 * f.mean_distance, 1e3 * f.max_distance,
                    f.unreachable, f.failed_solves);
      o << d;
    }
    o << "\nRefinement per goal (this machine, one thread) and the applied tensions (N): mean tension, mean "
         "co-contraction min(T1, T3) + min(T2, T4).\n\n"
      << "| Model | median (µs) | p99 (µs) | solves | mean tension: raw | refined | co-contraction: raw | refined |\n"
      << "|:--|--:|--:|--:|--:|--:|--:|--:|\n";
    for (const ModelEvaluation& r : results) {
      if (!r.refined) continue;
      const ModelEvaluation::Refined& f = *r.refined;
      char b[256];
      std::snprintf(b, sizeof b, "| %s | %.0f | %.0f | %.1f | %.2f | %.2f | %.2f | %.2f |\n", r.variant.c_str(),
                    f.refine_us_median, f.refine_us_p99, f.solves_mean, r.tensions.mean, f.tensions.mean,
                    r.tensions.co_contraction, f.tensions.co_contraction);
      o << b;
    }
  }
  o << "\nRuntime per prediction, batch 1, this machine (µs; the paper: FFNN 115 ± 6.14, KT 5920 ± 189 on its GPU).\n\n"
    << "| Model | mean ± std | median | closed-loop step (model + simulator) |\n|:--|--:|--:|--:|\n";
  for (const ModelEvaluation& r : results) {
    char b[160];
    std::snprintf(b, sizeof b, "| %s | %.1f ± %.1f | %.1f | %.1f |\n", r.variant.c_str(), r.predict_us_mean,
                  r.predict_us_std, r.predict_us_median, r.loop_us_mean);
    o << b;
  }
  return o.str();
}

void writeRolloutCsv(const kt_cosserat_sim::cli::OutputTarget& target, const ModelEvaluation& result) {
  kt_cosserat_sim::cli::writeOutputStream(target, [&](std::ostream& out) {
    out << "episode,step,goal_x,goal_y,goal_z,tip_x,tip_y,tip_z,pred_T1,pred_T2,pred_T3,pred_T4,T1,T2,T3,T4,solved\n";
    char line[512];
    for (const ModelEvaluation::Step& s : result.steps) {
      std::snprintf(line, sizeof line,
                    "%d,%d,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%d\n", s.episode,
                    s.step, s.goal.x(), s.goal.y(), s.goal.z(), s.tip.x(), s.tip.y(), s.tip.z(), s.predicted(0),
                    s.predicted(1), s.predicted(2), s.predicted(3), s.applied(0), s.applied(1), s.applied(2),
                    s.applied(3), s.solved ? 1 : 0);
      out << line;
    }
  });
}

}  // namespace kt_inverse
