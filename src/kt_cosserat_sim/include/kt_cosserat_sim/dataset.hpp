// Generation of the forward-kinematics dataset of the paper (section III-B): episodes of steps, each episode starting
// at rest, tendon tensions set per step by the episode's protocol, the tip recorded per step. Deterministic for a seed
// whatever the number of threads: every episode has its own random streams (derived from the seed and the episode
// index) and is solved from rest by one solver in order.
#pragma once

#include "kt_cosserat_sim/model_flags.hpp"

#include "kt_cosserat_sim/forward_solver.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace kt_cosserat_sim {
namespace cli {

// The tension protocol of a run. The first four are also the per-episode codes of the file's /mode (kIid = 0 ...
// kReversal = 3); kMixture only selects one of them per episode.
enum class TensionMode : std::uint8_t {
  kIid = 0,   // every tension of every step independently uniform in [0, max_tension] (the paper's protocol)
  kWalk = 1,  // bounded random walk: Gaussian increments of a per-episode scale, reflected into [0, max_tension]
  kPointToPoint = 2,  // set-points joined by minimum-jerk ramps, each held for a dwell
  kReversal = 3,      // cycles from rest: tendons ramped linearly up then back down, or an antagonistic pair swapped
  kMixture = 4,       // each episode one of the four above, drawn with kMixtureShare each
};
constexpr int kEpisodeModeCount = 4;                  // the codes an episode can carry (kIid..kReversal)
constexpr double kMixtureShare = 0.25;                // of each episode mode in kMixture
constexpr double kReversalPairSwapShare = 1.0 / 3.0;  // reversal cycles that swap an antagonistic pair

// "iid", "walk", "point_to_point", "reversal", "mixture".
const char* toString(TensionMode mode);
// The mode named `text` (the names above; "uniform", today's name of the paper's protocol, is iid).
std::optional<TensionMode> parseTensionMode(const std::string& text);
// "0 iid, 1 walk, 2 point_to_point, 3 reversal": the root attribute mode_codes of the file.
std::string modeCodes();

// Shapes of the trajectory protocols (steps are solver steps, tensions N).
struct TrajectoryShape {
  // walk: an episode's increment standard deviation sigma is log-uniform in [walk_step_min, walk_step_max] (equal:
  // every episode that sigma, the former `--step SIGMA` walk exactly).
  double walk_step_min = 0.1;
  double walk_step_max = 1.0;
  // point_to_point: a ramp lasts a uniform integer number of steps in [ramp_steps_min, ramp_steps_max], then the
  // set-point is held for one in [dwell_steps_min, dwell_steps_max]. reversal: each half of a cycle (up, down, swap)
  // lasts a number of steps in the ramp range, its peak is uniform in [reversal_peak_min, 1] x max_tension.
  int ramp_steps_min = 5;
  int ramp_steps_max = 30;
  int dwell_steps_min = 1;
  int dwell_steps_max = 20;
  double reversal_peak_min = 0.2;
};

struct DatasetConfig {
  int episodes = 1000;
  int steps = 200;  // per episode, the rest state (all tensions 0) included as step 0
  std::uint64_t seed = 1;
  TensionMode mode = TensionMode::kIid;
  TrajectoryShape shape;
  int threads = 2;
  double test_fraction = 0.2;      // share of the episodes in the test split
  ModelFlags model;                // tensions are drawn in [0, model.max_tension]
  double progress_interval = 0.5;  // s between progress reports
};

// Limits of a configuration. A run peaks at about 200 bytes per step (the arrays, libhdf5's in-memory file and its
// image while the file is written; measured: 97 MB of RSS for 100 x 4000 steps, 35 MB for 100 x 1000), so
// kMaxDatasetSteps bounds a run to about 2 GB.
constexpr std::size_t kMaxDatasetSteps = 10'000'000;
constexpr int kMaxThreads = 256;
constexpr int kMaxShapeSteps = 100000;

// The first problem of the configuration: counts and limits above; in walk and mixture runs the walk steps,
// 0 < min <= max <= max_tension (a larger increment only scrambles the reflection; 1e308 made every tension NaN); ramp
// and dwell ranges 1 <= min <= max <= kMaxShapeSteps; a reversal peak in (0, 1]; the model flags.
std::optional<std::string> validate(const DatasetConfig& config);

// One step that the solver did not solve (converged = false).
struct StepFailure {
  int episode = 0;
  int step = 0;
  Tensions tensions = Tensions::Zero();
  std::string message;
};

// Row-major arrays, episode-major: element (e, s, k) of tensions is tensions[(e * steps + s) * 4 + k].
struct Dataset {
  int episodes = 0;
  int steps = 0;
  std::vector<double> tensions;          // [episodes, steps, 4], N
  std::vector<double> tip_position;      // [episodes, steps, 3], m, limb_base; NaN where the solver gave no shape
  std::vector<std::uint8_t> converged;   // [episodes, steps], 1 converged, 0 not
  std::vector<std::int32_t> iterations;  // [episodes, steps]
  std::vector<double> residual;          // [episodes, steps], N m
  std::vector<std::uint8_t> split;       // [episodes], 0 train, 1 test
  std::vector<std::uint8_t> mode;        // [episodes], TensionMode code 0..3 of the episode's protocol
  Eigen::Vector3d rest_tip = Eigen::Vector3d::Zero();  // tip at zero tensions, m
  std::string limb_yaml;  // the limb file (toLimbYaml) the data were made with; empty in files before format 2
  std::vector<StepFailure> failures;  // ordered by episode and step; at most kMaxRecordedFailures
  std::size_t failure_count = 0;      // all non-converged steps

  static constexpr std::size_t kMaxRecordedFailures = 1000;

  std::size_t stepIndex(int episode, int step) const {
    return static_cast<std::size_t>(episode) * static_cast<std::size_t>(steps) + static_cast<std::size_t>(step);
  }
  Eigen::Vector3d tip(int episode, int step) const {
    return Eigen::Vector3d::Map(&tip_position[3 * stepIndex(episode, step)]);
  }
  Tensions tension(int episode, int step) const { return Tensions::Map(&tensions[4 * stepIndex(episode, step)]); }
};

// The first implausible value of a dataset read from a file (which anyone may have written): a tension that
// validateTensions rejects for `max_tension` (non-finite, negative, 1e300 N), a non-finite tip of a converged step,
// a split other than 0 or 1, a mode above 3, arrays of the wrong size. Nothing when the data are usable.
std::optional<std::string> validateValues(const Dataset& dataset, double max_tension);

// The random stream of one episode: std::mt19937_64 (its output is fixed by the C++ standard) seeded from
// (seed, episode) with SplitMix64, with uniform and Gaussian variates computed here rather than by the
// implementation-defined <random> distributions, so that a seed gives the same data on every platform.
class EpisodeRandom {
 public:
  EpisodeRandom(std::uint64_t seed, std::uint64_t stream);
  double uniform();   // [0, 1)
  double gaussian();  // standard normal, Box-Muller
  std::uint64_t next() { return engine_(); }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

std::uint64_t splitMix64(std::uint64_t x);
// x folded into [0, hi] by reflection at 0 and hi.
double reflectInto(double x, double hi);

// The random streams of an episode: stream (k << 32) + episode of the seed, k = 0 the tensions (the only one the
// paper's protocol uses, as before the trajectory modes), 1 the walk's scale, 2 the mixture's choice of mode. Apart,
// so that a mixture's episode is the same as that episode of a run of its mode, and a walk of one fixed scale is the
// walk of formerly.
enum class EpisodeStream : std::uint64_t { kTensions = 0, kWalkScale = 1, kMixtureChoice = 2 };
EpisodeRandom episodeRandom(std::uint64_t seed, int episode, EpisodeStream stream);

// The protocol of one episode (config.mode, or for kMixture the one its stream draws): never kMixture.
TensionMode episodeMode(const DatasetConfig& config, int episode);

// The walk's increment standard deviation of one episode, N.
double walkStep(const DatasetConfig& config, int episode);

// The tensions of every step of one episode; step 0 is the rest state (all zero).
std::vector<Tensions> episodeTensions(const DatasetConfig& config, int episode);

// The minimum-jerk profile s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 (Flash & Hogan 1985) for tau in [0, 1]: s(0) = 0,
// s(1) = 1, zero velocity and acceleration at both ends, monotone.
double minimumJerk(double tau);

// Train/test assignment of each episode (0 train, 1 test): round(test_fraction * episodes) episodes chosen by a
// Fisher-Yates shuffle seeded with `seed` are in the test split.
std::vector<std::uint8_t> assignSplit(int episodes, double test_fraction, std::uint64_t seed);

// Solves episode `episode` into `dataset` (whose arrays must be sized), starting from rest.
void solveEpisode(ForwardSolver& solver, const DatasetConfig& config, int episode, Dataset& dataset,
                  std::vector<StepFailure>& failures);

// done episodes, total episodes, seconds since the start; called from the calling thread every
// config.progress_interval seconds and once at the end.
using ProgressCallback = std::function<void(int done, int total, double elapsed)>;

// Generates the whole set on config.threads threads, each with its own solver. Throws std::invalid_argument for
// an invalid configuration.
Dataset generateDataset(const DatasetConfig& config, const ProgressCallback& progress = {});

}  // namespace cli
}  // namespace kt_cosserat_sim
