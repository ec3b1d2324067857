#include "evaluation.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "ik_rollout.hpp"
#include "kt_common/quantile.hpp"
#include "kt_inverse/default_model.hpp"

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
  /// `previous`: the tensions of the step before (the rest state's, 0, before a sequence's first).
  void add(const Eigen::Vector4d& T, const Eigen::Vector4d& previous) {
    ++count_;
    sum_ += T.mean();
    co_ += std::min(T(0), T(2)) + std::min(T(1), T(3));
    const Eigen::Vector4d change = (T - previous).cwiseAbs();
    change_sum_ += change;
    change_max_ = change_max_.cwiseMax(change);
  }
  TensionStats stats() const {
    TensionStats s;
    s.count = count_;
    if (count_ == 0) return s;
    const double n = static_cast<double>(count_);
    s.mean = sum_ / n;
    s.co_contraction = co_ / n;
    s.change_mean = change_sum_ / n;
    s.change_max = change_max_;
    return s;
  }

 private:
  double sum_ = 0, co_ = 0;
  Eigen::Vector4d change_sum_ = Eigen::Vector4d::Zero(), change_max_ = Eigen::Vector4d::Zero();
  long count_ = 0;
};

using kt_common::quantile;

class PositionAccumulator {
 public:
  void add(const Eigen::Vector3d& tip, const Eigen::Vector3d& goal) {
    axes_.add(tip - goal);
    distances_.push_back((tip - goal).norm());
  }
  void fail() { ++failed_; }
  PositionStats stats() const {
    PositionStats s;
    s.axes = axes_.stats();
    s.failed_solves = failed_;
    if (distances_.empty()) return s;
    std::vector<double> d = distances_;
    double sum = 0.0;
    for (double x : d) sum += x;
    s.mean_distance = sum / static_cast<double>(d.size());
    s.max_distance = *std::max_element(d.begin(), d.end());
    s.p95_distance = quantile(d, 0.95);
    return s;
  }

 private:
  AbsErrorAccumulator axes_{3};
  std::vector<double> distances_;
  long failed_ = 0;
};

struct LoopAccumulator {
  PositionAccumulator position;
  TensionAccumulator tensions;
  long unreachable = 0;
  LoopEvaluation result() const { return {position.stats(), tensions.stats(), unreachable}; }
};

struct ProtocolAccumulator {
  int episodes = 0, skipped = 0, refused = 0;
  std::string first_refusal;  ///< why the first refused episode was refused
  AbsErrorAccumulator force{4}, force_difference{2};
  TensionAccumulator reference;
  LoopAccumulator raw, refined;
};

bool usableEpisode(const Dataset& d, int e) {
  for (int s = 0; s < d.steps; ++s)
    if (!d.converged[d.stepIndex(e, s)] || !d.tip(e, s).allFinite()) return false;
  return true;
}

std::string protocolCounts(const Dataset& data) {
  std::string text;
  for (const auto& [mode, count] : testProtocols(data))
    text +=
        (text.empty() ? "" : ", ") + std::string(kt_cosserat_sim::cli::toString(mode)) + " " + std::to_string(count);
  return text.empty() ? "none" : text;
}

// One closed-loop step, kept until the episode is known to be evaluated.
struct LoopStep {
  int n;
  Eigen::Vector3d goal;
  RolloutStep step;
  Eigen::Vector4d previous;  ///< the tensions before the step
  double us;
};

// The model's T_d for one teacher-forced step and its time.
struct TeacherStep {
  Eigen::Vector4d T_d;
  double us;
};

// "step n: <problem>" of a step the model refused.
std::string refusedStep(int n, const char* loop, const std::string& problem) {
  return "step " + std::to_string(n) + " (" + loop + "): " + problem;
}

// The teacher-forced pass over one episode (the dataset's states in the tokens); nothing, with `problem` set, when
// the model refuses a step (a tip beyond its range in the dataset, or a non-finite prediction).
std::optional<std::vector<TeacherStep>> teacherForced(TensionPredictor& model, const Dataset& data, int e,
                                                      std::string& problem) {
  model.reset();
  std::vector<TeacherStep> steps;
  steps.reserve(static_cast<std::size_t>(data.steps));
  for (int n = 0; n + 1 < data.steps; ++n) {
    const Clock::time_point t0 = Clock::now();
    try {
      const Eigen::Vector4d T_d = model.predict(data.tip(e, n), data.tension(e, n), data.tip(e, n + 1));
      const double us = microseconds(Clock::now() - t0);
      steps.push_back({T_d, us});
    } catch (const std::invalid_argument& x) {
      problem = refusedStep(n, "teacher forced", x.what());
      return std::nullopt;
    } catch (const NonFinitePrediction& x) {
      problem = refusedStep(n, "teacher forced", x.what());
      return std::nullopt;
    }
  }
  return steps;
}

// A closed loop over one episode from the rest state; nothing, with `problem` set, when the model refuses a step.
std::optional<std::vector<LoopStep>> runLoop(IkRollout& rollout, bool refining, const Dataset& data, int e,
                                             std::string& problem) {
  rollout.setRefining(refining);
  rollout.reset();
  std::vector<LoopStep> steps;
  steps.reserve(static_cast<std::size_t>(data.steps));
  for (int n = 0; n + 1 < data.steps; ++n) {
    const Eigen::Vector4d previous = rollout.tensions();
    const Eigen::Vector3d goal = data.tip(e, n + 1);
    const Clock::time_point t0 = Clock::now();
    RolloutStep s = rollout.step(goal);
    const double us = microseconds(Clock::now() - t0);
    if (s.refused) {
      problem = refusedStep(n, refining ? "refined loop" : "closed loop", s.problem);
      return std::nullopt;
    }
    steps.push_back({n, goal, std::move(s), previous, us});
  }
  return steps;
}

}  // namespace

std::vector<std::pair<TensionMode, int>> testProtocols(const Dataset& data) {
  std::vector<int> counts(kt_cosserat_sim::cli::kEpisodeModeCount, 0);
  for (int e = 0; e < data.episodes; ++e) {
    const std::size_t k = static_cast<std::size_t>(e);
    if (data.split[k] == 1 && data.mode[k] < counts.size()) ++counts[data.mode[k]];
  }
  std::vector<std::pair<TensionMode, int>> present;
  for (std::size_t code = 0; code < counts.size(); ++code)
    if (counts[code] > 0) present.emplace_back(static_cast<TensionMode>(code), counts[code]);
  return present;
}

std::optional<std::vector<TensionMode>> parseProtocols(const std::string& text, std::string& error) {
  std::vector<TensionMode> protocols;
  if (text == "all") return protocols;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = text.find(',', begin);
    const std::string name = text.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin);
    const std::optional<TensionMode> mode = kt_cosserat_sim::cli::parseTensionMode(name);
    if (!mode || *mode == TensionMode::kMixture) {
      error = "unknown protocol '" + name + "' (iid, walk, point_to_point, reversal, a comma-separated list of them, " +
              "or all)";
      return std::nullopt;
    }
    if (std::find(protocols.begin(), protocols.end(), *mode) != protocols.end()) {
      error = "protocol '" + name + "' given twice";
      return std::nullopt;
    }
    protocols.push_back(*mode);
    if (comma == std::string::npos) return protocols;
    begin = comma + 1;
  }
}

std::vector<TensionMode> selectProtocols(const Dataset& data, const std::vector<TensionMode>& requested) {
  const auto present = testProtocols(data);
  std::vector<TensionMode> selected;
  if (requested.empty()) {
    for (const auto& p : present) selected.push_back(p.first);
    if (selected.empty()) throw std::runtime_error("the dataset has no test episode");
    return selected;
  }
  for (TensionMode mode : requested) {
    if (std::none_of(present.begin(), present.end(), [&](const auto& p) { return p.first == mode; })) {
      throw std::runtime_error(
          std::string("protocol ") + kt_cosserat_sim::cli::toString(mode) +
          ": no test episode of the dataset has it (test episodes by protocol: " + protocolCounts(data) + ")");
    }
  }
  return requested;
}

EvaluationSimulator resolveSimulator(const Dataset& data, const std::string& data_path,
                                     const kt_cosserat_sim::cli::ModelFlags& given) {
  EvaluationSimulator s;
  s.flags = given;
  std::optional<kt_cosserat_sim::LimbFile> recorded;
  if (!data.limb_yaml.empty()) recorded = kt_cosserat_sim::parseLimbYaml(data.limb_yaml, data_path + " (limb_yaml)");
  std::string source;
  if (!given.limb_path.empty()) {
    source = "the limb file " + given.limb_path;
  } else if (recorded) {
    s.flags.limb = *recorded;
    source = "the dataset's limb (its limb_yaml)";
  } else {
    source = "the library's default limb (the dataset records no limb)";
  }
  const kt_cosserat_sim::LimbModel evaluated = s.flags.model();
  if (recorded) {
    const auto differences = kt_cosserat_sim::compareLimbModels(recorded->model, evaluated);
    if (!differences.empty()) s.differences = kt_cosserat_sim::describeDifferences(differences, "dataset", "evaluated");
  }
  const bool flagged = given.fluid_density || given.gravity || given.nodes || given.extensible || given.max_tension ||
                       given.tendon_friction;
  char mu[64];
  std::snprintf(mu, sizeof mu, "tendon friction mu = %g", evaluated.tendon_friction);
  s.description = "Simulator of the closed loops: " + source + (flagged ? " with the model flags on top" : "") + ", " +
                  mu + (evaluated.tendon_friction > 0 ? " (the friction state carried step to step)" : "") + ".";
  if (!s.differences.empty()) {
    // describeDifferences' lines, joined into the report's one line.
    std::string joined;
    for (char c : s.differences) joined += c == '\n' ? std::string("; ") : std::string(1, c);
    while (!joined.empty() && (joined.back() == ' ' || joined.back() == ';')) joined.pop_back();
    s.description += " It differs from the dataset's limb: " + joined + ".";
  }
  return s;
}

std::vector<std::string> outputNames(const std::vector<std::string>& variants, const std::vector<std::string>& files) {
  const auto stem = [](const std::string& path) {
    std::string base = path.substr(path.find_last_of('/') == std::string::npos ? 0 : path.find_last_of('/') + 1);
    const std::size_t dot = base.find_last_of('.');
    if (dot != std::string::npos && dot > 0) base.resize(dot);
    for (char& c : base)
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_' && c != '-') c = '_';
    return base;
  };
  const auto count = [](const std::vector<std::string>& v, const std::string& x) {
    return std::count(v.begin(), v.end(), x);
  };
  std::vector<std::string> names(variants.size());
  for (std::size_t i = 0; i < variants.size(); ++i)
    names[i] = count(variants, variants[i]) == 1 ? variants[i] : variants[i] + "_" + stem(files[i]);
  std::vector<std::string> unique = names;
  for (std::size_t i = 0; i < names.size(); ++i)
    if (count(names, names[i]) > 1) unique[i] = names[i] + "_" + std::to_string(i + 1);
  for (const std::string& name : unique)
    if (count(unique, name) > 1) throw std::runtime_error("two models would have the same output name " + name);
  return unique;
}

namespace {

// The runtime table's timings and the refiner's solves, over all protocols.
struct RuntimeAccumulator {
  std::vector<double> predict_us, refine_us;
  double loop_us_sum = 0.0, solves_sum = 0.0;
  long loop_steps = 0;
};

// evaluateModel's state: one pass over the test split, episode by episode, then the results.
class ModelEvaluator {
 public:
  ModelEvaluator(std::unique_ptr<TensionPredictor> predictor, const std::string& model_file, const Dataset& data,
                 const kt_cosserat_sim::cli::ModelFlags& flags, const EvaluationOptions& options)
      : data_(data),
        options_(options),
        protocols_(selectProtocols(data, options.protocols)),
        variant_(variantName(predictor->kind())),
        rollout_(std::move(predictor), flags, options.refine),
        acc_(protocols_.size()) {
    learnExperience(flags.model());
    r_.variant = variant_;
    r_.name = r_.variant;
    r_.model_file = model_file;
    const auto iid = std::find(protocols_.begin(), protocols_.end(), TensionMode::kIid);
    r_.tables_protocol = iid == protocols_.end() ? 0 : static_cast<std::size_t>(iid - protocols_.begin());
  }

  ModelEvaluation run() {
    const int total = episodesToEvaluate();
    for (int e = 0; e < data_.episodes; ++e) {
      if (data_.split[static_cast<std::size_t>(e)] != 1) continue;
      const auto it = std::find(protocols_.begin(), protocols_.end(), static_cast<TensionMode>(data_.mode[e]));
      if (it == protocols_.end()) continue;
      const std::size_t k = static_cast<std::size_t>(it - protocols_.begin());
      if (options_.max_episodes > 0 && visited(acc_[k]) >= options_.max_episodes) continue;
      evaluateEpisode(e, k);
      if (options_.progress) {
        int done = 0;
        for (const ProtocolAccumulator& a : acc_) done += visited(a);
        options_.progress(done, total);
      }
    }
    for (std::size_t k = 0; k < protocols_.size(); ++k) r_.protocols.push_back(protocolResult(k));
    setRuntimes();
    return std::move(r_);
  }

 private:
  static int visited(const ProtocolAccumulator& a) { return a.episodes + a.skipped + a.refused; }

  // The test episodes the pass visits (evaluated, skipped or refused), for the progress callback.
  int episodesToEvaluate() const {
    int total = 0;
    for (const auto& [mode, count] : testProtocols(data_))
      if (std::find(protocols_.begin(), protocols_.end(), mode) != protocols_.end())
        total += options_.max_episodes > 0 ? std::min(count, options_.max_episodes) : count;
    return total;
  }

  // Episode e of protocol k: skipped, refused, or added to every table.
  void evaluateEpisode(int e, std::size_t k) {
    ProtocolAccumulator& p = acc_[k];
    if (!usableEpisode(data_, e)) {
      ++p.skipped;
      return;
    }
    // The whole episode first: one input the model refuses (e.g. a tip of the dataset far beyond the model's range)
    // skips the episode, reported, and keeps its other steps out of every table.
    std::string problem;
    const std::optional<std::vector<TeacherStep>> teacher = teacherForced(rollout_.predictor(), data_, e, problem);
    std::optional<std::vector<LoopStep>> raw, refined;
    if (teacher) raw = runLoop(rollout_, false, data_, e, problem);
    if (raw && options_.refine) refined = runLoop(rollout_, true, data_, e, problem);
    if (!raw || (options_.refine && !refined)) {
      ++p.refused;
      r_.refusals.push_back("test episode " + std::to_string(e) + " (" + kt_cosserat_sim::cli::toString(protocols_[k]) +
                            "): " + problem);
      if (p.first_refusal.empty()) p.first_refusal = r_.refusals.back();
      return;
    }
    ++p.episodes;
    const bool in_figure = k == r_.tables_protocol && figure_episodes_ < options_.figure_episodes;
    if (in_figure) ++figure_episodes_;
    addTeacherForced(*teacher, e, p);
    addClosedLoop(*raw, e, protocols_[k], in_figure, p.raw);
    if (refined) addRefinedLoop(*refined, p.refined);
  }

  // Table II: the dataset's states, the model's forces for the next tip.
  void addTeacherForced(const std::vector<TeacherStep>& teacher, int e, ProtocolAccumulator& p) {
    for (int n = 0; n + 1 < data_.steps; ++n) {
      const TeacherStep& t = teacher[static_cast<std::size_t>(n)];
      runtimes_.predict_us.push_back(t.us);
      const Eigen::Vector4d error = t.T_d - data_.tension(e, n + 1);
      p.force.add(error);
      p.force_difference.add(Eigen::Vector2d(error(0) - error(2), error(1) - error(3)));
      p.reference.add(data_.tension(e, n + 1), data_.tension(e, n));
    }
  }

  // Table III: closed loop from the rest state; its steps go into the rollout, the figure's into Fig. 5.
  void addClosedLoop(const std::vector<LoopStep>& loop, int e, TensionMode protocol, bool in_figure,
                     LoopAccumulator& raw) {
    for (const LoopStep& l : loop) {
      const RolloutStep& s = l.step;
      runtimes_.loop_us_sum += l.us;
      ++runtimes_.loop_steps;
      r_.steps.push_back({e, protocol, l.n, l.goal, s.tip, s.predicted, s.tensions, s.solved});
      if (!s.solved) {
        raw.position.fail();
        continue;
      }
      raw.position.add(s.tip, l.goal);
      raw.tensions.add(s.tensions, l.previous);
      if (in_figure) {
        r_.figure_desired.push_back(l.goal);
        r_.figure_achieved.push_back(s.tip);
      }
    }
  }

  // The same closed loop, every step refined.
  void addRefinedLoop(const std::vector<LoopStep>& loop, LoopAccumulator& refined) {
    for (const LoopStep& l : loop) {
      const RolloutStep& s = l.step;
      runtimes_.refine_us.push_back(s.refine_us);
      runtimes_.solves_sum += s.refined->solves;
      if (!s.refined->reachable) ++refined.unreachable;
      if (!s.solved) {
        refined.position.fail();
        continue;
      }
      refined.position.add(s.tip, l.goal);
      refined.tensions.add(s.tensions, l.previous);
    }
  }

  // Protocol k's figures; throws when none of its episodes was usable.
  ProtocolEvaluation protocolResult(std::size_t k) const {
    const ProtocolAccumulator& a = acc_[k];
    if (a.episodes == 0) {
      throw std::runtime_error(
          std::string("protocol ") + kt_cosserat_sim::cli::toString(protocols_[k]) + ": no usable test episode (" +
          std::to_string(a.skipped) + " with a step the dataset's solver did not solve, " + std::to_string(a.refused) +
          " with an input the model refuses" + (a.refused > 0 ? ", the first: " + a.first_refusal : "") + ")");
    }
    ProtocolEvaluation p;
    p.protocol = protocols_[k];
    p.episodes = a.episodes;
    p.skipped_episodes = a.skipped;
    p.refused_episodes = a.refused;
    p.force = a.force.stats();
    p.force_difference = a.force_difference.stats();
    p.reference = a.reference.stats();
    p.closed_loop = a.raw.result();
    if (options_.refine) p.refined = a.refined.result();
    return p;
  }

  // EvaluationOptions::experience, for a planner (tendon friction and maneuvers).
  void learnExperience(const kt_cosserat_sim::LimbModel& limb) {
    ManeuverPlanner* planner = rollout_.planner();
    if (!planner || !planner->options().enabled || limb.tendon_friction == 0.0) return;
    if (!options_.experience.empty()) {
      if (auto problem = planner->learn(options_.experience))
        throw std::runtime_error("the maneuver experience is not of the evaluated limb: " + *problem);
      experience_note_ = std::to_string(options_.experience.size()) + " given solved maneuvers";
    } else if (options_.shipped_experience) {
      experience_note_ = learnShippedExperience(*planner, limb).note;
    }
    experience_ = planner->experience().size();
  }

  // The runtime table's figures over all protocols.
  void setRuntimes() {
    RuntimeAccumulator& t = runtimes_;
    r_.loop_us_mean = t.loop_us_sum / static_cast<double>(t.loop_steps);
    if (options_.refine) {
      ModelEvaluation::RefinementCost& c = r_.refinement.emplace();
      c.redundancy = redundancyName(*options_.refine);
      c.reach_tolerance = options_.refine->reach_tolerance;
      c.solves_mean = t.refine_us.empty() ? NAN : t.solves_sum / static_cast<double>(t.refine_us.size());
      c.refine_us_median = quantile(t.refine_us, 0.5);
      c.refine_us_p99 = quantile(t.refine_us, 0.99);
      c.experience = experience_;
      c.experience_note = experience_note_;
    }
    double sum = 0.0, sq = 0.0;
    for (double us : t.predict_us) sum += us;
    r_.predict_us_mean = sum / static_cast<double>(t.predict_us.size());
    for (double us : t.predict_us) sq += (us - r_.predict_us_mean) * (us - r_.predict_us_mean);
    r_.predict_us_std = std::sqrt(sq / static_cast<double>(t.predict_us.size()));
    r_.predict_us_median = quantile(t.predict_us, 0.5);
  }

  const Dataset& data_;
  const EvaluationOptions& options_;
  const std::vector<TensionMode> protocols_;
  const std::string variant_;
  IkRollout rollout_;
  std::vector<ProtocolAccumulator> acc_;
  RuntimeAccumulator runtimes_;
  int figure_episodes_ = 0;
  std::optional<std::size_t> experience_;
  std::string experience_note_;
  ModelEvaluation r_;
};

}  // namespace

ModelEvaluation evaluateModel(std::unique_ptr<TensionPredictor> predictor, const std::string& model_file,
                              const Dataset& data, const kt_cosserat_sim::cli::ModelFlags& flags,
                              const EvaluationOptions& options) {
  return ModelEvaluator(std::move(predictor), model_file, data, flags, options).run();
}

namespace {

std::string pm(double mean, double std, int decimals) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f ± %.*f", decimals, mean, decimals, std);
  return b;
}

std::string fixed(double value, int decimals) {
  char b[48];
  std::snprintf(b, sizeof b, "%.*f", decimals, value);
  return b;
}

using Results = std::vector<ModelEvaluation>;

// The force cells of a row: per tendon, then the pair differences (N).
std::string forceCells(const ProtocolEvaluation& p) {
  std::string cells;
  for (int i = 0; i < 4; ++i) cells += " | " + pm(p.force.mean(i), p.force.std(i), 2);
  for (int i = 0; i < 2; ++i) cells += " | " + pm(p.force_difference.mean(i), p.force_difference.std(i), 2);
  return cells;
}

// The per-axis cells of a row (mm).
std::string axisCells(const PositionStats& p, int decimals) {
  std::string cells;
  for (int i = 0; i < 3; ++i) cells += " | " + pm(1e3 * p.axes.mean(i), 1e3 * p.axes.std(i), decimals);
  return cells;
}

// The first model evaluated with refinement (all of them are, or none).
const ModelEvaluation* firstRefined(const Results& results) {
  const auto refined =
      std::find_if(results.begin(), results.end(), [](const ModelEvaluation& r) { return r.refinement; });
  return refined == results.end() ? nullptr : &*refined;
}

void writeTitle(std::ostream& o, const Results& results, const std::string& dataset, const std::string& simulator) {
  o << "Evaluation on the test split of " << dataset << "\n\n";
  if (!simulator.empty()) o << simulator << "\n\n";
  if (!results.empty()) {
    const ProtocolEvaluation& t = results.front().tables();
    o << "Tables II-III and Fig. 5: the test episodes of protocol " << kt_cosserat_sim::cli::toString(t.protocol)
      << (t.protocol == TensionMode::kIid ? " (the paper's)" : " (the dataset has no iid test episode)")
      << "; every protocol in the tables after the runtimes.\n\n";
  }
}

void writeTableTwo(std::ostream& o, const Results& results) {
  o << "Table II: tendon force error, MAE ± std (N); the model given the dataset's states.\n\n"
    << "| Model | T1 | T2 | T3 | T4 | T1 - T3 | T2 - T4 | episodes |\n|:--|--:|--:|--:|--:|--:|--:|--:|\n"
    << "| paper: FFNN | 0.81 ± 0.7 | 0.82 ± 0.7 | 0.82 ± 0.7 | 0.81 ± 0.7 | | | |\n"
    << "| paper: KT | 0.55 ± 0.2 | 0.55 ± 0.2 | 0.55 ± 0.2 | 0.55 ± 0.2 | | | |\n";
  for (const ModelEvaluation& r : results)
    o << "| " << r.name << forceCells(r.tables()) << " | " << r.tables().episodes << " |\n";
}

void writeTableThree(std::ostream& o, const Results& results) {
  o << "\nTable III: positioning error, MAE ± std (mm); predicted forces applied by the simulator, closed loop.\n\n"
    << "| Model | x | y | z | mean distance | failed solves |\n|:--|--:|--:|--:|--:|--:|\n"
    << "| paper: FFNN | 6.1 ± 5.1 | 4.8 ± 3.7 | 4.9 ± 4.1 | | |\n"
    << "| paper: KT | 3.5 ± 3.1 | 2.5 ± 2.2 | 2.8 ± 2.5 | | |\n";
  for (const ModelEvaluation& r : results) {
    const PositionStats& p = r.tables().closed_loop.position;
    o << "| " << r.name << axisCells(p, 2) << " | " << fixed(1e3 * p.mean_distance, 2) << " | " << p.failed_solves
      << " |\n";
  }
}

// Table III with refinement and the refinement's cost per goal; `refined`: firstRefined's model.
void writeRefinedTables(std::ostream& o, const Results& results, const ModelEvaluation& refined) {
  o << "\nTable III with refinement: positioning error, MAE ± std (mm); each step's prediction refined on the limb "
       "model (TipRefiner, "
    << refined.refinement->redundancy << "), closed loop; unreachable: goals whose nearest reachable tip is farther "
    << "than the reach tolerance of " << fixed(1e3 * refined.refinement->reach_tolerance, 4)
    << " mm (nearer ones count as reached, at their distance).\n\n"
    << "| Model | x | y | z | mean distance | max distance | unreachable | failed solves |\n"
    << "|:--|--:|--:|--:|--:|--:|--:|--:|\n";
  for (const ModelEvaluation& r : results) {
    if (!r.refinement) continue;
    const LoopEvaluation& f = *r.tables().refined;
    o << "| " << r.name << " + refinement" << axisCells(f.position, 5) << " | "
      << fixed(1e3 * f.position.mean_distance, 5) << " | " << fixed(1e3 * f.position.max_distance, 5) << " | "
      << f.unreachable << " | " << f.position.failed_solves << " |\n";
  }
  o << "\nRefinement per goal (this machine, one thread; all protocols";
  if (refined.refinement->experience)
    o << "; the approach-maneuver planner started from " << *refined.refinement->experience << " solved maneuvers";
  o << ") and the applied tensions (N): mean tension, mean co-contraction min(T1, T3) + min(T2, T4).\n\n"
    << "| Model | median (µs) | p99 (µs) | solves | mean tension: raw | refined | co-contraction: raw | refined |\n"
    << "|:--|--:|--:|--:|--:|--:|--:|--:|\n";
  for (const ModelEvaluation& r : results) {
    if (!r.refinement) continue;
    const ModelEvaluation::RefinementCost& c = *r.refinement;
    const TensionStats &raw = r.tables().closed_loop.tensions, &f = r.tables().refined->tensions;
    char b[256];
    std::snprintf(b, sizeof b, "| %s | %.0f | %.0f | %.1f | %.2f | %.2f | %.2f | %.2f |\n", r.name.c_str(),
                  c.refine_us_median, c.refine_us_p99, c.solves_mean, raw.mean, f.mean, raw.co_contraction,
                  f.co_contraction);
    o << b;
  }
}

void writeRuntimes(std::ostream& o, const Results& results) {
  o << "\nRuntime per prediction, batch 1, this machine (µs; the paper: FFNN 115 ± 6.14, KT 5920 ± 189 on its GPU).\n\n"
    << "| Model | mean ± std | median | closed-loop step (model + simulator) |\n|:--|--:|--:|--:|\n";
  for (const ModelEvaluation& r : results) {
    char b[160];
    std::snprintf(b, sizeof b, "| %s | %.1f ± %.1f | %.1f | %.1f |\n", r.name.c_str(), r.predict_us_mean,
                  r.predict_us_std, r.predict_us_median, r.loop_us_mean);
    o << b;
  }
}

// Calls row(model, protocol, protocol's name) for each model's row of each of its protocols.
template <typename Row>
void eachProtocol(const Results& results, const Row& row) {
  for (const ModelEvaluation& r : results)
    for (const ProtocolEvaluation& p : r.protocols) row(r, p, kt_cosserat_sim::cli::toString(p.protocol));
}

void writeProtocolForces(std::ostream& o, const Results& results) {
  o << "\nForce error per protocol, MAE ± std (N); the model given the dataset's states (teacher forced); skipped: "
       "test episodes with a step the dataset's solver did not solve; refused: test episodes with an input the model "
       "refuses (both in no table).\n\n"
    << "| Model | protocol | episodes | skipped | refused | T1 | T2 | T3 | T4 | T1 - T3 | T2 - T4 |\n"
    << "|:--|:--|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n";
  eachProtocol(results, [&](const ModelEvaluation& r, const ProtocolEvaluation& p, const char* name) {
    o << "| " << r.name << " | " << name << " | " << p.episodes << " | " << p.skipped_episodes << " | "
      << p.refused_episodes << forceCells(p) << " |\n";
  });
}

void writePositionRow(std::ostream& o, const std::string& model, const char* protocol, const LoopEvaluation& l,
                      int decimals, bool refined_loop) {
  const PositionStats& q = l.position;
  o << "| " << model << " | " << protocol << axisCells(q, decimals) << " | " << fixed(1e3 * q.mean_distance, decimals)
    << " | " << fixed(1e3 * q.p95_distance, decimals) << " | " << fixed(1e3 * q.max_distance, decimals);
  if (refined_loop) o << " | " << l.unreachable;
  o << " | " << q.failed_solves << " |\n";
}

void writeProtocolPositions(std::ostream& o, const Results& results, bool refined) {
  o << "\nPositioning error per protocol, MAE ± std, mean, p95 and max distance (mm); closed loop through the "
       "simulator.\n\n"
    << "| Model | protocol | x | y | z | mean distance | p95 distance | max distance | failed solves |\n"
    << "|:--|:--|--:|--:|--:|--:|--:|--:|--:|\n";
  eachProtocol(results, [&](const ModelEvaluation& r, const ProtocolEvaluation& p, const char* name) {
    writePositionRow(o, r.name, name, p.closed_loop, 2, false);
  });
  if (!refined) return;
  o << "\nPositioning error per protocol with refinement (mm); closed loop.\n\n"
    << "| Model | protocol | x | y | z | mean distance | p95 distance | max distance | unreachable | failed solves "
       "|\n"
    << "|:--|:--|--:|--:|--:|--:|--:|--:|--:|--:|\n";
  eachProtocol(results, [&](const ModelEvaluation& r, const ProtocolEvaluation& p, const char* name) {
    if (p.refined) writePositionRow(o, r.name + " + refinement", name, *p.refined, 5, true);
  });
}

void writeProtocolTensions(std::ostream& o, const Results& results) {
  o << "\nTensions per protocol (N): the mean tension and the smoothness, mean and max ΔT = |T(n) - T(n-1)| per step "
       "(pooled over the tendons), of the closed loop's applied tensions, the refined loop's and the dataset's own "
       "tensions of the same goals.\n\n"
    << "| Model | protocol | mean T: loop | refined | dataset | mean ΔT: loop | refined | dataset | max ΔT: loop | "
       "refined | dataset |\n"
    << "|:--|:--|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n";
  eachProtocol(results, [&](const ModelEvaluation& r, const ProtocolEvaluation& p, const char* name) {
    const TensionStats& l = p.closed_loop.tensions;
    const TensionStats* f = p.refined ? &p.refined->tensions : nullptr;
    const TensionStats& d = p.reference;
    const auto refinedCell = [&](double value, int decimals) { return f ? fixed(value, decimals) : std::string("-"); };
    o << "| " << r.name << " | " << name << " | " << fixed(l.mean, 2) << " | " << refinedCell(f ? f->mean : 0, 2)
      << " | " << fixed(d.mean, 2) << " | " << fixed(l.changeMean(), 3) << " | "
      << refinedCell(f ? f->changeMean() : 0, 3) << " | " << fixed(d.changeMean(), 3) << " | "
      << fixed(l.changeMax(), 3) << " | " << refinedCell(f ? f->changeMax() : 0, 3) << " | " << fixed(d.changeMax(), 3)
      << " |\n";
  });
}

}  // namespace

std::string formatEvaluationReport(const std::vector<ModelEvaluation>& results, const std::string& dataset,
                                   const std::string& simulator) {
  std::ostringstream o;
  writeTitle(o, results, dataset, simulator);
  writeTableTwo(o, results);
  writeTableThree(o, results);
  const ModelEvaluation* refined = firstRefined(results);
  if (refined) writeRefinedTables(o, results, *refined);
  writeRuntimes(o, results);
  writeProtocolForces(o, results);
  writeProtocolPositions(o, results, refined != nullptr);
  writeProtocolTensions(o, results);
  return o.str();
}

void writeRolloutCsv(const kt_common::OutputTarget& target, const ModelEvaluation& result) {
  kt_common::writeOutputStream(target, [&](std::ostream& out) {
    out << "episode,step,goal_x,goal_y,goal_z,tip_x,tip_y,tip_z,pred_T1,pred_T2,pred_T3,pred_T4,T1,T2,T3,T4,solved,"
           "protocol\n";
    char line[512];
    for (const ModelEvaluation::Step& s : result.steps) {
      std::snprintf(line, sizeof line,
                    "%d,%d,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%d,%s\n", s.episode,
                    s.step, s.goal.x(), s.goal.y(), s.goal.z(), s.tip.x(), s.tip.y(), s.tip.z(), s.predicted(0),
                    s.predicted(1), s.predicted(2), s.predicted(3), s.applied(0), s.applied(1), s.applied(2),
                    s.applied(3), s.solved ? 1 : 0, kt_cosserat_sim::cli::toString(s.protocol));
      out << line;
    }
  });
}

void writeTipScatterCsv(const kt_common::OutputTarget& target, const ModelEvaluation& result) {
  if (result.figure_desired.size() != result.figure_achieved.size())
    throw std::logic_error("writeTipScatterCsv: as many desired as achieved tips are needed");
  kt_common::writeOutputStream(target, [&](std::ostream& out) {
    out << "goal_x,goal_y,goal_z,tip_x,tip_y,tip_z,error\n";
    char line[256];
    for (std::size_t i = 0; i < result.figure_desired.size(); ++i) {
      const Eigen::Vector3d &goal = result.figure_desired[i], &tip = result.figure_achieved[i];
      std::snprintf(line, sizeof line, "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", goal.x(), goal.y(), goal.z(), tip.x(),
                    tip.y(), tip.z(), (tip - goal).norm());
      out << line;
    }
  });
}

namespace {

// A CSV field, quoted (RFC 4180) when it holds a comma, a quote or a line break.
std::string csvField(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

const char* const kTendon[] = {"T1", "T2", "T3", "T4"};
const char* const kPair[] = {"T1-T3", "T2-T4"};
const char* const kAxis[] = {"x", "y", "z"};

// The summary's rows of one model.
class SummaryRows {
 public:
  SummaryRows(std::ostream& o, const ModelEvaluation& r)
      : o_(o), prefix_(csvField(r.model_file) + "," + csvField(r.variant) + ",") {}

  void row(const std::string& protocol, const char* loop, const std::string& metric, double value,
           const char* unit) const {
    char v[40];
    std::snprintf(v, sizeof v, "%.9g", value);
    o_ << prefix_ << protocol << "," << loop << "," << metric << "," << v << "," << unit << "\n";
  }

  void tensions(const std::string& protocol, const char* loop, const std::string& pre, const TensionStats& t) const {
    row(protocol, loop, pre + "tension_mean", t.mean, "N");
    row(protocol, loop, pre + "co_contraction_mean", t.co_contraction, "N");
    row(protocol, loop, pre + "dT_mean", t.changeMean(), "N");
    row(protocol, loop, pre + "dT_max", t.changeMax(), "N");
    for (int i = 0; i < 4; ++i) {
      row(protocol, loop, pre + "dT_mean_" + kTendon[i], t.change_mean(i), "N");
      row(protocol, loop, pre + "dT_max_" + kTendon[i], t.change_max(i), "N");
    }
    row(protocol, loop, pre + "tension_steps", static_cast<double>(t.count), "1");
  }

  void loop(const std::string& protocol, const char* loop, const LoopEvaluation& l) const {
    const PositionStats& q = l.position;
    for (int i = 0; i < 3; ++i) {
      row(protocol, loop, std::string("position_mae_") + kAxis[i], q.axes.mean(i), "m");
      row(protocol, loop, std::string("position_std_") + kAxis[i], q.axes.std(i), "m");
    }
    row(protocol, loop, "distance_mean", q.mean_distance, "m");
    row(protocol, loop, "distance_p95", q.p95_distance, "m");
    row(protocol, loop, "distance_max", q.max_distance, "m");
    row(protocol, loop, "solved_steps", static_cast<double>(q.axes.count), "1");
    row(protocol, loop, "failed_solves", static_cast<double>(q.failed_solves), "1");
    if (std::string(loop) == "refined") row(protocol, loop, "unreachable", static_cast<double>(l.unreachable), "1");
    tensions(protocol, loop, "", l.tensions);
  }

  void protocol(const ProtocolEvaluation& p) const {
    const std::string protocol = kt_cosserat_sim::cli::toString(p.protocol);
    row(protocol, "teacher_forced", "episodes", p.episodes, "1");
    row(protocol, "teacher_forced", "skipped_episodes", p.skipped_episodes, "1");
    row(protocol, "teacher_forced", "refused_episodes", p.refused_episodes, "1");
    for (int i = 0; i < 4; ++i) {
      row(protocol, "teacher_forced", std::string("force_mae_") + kTendon[i], p.force.mean(i), "N");
      row(protocol, "teacher_forced", std::string("force_std_") + kTendon[i], p.force.std(i), "N");
    }
    for (int i = 0; i < 2; ++i) {
      row(protocol, "teacher_forced", std::string("force_mae_") + kPair[i], p.force_difference.mean(i), "N");
      row(protocol, "teacher_forced", std::string("force_std_") + kPair[i], p.force_difference.std(i), "N");
    }
    tensions(protocol, "teacher_forced", "reference_", p.reference);
    loop(protocol, "closed_loop", p.closed_loop);
    if (p.refined) loop(protocol, "refined", *p.refined);
  }

  void runtimes(const ModelEvaluation& r) const {
    row("all", "teacher_forced", "predict_time_mean", 1e-6 * r.predict_us_mean, "s");
    row("all", "teacher_forced", "predict_time_std", 1e-6 * r.predict_us_std, "s");
    row("all", "teacher_forced", "predict_time_median", 1e-6 * r.predict_us_median, "s");
    row("all", "closed_loop", "step_time_mean", 1e-6 * r.loop_us_mean, "s");
    if (!r.refinement) return;
    row("all", "refined", "refine_time_median", 1e-6 * r.refinement->refine_us_median, "s");
    row("all", "refined", "refine_time_p99", 1e-6 * r.refinement->refine_us_p99, "s");
    row("all", "refined", "refine_solves_mean", r.refinement->solves_mean, "1");
    row("all", "refined", "reach_tolerance", r.refinement->reach_tolerance, "m");
    if (r.refinement->experience)
      row("all", "refined", "experience_maneuvers", static_cast<double>(*r.refinement->experience), "1");
  }

 private:
  std::ostream& o_;
  const std::string prefix_;
};

}  // namespace

std::string formatSummaryCsv(const std::vector<ModelEvaluation>& results) {
  std::ostringstream o;
  o << "model_file,variant,protocol,loop,metric,value,unit\n";
  for (const ModelEvaluation& r : results) {
    const SummaryRows rows(o, r);
    for (const ProtocolEvaluation& p : r.protocols) rows.protocol(p);
    rows.runtimes(r);
  }
  return o.str();
}

}  // namespace kt_inverse
