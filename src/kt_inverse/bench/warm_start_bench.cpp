// kt_warm_start_bench: what the warm start is worth to the refinement. kt_ik's loop (IkRollout, kt_ik's flags: limb,
// friction, maneuvers, redundancy) from rest over each goal file, once per warm start: the guess T0 of every goal
// from a model (a name or file, fed the tips and the commands the loop sent, as kt_ik feeds it), or none (previous:
// the previous command; zeros: 0 N). Each warm start has a rollout of its own (the planner's memory of solved
// maneuvers starts empty and is kept from file to file). Per file and warm start one Markdown row: goals within
// 0.05 mm of the goal on the simulator, reported unreachable, commands per goal, forward solves per goal, IK time per
// goal (the model's prediction + the planner, wall clock; and the thread's CPU time of the whole step, the simulator
// applying the commands included), the mean distance (N) from the guess to the goal's last command, and how many
// goals got the first warm start's last command to the bit. Measured: docs/models_and_evaluation.md ("Warm starts").
//   kt_warm_start_bench --warm-start previous|zeros|MODEL [--warm-start ...] [kt_ik's flags] --goals FILE [...]
#include <sys/stat.h>
#include <time.h>
#include <algorithm>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <iostream>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

#include "ik_cli.hpp"
#include "kt_common/quantile.hpp"

namespace {

using kt_common::quantile;
using kt_inverse::ModelKind;
using kt_inverse::TensionPredictor;

// A guess without a model: the previous command, or zeros. Memoryless, like the FFNN (whose kind it reports).
class FixedGuess : public TensionPredictor {
 public:
  explicit FixedGuess(bool previous) : previous_(previous) {}
  ModelKind kind() const override { return ModelKind::kFfnn; }
  void reset() override {}
  Eigen::Vector4d predict(const Eigen::Vector3d&, const Eigen::Vector4d& T, const Eigen::Vector3d&) override {
    return previous_ ? T : Eigen::Vector4d::Zero();
  }

 private:
  bool previous_;
};

// Adds up the time the wrapped predictor takes (the warm start's own cost).
class TimedPredictor : public TensionPredictor {
 public:
  explicit TimedPredictor(std::unique_ptr<TensionPredictor> inner) : inner_(std::move(inner)) {}
  ModelKind kind() const override { return inner_->kind(); }
  void reset() override { inner_->reset(); }
  Eigen::Vector4d predict(const Eigen::Vector3d& r, const Eigen::Vector4d& T, const Eigen::Vector3d& r_d) override {
    const auto t0 = std::chrono::steady_clock::now();
    const Eigen::Vector4d out = inner_->predict(r, T, r_d);
    last_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    return out;
  }
  double last_us = 0.0;

 private:
  std::unique_ptr<TensionPredictor> inner_;
};

double threadCpuMs() {
  timespec t{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

double mean(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

int usage(const std::string& program, const std::string& problem) {
  std::cerr
      << program << ": " << problem << "\nusage: " << program
      << " --warm-start previous|zeros|MODEL [--warm-start ...] [kt_ik's flags] --goals FILE [--goals FILE ...]\n";
  return 1;
}

std::string stem(const std::string& path) { return path.substr(path.rfind('/') + 1); }

// The lines of each goal file; throws std::runtime_error for a file that is not a regular file or cannot be read, or
// has more than 100000 lines.
std::vector<std::vector<std::string>> readGoalLines(const std::vector<std::string>& goal_files) {
  constexpr std::size_t kMaxLines = 100000;
  std::vector<std::vector<std::string>> goal_lines;
  for (const std::string& file : goal_files) {
    struct stat st {};
    if (::stat(file.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) throw std::runtime_error(file + ": not a regular file");
    std::ifstream in(file);
    if (!in) throw std::runtime_error("cannot read " + file);
    goal_lines.emplace_back();
    for (std::string line; std::getline(in, line);) {
      if (goal_lines.back().size() == kMaxLines)
        throw std::runtime_error(file + ": more than " + std::to_string(kMaxLines) + " lines");
      goal_lines.back().push_back(line);
    }
  }
  return goal_lines;
}

// The predictor of each warm start: "previous", "zeros" or a model file (loaded as kt_ik loads its --model).
std::vector<std::unique_ptr<TensionPredictor>> loadGuesses(const std::vector<std::string>& warm_starts,
                                                           const kt_inverse::cli::IkOptions& options) {
  std::vector<std::unique_ptr<TensionPredictor>> guesses;
  for (const std::string& warm_start : warm_starts) {
    if (warm_start == "previous" || warm_start == "zeros") {
      guesses.push_back(std::make_unique<FixedGuess>(warm_start == "previous"));
    } else {
      kt_inverse::cli::IkOptions with_model = options;
      with_model.model_file = warm_start;
      const auto [path, kind] = kt_inverse::cli::resolveModel(with_model);
      guesses.push_back(kt_inverse::loadPredictor(path, kind));
    }
  }
  return guesses;
}

}  // namespace

int main(int argc, char** argv) {
  namespace cli = kt_inverse::cli;
  const std::string program = argc > 0 ? argv[0] : "kt_warm_start_bench";
  std::vector<std::string> goal_files, warm_starts;
  const cli::IkArgs args = cli::parseIkArgs(
      std::vector<std::string>(argv + (argc > 0 ? 1 : 0), argv + argc), [&](kt_common::cli::ArgParser& parser) {
        parser.option("--goals", [&](const std::string& file) { goal_files.push_back(file); });
        parser.option("--warm-start", [&](const std::string& guess) { warm_starts.push_back(guess); });
      });
  if (!args.error.empty()) return usage(program, args.error);
  if (goal_files.empty() || warm_starts.empty()) return usage(program, "--goals and --warm-start are required");
  if (!args.options.refine || args.options.nearest || !args.options.model_file.empty())
    return usage(program, "the bench measures the refinement; give the models as --warm-start");
  try {
    // Everything read and loaded before the first row: a bad file or model stops the bench at once.
    const std::vector<std::vector<std::string>> goal_lines = readGoalLines(goal_files);
    std::vector<std::unique_ptr<TensionPredictor>> guesses = loadGuesses(warm_starts, args.options);
    std::printf(
        "| file | warm start | goals | within 0.05 mm | unreachable | commands | solves median / mean / p99 "
        "| ms median / mean / p99 | CPU ms median / mean / p99 | guess to answer | as the first |\n"
        "|:--|:--|--:|--:|--:|--:|:--|:--|:--|--:|--:|\n");
    std::vector<std::vector<Eigen::Vector4d>> first;  // the first warm start's last command per goal, per file
    for (std::size_t w = 0; w < warm_starts.size(); ++w) {
      const std::string& warm_start = warm_starts[w];
      auto timed = std::make_unique<TimedPredictor>(std::move(guesses[w]));
      TimedPredictor& timer = *timed;
      kt_inverse::IkRollout rollout = cli::makeIkRollout(std::move(timed), args.options);
      for (std::size_t f = 0; f < goal_files.size(); ++f) {
        rollout.reset();
        std::vector<double> solves, ms, cpu_ms;
        std::vector<Eigen::Vector4d> answers;
        int within = 0, unreachable = 0, commands = 0;
        double guess_error = 0.0;
        for (std::size_t n = 0; n < goal_lines[f].size(); ++n) {
          const cli::GoalLine g = cli::parseGoalLine(goal_lines[f][n]);
          const std::string where = goal_files[f] + ": line " + std::to_string(n + 1) + ": ";
          if (g.kind == cli::GoalLine::Kind::kSkip) continue;
          if (g.kind == cli::GoalLine::Kind::kError) throw std::runtime_error(where + g.problem);
          const double cpu0 = threadCpuMs();
          const kt_inverse::RolloutStep s = rollout.step(g.goal);
          cpu_ms.push_back(threadCpuMs() - cpu0);
          if (!s.solved || !s.refined) throw std::runtime_error(where + s.problem);
          within += (s.tip - g.goal).norm() <= 5e-5;
          unreachable += !s.refined->reachable;
          commands += s.refined->commands();
          solves.push_back(s.refined->solves);
          ms.push_back(1e-3 * (s.refine_us + timer.last_us));
          // The guess, clamped as the loop clamps it, against the goal's last command (N).
          const double max_tension = args.options.model.model().max_tension;
          guess_error += (kt_inverse::clampTensions(s.predicted, max_tension) - s.tensions).norm();
          answers.push_back(s.tensions);
        }
        if (first.size() <= f) first.push_back(answers);
        int same = 0;
        for (std::size_t k = 0; k < answers.size() && k < first[f].size(); ++k) same += answers[k] == first[f][k];
        const double goals = static_cast<double>(std::max<std::size_t>(1, answers.size()));
        std::printf(
            "| %s | %s | %zu | %.1f %% | %d | %.2f | %.0f / %.0f / %.0f | %.1f / %.1f / %.0f | "
            "%.1f / %.1f / %.0f | %.2f N | %d |\n",
            stem(goal_files[f]).c_str(), stem(warm_start).c_str(), answers.size(), 100.0 * within / goals, unreachable,
            commands / goals, quantile(solves, 0.5), mean(solves), quantile(solves, 0.99), quantile(ms, 0.5), mean(ms),
            quantile(ms, 0.99), quantile(cpu_ms, 0.5), mean(cpu_ms), quantile(cpu_ms, 0.99), guess_error / goals, same);
        std::fflush(stdout);
      }
    }
  } catch (const std::exception& e) {
    std::cerr << program << ": " << e.what() << '\n';
    return 1;
  }
  return 0;
}
