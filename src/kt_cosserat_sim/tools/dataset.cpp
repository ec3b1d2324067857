#include "kt_cosserat_sim/dataset.hpp"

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
    case TensionMode::kIid: return "iid";
    case TensionMode::kWalk: return "walk";
    case TensionMode::kPointToPoint: return "point_to_point";
    case TensionMode::kReversal: return "reversal";
    case TensionMode::kMixture: return "mixture";
  }
  return "unknown";
}

std::optional<TensionMode> parseTensionMode(const std::string& text) {
  if (text == "uniform") return TensionMode::kIid;
  for (TensionMode mode : {TensionMode::kIid, TensionMode::kWalk, TensionMode::kPointToPoint, TensionMode::kReversal,
                           TensionMode::kMixture}) {
    if (text == toString(mode)) return mode;
  }
  return std::nullopt;
}

std::string modeCodes() {
  std::string codes;
  for (int code = 0; code < kEpisodeModeCount; ++code) {
    codes += (code > 0 ? ", " : "") + std::to_string(code) + " " + toString(static_cast<TensionMode>(code));
  }
  return codes;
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
  const TrajectoryShape& shape = config.shape;
  // Only where walks are drawn: the default range is not to refuse an iid run with --max-tension below 1 N.
  const bool walks = config.mode == TensionMode::kWalk || config.mode == TensionMode::kMixture;
  if (walks &&
      !(std::isfinite(shape.walk_step_min) && std::isfinite(shape.walk_step_max) && shape.walk_step_min > 0.0 &&
        shape.walk_step_min <= shape.walk_step_max && shape.walk_step_max <= max_tension)) {
    std::ostringstream out;
    out << "the walk steps [" << shape.walk_step_min << ", " << shape.walk_step_max
        << "] N must be positive, in order and at most the maximum tension (" << max_tension << " N)";
    return out.str();
  }
  const auto range = [](const char* name, int lo, int hi) -> std::optional<std::string> {
    if (lo >= 1 && lo <= hi && hi <= kMaxShapeSteps) return std::nullopt;
    return std::string("the ") + name + " [" + std::to_string(lo) + ", " + std::to_string(hi) +
           "] must be in order within [1, " + std::to_string(kMaxShapeSteps) + "]";
  };
  if (auto problem = range("ramp steps", shape.ramp_steps_min, shape.ramp_steps_max)) return problem;
  if (auto problem = range("dwell steps", shape.dwell_steps_min, shape.dwell_steps_max)) return problem;
  if (!(shape.reversal_peak_min > 0.0 && shape.reversal_peak_min <= 1.0)) {
    return "the smallest reversal peak must be in (0, 1] of the maximum tension";
  }
  if (!(config.test_fraction >= 0.0 && config.test_fraction <= 1.0)) return "the test fraction must be in [0, 1]";
  return config.model.validate();
}

std::optional<std::string> validateValues(const Dataset& dataset, double max_tension) {
  const std::size_t steps =
      static_cast<std::size_t>(std::max(0, dataset.episodes)) * static_cast<std::size_t>(std::max(0, dataset.steps));
  if (dataset.tensions.size() != 4 * steps || dataset.tip_position.size() != 3 * steps ||
      dataset.converged.size() != steps || dataset.split.size() != static_cast<std::size_t>(dataset.episodes) ||
      dataset.mode.size() != static_cast<std::size_t>(dataset.episodes)) {
    return std::string("the arrays do not match episodes x steps");
  }
  for (int e = 0; e < dataset.episodes; ++e) {
    const auto where = [&](int s) { return "episode " + std::to_string(e) + " step " + std::to_string(s) + ": "; };
    if (dataset.split[static_cast<std::size_t>(e)] > 1) return "episode " + std::to_string(e) + ": split is not 0 or 1";
    if (dataset.mode[static_cast<std::size_t>(e)] >= kEpisodeModeCount) {
      return "episode " + std::to_string(e) + ": mode " + std::to_string(dataset.mode[static_cast<std::size_t>(e)]) +
             " is not one of " + modeCodes();
    }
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

EpisodeRandom episodeRandom(std::uint64_t seed, int episode, EpisodeStream stream) {
  return EpisodeRandom(seed, (static_cast<std::uint64_t>(stream) << 32) + static_cast<std::uint64_t>(episode));
}

TensionMode episodeMode(const DatasetConfig& config, int episode) {
  if (config.mode != TensionMode::kMixture) return config.mode;
  const double u = episodeRandom(config.seed, episode, EpisodeStream::kMixtureChoice).uniform();
  return static_cast<TensionMode>(std::min(kEpisodeModeCount - 1, static_cast<int>(u / kMixtureShare)));
}

double walkStep(const DatasetConfig& config, int episode) {
  // Log-uniform: as many episodes between 0.1 and 0.3 N as between 0.3 and 0.9 N, so that slow and fast walks are
  // equally represented; for equal ends pow(1, u) = 1 gives the end itself.
  const double u = episodeRandom(config.seed, episode, EpisodeStream::kWalkScale).uniform();
  const TrajectoryShape& shape = config.shape;
  return shape.walk_step_min * std::pow(shape.walk_step_max / shape.walk_step_min, u);
}

double minimumJerk(double tau) { return tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau)); }

namespace {

// Uniform integer in [lo, hi] (uniform() < 1, so never above hi).
int uniformInt(EpisodeRandom& random, int lo, int hi) {
  return lo + static_cast<int>(random.uniform() * static_cast<double>(hi - lo + 1));
}

// Tensions (1 - a) from + a to at steps s, s + 1, ... for a = profile(k / steps), k = 1..steps, cut at the episode's
// end; returns the next step. Written as (1 - a) from + a to, not from + a (to - from), so that a = 1 gives `to`
// exactly (a dwell then repeats the same bits).
template <typename Profile>
std::size_t ramp(std::vector<Tensions>& tensions, std::size_t s, const Tensions& from, const Tensions& to, int steps,
                 Profile profile) {
  for (int k = 1; k <= steps && s < tensions.size(); ++k, ++s) {
    const double a = profile(static_cast<double>(k) / static_cast<double>(steps));
    tensions[s] = (1.0 - a) * from + a * to;
  }
  return s;
}

double linear(double tau) { return tau; }

void pointToPoint(const DatasetConfig& config, double hi, EpisodeRandom& random, std::vector<Tensions>& tensions) {
  const TrajectoryShape& shape = config.shape;
  for (std::size_t s = 1; s < tensions.size();) {
    const Tensions from = tensions[s - 1];
    Tensions to;
    for (int i = 0; i < kTendonCount; ++i) to(i) = std::min(hi, random.uniform() * hi);
    const int ramp_steps = uniformInt(random, shape.ramp_steps_min, shape.ramp_steps_max);
    const int dwell_steps = uniformInt(random, shape.dwell_steps_min, shape.dwell_steps_max);
    s = ramp(tensions, s, from, to, ramp_steps, minimumJerk);
    for (int k = 0; k < dwell_steps && s < tensions.size(); ++k, ++s) tensions[s] = to;
  }
}

// Cycles from rest and back to rest (all zero), the tensions of a tendon rising and then falling linearly, so that
// every tendon that moves is pulled and then released: either a drawn non-empty subset of the tendons up to their
// peaks and back down together, or an antagonistic pair swapped (tendon i up; i down while i + 2 goes up; i + 2 down).
void reversal(const DatasetConfig& config, double hi, EpisodeRandom& random, std::vector<Tensions>& tensions) {
  const TrajectoryShape& shape = config.shape;
  const Tensions rest = Tensions::Zero();
  for (std::size_t s = 1; s < tensions.size();) {
    const int steps = uniformInt(random, shape.ramp_steps_min, shape.ramp_steps_max);
    Tensions peak;
    for (int i = 0; i < kTendonCount; ++i) {
      peak(i) = hi * (shape.reversal_peak_min + (1.0 - shape.reversal_peak_min) * random.uniform());
    }
    if (random.uniform() < kReversalPairSwapShare) {
      const int first = uniformInt(random, 0, kTendonCount - 1);
      const int second = (first + 2) % kTendonCount;  // tendons 1-3 and 2-4 face each other (tendon_angle)
      Tensions up = rest, swapped = rest;
      up(first) = peak(first);
      swapped(second) = peak(second);
      s = ramp(tensions, s, rest, up, steps, linear);
      s = ramp(tensions, s, up, swapped, steps, linear);
      s = ramp(tensions, s, swapped, rest, steps, linear);
    } else {
      const int subset = uniformInt(random, 1, (1 << kTendonCount) - 1);
      Tensions top = rest;
      for (int i = 0; i < kTendonCount; ++i) top(i) = (subset >> i) & 1 ? peak(i) : 0.0;
      s = ramp(tensions, s, rest, top, steps, linear);
      s = ramp(tensions, s, top, rest, steps, linear);
    }
  }
}

}  // namespace

std::vector<Tensions> episodeTensions(const DatasetConfig& config, int episode) {
  const double hi = config.model.model().max_tension;
  std::vector<Tensions> tensions(static_cast<std::size_t>(config.steps), Tensions::Zero());
  EpisodeRandom random = episodeRandom(config.seed, episode, EpisodeStream::kTensions);
  switch (episodeMode(config, episode)) {
    case TensionMode::kIid:
      for (std::size_t s = 1; s < tensions.size(); ++s) {
        for (int i = 0; i < kTendonCount; ++i) tensions[s](i) = std::min(hi, random.uniform() * hi);
      }
      break;
    case TensionMode::kWalk: {
      const double sigma = walkStep(config, episode);
      for (std::size_t s = 1; s < tensions.size(); ++s) {
        for (int i = 0; i < kTendonCount; ++i) {
          tensions[s](i) = reflectInto(tensions[s - 1](i) + sigma * random.gaussian(), hi);
        }
      }
      break;
    }
    case TensionMode::kPointToPoint: pointToPoint(config, hi, random, tensions); break;
    case TensionMode::kReversal: reversal(config, hi, random, tensions); break;
    case TensionMode::kMixture: break;  // episodeMode never returns it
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
  // With tendon friction the solver keeps each tendon's friction state (sliding direction and tension profile) from
  // its previous episode; the rest step that opens every episode makes it irrelevant (a tendon released to zero
  // tension keeps a zero profile, and from there a tension that rises is pulled by the plain capstan law), so the
  // data do not depend on which thread solved what.
  solver.resetWarmStart();
  const std::vector<Tensions> tensions = episodeTensions(config, episode);
  dataset.mode[static_cast<std::size_t>(episode)] = static_cast<std::uint8_t>(episodeMode(config, episode));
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
  dataset.mode.assign(static_cast<std::size_t>(config.episodes), 0);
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
