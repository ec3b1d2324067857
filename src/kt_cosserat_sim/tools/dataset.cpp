#include "dataset.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <limits>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace kt_cosserat_sim {
namespace cli {

const char* toString(TensionMode mode) {
  switch (mode) {
    case TensionMode::kUniform: return "uniform";
    case TensionMode::kWalk: return "walk";
  }
  return "unknown";
}

std::optional<std::string> validate(const DatasetConfig& config) {
  if (config.episodes < 1) return "episodes must be at least 1";
  if (config.steps < 1) return "steps must be at least 1";
  if (static_cast<std::size_t>(config.episodes) * static_cast<std::size_t>(config.steps) > kMaxDatasetSteps) {
    return "episodes x steps = " + std::to_string(config.episodes) + " x " + std::to_string(config.steps) +
           " is above the limit of " + std::to_string(kMaxDatasetSteps) + " steps";
  }
  if (config.threads < 1 || config.threads > kMaxThreads) {
    return "threads must be in [1, " + std::to_string(kMaxThreads) + "]";
  }
  const double max_tension = config.model.model().max_tension;
  if (config.mode == TensionMode::kWalk &&
      !(std::isfinite(config.walk_step) && config.walk_step > 0.0 && config.walk_step <= max_tension)) {
    std::ostringstream out;
    out << "the walk step " << config.walk_step << " N must be positive and at most the maximum tension ("
        << max_tension << " N)";
    return out.str();
  }
  if (!(config.test_fraction >= 0.0 && config.test_fraction <= 1.0)) return "the test fraction must be in [0, 1]";
  return config.model.validate();
}

std::optional<std::string> validateValues(const Dataset& dataset, double max_tension) {
  const std::size_t steps =
      static_cast<std::size_t>(std::max(0, dataset.episodes)) * static_cast<std::size_t>(std::max(0, dataset.steps));
  if (dataset.tensions.size() != 4 * steps || dataset.tip_position.size() != 3 * steps ||
      dataset.converged.size() != steps || dataset.split.size() != static_cast<std::size_t>(dataset.episodes)) {
    return std::string("the arrays do not match episodes x steps");
  }
  for (int e = 0; e < dataset.episodes; ++e) {
    const auto where = [&](int s) { return "episode " + std::to_string(e) + " step " + std::to_string(s) + ": "; };
    if (dataset.split[static_cast<std::size_t>(e)] > 1) return "episode " + std::to_string(e) + ": split is not 0 or 1";
    for (int s = 0; s < dataset.steps; ++s) {
      if (auto problem = validateTensions(dataset.tension(e, s), max_tension)) return where(s) + *problem;
      if (dataset.converged[dataset.stepIndex(e, s)] && !dataset.tip(e, s).allFinite()) {
        return where(s) + "the tip of a converged step is not finite";
      }
    }
  }
  return std::nullopt;
}

std::uint64_t splitMix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

EpisodeRandom::EpisodeRandom(std::uint64_t seed, std::uint64_t stream)
    : engine_(splitMix64(splitMix64(seed) ^ splitMix64(stream + 0x632BE59BD9B4E019ull))) {}

double EpisodeRandom::uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

double EpisodeRandom::gaussian() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double u1 = 1.0 - uniform();  // (0, 1]
  const double u2 = uniform();
  const double radius = std::sqrt(-2.0 * std::log(u1));
  const double angle = 2.0 * 3.14159265358979323846 * u2;
  spare_ = radius * std::sin(angle);
  has_spare_ = true;
  return radius * std::cos(angle);
}

double reflectInto(double x, double hi) {
  if (!(hi > 0.0)) return 0.0;
  const double period = 2.0 * hi;
  double y = std::fmod(x, period);
  if (y < 0.0) y += period;
  return y > hi ? period - y : y;
}

std::vector<Tensions> episodeTensions(const DatasetConfig& config, int episode) {
  const double hi = config.model.model().max_tension;
  std::vector<Tensions> tensions(static_cast<std::size_t>(config.steps), Tensions::Zero());
  EpisodeRandom random(config.seed, static_cast<std::uint64_t>(episode));
  for (std::size_t s = 1; s < tensions.size(); ++s) {
    for (int i = 0; i < kTendonCount; ++i) {
      if (config.mode == TensionMode::kUniform) {
        tensions[s](i) = std::min(hi, random.uniform() * hi);
      } else {
        tensions[s](i) = reflectInto(tensions[s - 1](i) + config.walk_step * random.gaussian(), hi);
      }
    }
  }
  return tensions;
}

std::vector<std::uint8_t> assignSplit(int episodes, double test_fraction, std::uint64_t seed) {
  std::vector<int> order(static_cast<std::size_t>(episodes));
  for (int e = 0; e < episodes; ++e) order[static_cast<std::size_t>(e)] = e;
  // A stream no episode uses.
  EpisodeRandom random(seed, std::numeric_limits<std::uint64_t>::max());
  for (std::size_t i = order.size(); i > 1; --i) {
    const std::size_t j = static_cast<std::size_t>(random.next() % i);  // bias negligible for 2^64 >> i
    std::swap(order[i - 1], order[j]);
  }
  const auto test = static_cast<std::size_t>(std::llround(test_fraction * episodes));
  std::vector<std::uint8_t> split(order.size(), 0);
  for (std::size_t i = 0; i < test; ++i) split[static_cast<std::size_t>(order[i])] = 1;
  return split;
}

void solveEpisode(ForwardSolver& solver, const DatasetConfig& config, int episode, Dataset& dataset,
                  std::vector<StepFailure>& failures) {
  solver.resetWarmStart();
  const std::vector<Tensions> tensions = episodeTensions(config, episode);
  for (int s = 0; s < config.steps; ++s) {
    const Tensions& T = tensions[static_cast<std::size_t>(s)];
    const RodSolution solution = solver.solve(T);
    const std::size_t k = dataset.stepIndex(episode, s);
    Tensions::Map(&dataset.tensions[4 * k]) = T;
    Eigen::Vector3d::Map(&dataset.tip_position[3 * k]) =
        solution.p.empty() ? Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN())
                           : solution.tipPosition();
    dataset.converged[k] = solution.converged ? 1 : 0;
    dataset.iterations[k] = solution.iterations;
    dataset.residual[k] = solution.residual;
    if (!solution.converged) {
      failures.push_back({episode, s, T, solution.message.empty() ? toString(solution.status) : solution.message});
    }
  }
}

Dataset generateDataset(const DatasetConfig& config, const ProgressCallback& progress) {
  if (auto problem = validate(config)) throw std::invalid_argument(*problem);
  const LimbModel model = config.model.model();
  const SolverOptions options = config.model.solverOptions();
  const SolverKind kind = config.model.solverKind();

  Dataset dataset;
  dataset.episodes = config.episodes;
  dataset.steps = config.steps;
  const std::size_t steps = static_cast<std::size_t>(config.episodes) * static_cast<std::size_t>(config.steps);
  dataset.tensions.assign(4 * steps, 0.0);
  dataset.tip_position.assign(3 * steps, 0.0);
  dataset.converged.assign(steps, 0);
  dataset.iterations.assign(steps, 0);
  dataset.residual.assign(steps, 0.0);
  dataset.split = assignSplit(config.episodes, config.test_fraction, config.seed);
  {
    auto solver = makeForwardSolver(model, options, kind);
    const RodSolution rest = solver->solve(Tensions::Zero());
    dataset.rest_tip = rest.p.empty() ? Eigen::Vector3d(model.geometry.length, 0.0, 0.0) : rest.tipPosition();
  }

  const int threads = std::min(config.threads, config.episodes);
  std::atomic<int> next_episode{0};
  std::atomic<int> done{0};
  std::mutex mutex;
  std::condition_variable finished;
  int running = threads;
  std::exception_ptr error;
  std::vector<std::vector<StepFailure>> failures(static_cast<std::size_t>(threads));

  auto work = [&](int worker) {
    try {
      auto solver = makeForwardSolver(model, options, kind);
      for (int e; (e = next_episode.fetch_add(1)) < config.episodes;) {
        solveEpisode(*solver, config, e, dataset, failures[static_cast<std::size_t>(worker)]);
        done.fetch_add(1);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!error) error = std::current_exception();
      next_episode.store(config.episodes);  // stop the others
    }
    std::lock_guard<std::mutex> lock(mutex);
    --running;
    finished.notify_all();
  };

  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(threads));
  for (int t = 0; t < threads; ++t) pool.emplace_back(work, t);
  {
    std::unique_lock<std::mutex> lock(mutex);
    const auto interval = std::chrono::duration<double>(std::max(0.01, config.progress_interval));
    while (running > 0) {
      finished.wait_for(lock, interval, [&] { return running == 0; });
      if (running > 0 && progress) {
        lock.unlock();
        progress(done.load(), config.episodes, elapsed());
        lock.lock();
      }
    }
  }
  for (std::thread& thread : pool) thread.join();
  if (error) std::rethrow_exception(error);
  if (progress) progress(done.load(), config.episodes, elapsed());

  for (auto& list : failures) {
    dataset.failure_count += list.size();
    dataset.failures.insert(dataset.failures.end(), std::make_move_iterator(list.begin()),
                            std::make_move_iterator(list.end()));
  }
  std::sort(dataset.failures.begin(), dataset.failures.end(), [](const StepFailure& a, const StepFailure& b) {
    return a.episode != b.episode ? a.episode < b.episode : a.step < b.step;
  });
  if (dataset.failures.size() > Dataset::kMaxRecordedFailures) dataset.failures.resize(Dataset::kMaxRecordedFailures);
  return dataset;
}

}  // namespace cli
}  // namespace kt_cosserat_sim
