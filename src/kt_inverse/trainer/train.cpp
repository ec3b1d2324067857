#include "train.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>

#include "figure_script.hpp"
#include "kt_inverse/weights_file.hpp"
#include "tension_loss.hpp"
#include "torch_models.hpp"
#include "training_data.hpp"

namespace kt_inverse {
namespace trainer {
namespace {

uint64_t splitmix64(uint64_t& x) {
  uint64_t z = (x += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// Fisher-Yates with SplitMix64 of (seed, epoch): the same order on every platform and after a resume.
std::vector<int64_t> shuffledOrder(int64_t n, uint64_t seed, int epoch) {
  std::vector<int64_t> order(n);
  for (int64_t i = 0; i < n; ++i) order[i] = i;
  uint64_t state = seed * 0x2545F4914F6CDD1DULL + static_cast<uint64_t>(epoch) + 1;
  for (int64_t i = n - 1; i > 0; --i) {
    const int64_t j = static_cast<int64_t>(splitmix64(state) % static_cast<uint64_t>(i + 1));
    std::swap(order[i], order[j]);
  }
  return order;
}

torch::Tensor tensorOf(const std::vector<float>& v, std::vector<int64_t> sizes) {
  return torch::from_blob(const_cast<float*>(v.data()), sizes, torch::kFloat32).clone();
}

std::string architecture(const TorchModel& m) {
  std::ostringstream o;
  o << "kind=" << static_cast<int>(m.kind);
  for (const auto& n : m.names) {
    o << " " << n << "[";
    for (int64_t s : m.params.at(n).sizes()) o << s << ",";
    o << "]";
  }
  return o.str();
}

double lrAt(const TrainConfig& c, int64_t step, int64_t total) {
  const int64_t warmup = static_cast<int64_t>(std::llround(c.warmup_fraction * static_cast<double>(total)));
  if (step < warmup) return c.lr * static_cast<double>(step + 1) / static_cast<double>(warmup);
  const double progress =
      total > warmup ? static_cast<double>(step - warmup) / static_cast<double>(total - warmup) : 1.0;
  return c.min_lr + 0.5 * (c.lr - c.min_lr) * (1.0 + std::cos(M_PI * std::min(1.0, progress)));
}

// The loss history as CSV, rewritten after every epoch so that an interrupted run keeps it.
void writeHistory(const TrainOptions& opt, const std::string& csv, const std::vector<EpochRecord>& history) {
  std::string text = "epoch,train_loss,test_loss,seconds,lr\n";
  char line[256];
  for (const EpochRecord& r : history) {
    std::snprintf(line, sizeof line, "%d,%.9g,%.9g,%.3f,%.6g\n", r.epoch, r.train_loss, r.test_loss, r.seconds, r.lr);
    text += line;
  }
  kt_common::writeOutputBytes(trainOutput(opt, csv, true), text);
}

// The paper's Fig. 4 from the CSV, by scripts/kt_plot_loss_history (matplotlib) under the same file rules (the
// run's own file: replaced). Throws when it is not drawn, once every other output is written.
void drawHistory(const TrainOptions& opt, const std::string& csv, const std::string& png) {
  const std::string script = figureScriptPath("kt_plot_loss_history");
  if (const auto problem =
          runFigureScript(script, {"--force", "--title", "loss history: " + opt.config.name, csv, png}))
    throw std::runtime_error(png + " not drawn: " + *problem + "; its points are in " + csv +
                             " (the weights and the checkpoint are written)");
}

// The progress lines on stdout (none with --quiet).
struct Progress {
  bool quiet = false;
  void operator()(const std::string& s) const {
    if (!quiet) std::printf("%s\n", s.c_str()), std::fflush(stdout);
  }
};

std::string threadsLine() {
  std::string blas;
  for (const auto& b : loadedBlasLibraries()) blas += (blas.empty() ? "" : ", ") + b;
  const char* wait = std::getenv("OMP_WAIT_POLICY");
  return "kt_train: libtorch threads " + std::to_string(torch::get_num_threads()) + ", OMP_WAIT_POLICY " +
         (wait ? wait : "(unset)") + ", BLAS " + (blas.empty() ? std::string("(none mapped)") : blas);
}

ModelKind modelKind(const TrainConfig& c) {
  if (c.model == "ffnn") return ModelKind::kFfnn;
  return c.model == "stream" ? ModelKind::kGptStream : ModelKind::kGptWindow;
}

// One split's inputs and targets: samples [n, 3] -> [n, 4] (FFNN) or sequences [n, T, 14] -> [n, T, 4] (GPT).
struct Split {
  torch::Tensor x, y;
};
struct Splits {
  Split train, test;
};

Splits buildSplits(const TrainConfig& c, ModelKind kind, const Episodes& episodes, const std::string& data) {
  Splits s;
  if (kind == ModelKind::kFfnn) {
    Samples tr = buildSamples(episodes, 0, c.max_train_episodes), te = buildSamples(episodes, 1);
    if (tr.count == 0 || te.count == 0) throw std::runtime_error(data + ": no train or no test samples");
    s.train = {tensorOf(tr.inputs, {tr.count, 3}), tensorOf(tr.targets, {tr.count, 4})};
    s.test = {tensorOf(te.inputs, {te.count, 3}), tensorOf(te.targets, {te.count, 4})};
    return s;
  }
  int length = c.block_size, stride = c.window_stride;
  if (kind == ModelKind::kGptStream) {
    length = c.seq_len > 0 ? c.seq_len : episodes.steps - 1;
    stride = length;
  }
  Sequences tr = buildSequences(episodes, 0, length, stride, c.max_train_episodes, c.max_train_windows);
  Sequences te = buildSequences(episodes, 1, length, stride);
  if (tr.count == 0 || te.count == 0)
    throw std::runtime_error(data + ": no train or no test sequences of " + std::to_string(length) + " steps");
  s.train = {tensorOf(tr.tokens, {tr.count, length, kTokenSize}),
             tensorOf(tr.targets, {tr.count, length, kOutputSize})};
  s.test = {tensorOf(te.tokens, {te.count, length, kTokenSize}), tensorOf(te.targets, {te.count, length, kOutputSize})};
  return s;
}

// A fresh model (initialised from the torch seed) with the normalisation of the train split.
TorchModel buildModel(const TrainConfig& c, ModelKind kind, const Split& train) {
  GptConfig g;
  g.block_size = c.block_size;
  g.n_layer = c.n_layer;
  g.n_head = c.n_head;
  g.n_embd = c.n_embd;
  FfnnConfig f;
  f.hidden = c.hidden;
  TorchModel model = TorchModel::create(kind, g, f);
  const int in = kind == ModelKind::kFfnn ? 3 : kFeatureSize;
  torch::Tensor feats = train.x.reshape({-1, train.x.size(-1)}).narrow(1, 0, in);
  torch::Tensor outs = train.y.reshape({-1, 4});
  model.input_mean = feats.mean(0);
  model.input_std = feats.std(0, /*unbiased=*/false).clamp_min(1e-8);
  model.output_mean = outs.mean(0);
  model.output_std = outs.std(0, false).clamp_min(1e-8);
  return model;
}

// AdamW with weight decay on the Linear weights only.
std::unique_ptr<torch::optim::AdamW> makeOptimizer(const TrainConfig& c, const TorchModel& model) {
  std::vector<torch::optim::OptimizerParamGroup> groups;
  groups.emplace_back(model.decayParameters(),
                      std::make_unique<torch::optim::AdamWOptions>(
                          torch::optim::AdamWOptions(c.lr).betas({c.beta1, c.beta2}).weight_decay(c.weight_decay)));
  groups.emplace_back(model.noDecayParameters(),
                      std::make_unique<torch::optim::AdamWOptions>(
                          torch::optim::AdamWOptions(c.lr).betas({c.beta1, c.beta2}).weight_decay(0.0)));
  return std::make_unique<torch::optim::AdamW>(std::move(groups), torch::optim::AdamWOptions(c.lr));
}

// The test split's loss, and its plain MSE beside it when the loss is weighted (comparable with other runs).
struct TestLoss {
  double loss = 0.0, mse = 0.0;
};

TestLoss evaluateTest(const TrainConfig& c, const TorchModel& model, const Split& test) {
  torch::NoGradGuard no_grad;
  const bool weighted = weightedLoss(c);
  double sum = 0.0, mse_sum = 0.0;
  // Chunks of about 1600 tokens (64 windows of 25): a chunk of 64 whole-episode sequences made the stream's
  // attention tensors ~80 MB per layer and its test loss cost as much as the epoch's training.
  const int64_t tokens_per_item = test.x.dim() == 3 ? test.x.size(1) : 1;
  const int64_t n = test.x.size(0), chunk = std::max<int64_t>(1, 1600 / tokens_per_item);
  for (int64_t s = 0; s < n; s += chunk) {
    const int64_t len = std::min(chunk, n - s);
    torch::Tensor pred = model.forward(model.normaliseInputs(test.x.narrow(0, s, len)));
    const torch::Tensor target = model.normaliseTargets(test.y.narrow(0, s, len));
    sum += tensionLoss(pred, target, c.loss_pair_weight, c.loss_common_weight).item<double>() * len;
    if (weighted) mse_sum += torch::mse_loss(pred, target).item<double>() * len;
  }
  const double loss = sum / static_cast<double>(n);
  return {loss, weighted ? mse_sum / static_cast<double>(n) : loss};
}

std::string mseNote(const TrainConfig& c, const TestLoss& test) {
  char note[64] = "";
  if (weightedLoss(c)) std::snprintf(note, sizeof note, "  (test mse %.6f)", test.mse);
  return note;
}

// Restores the model, the optimiser and the history from a checkpoint; returns the epoch it was written after.
int readCheckpoint(const std::string& checkpoint, const TrainOptions& opt, const Episodes& episodes, TorchModel& model,
                   torch::optim::AdamW& optimizer, std::vector<EpochRecord>& history) {
  torch::serialize::InputArchive in;
  try {
    in.load_from(checkpoint);
  } catch (const c10::Error& e) {
    throw std::runtime_error("cannot resume: cannot read " + checkpoint + ": " + e.what_without_backtrace());
  }
  c10::IValue arch, ep;
  in.read("architecture", arch);
  if (arch.toStringRef() != architecture(model))
    throw std::runtime_error("cannot resume: " + checkpoint + " holds a different architecture than config " +
                             opt.config.name);
  torch::NoGradGuard no_grad;
  for (const auto& n : model.names) {
    torch::Tensor t;
    in.read("param." + n, t);
    model.params.at(n).copy_(t);
  }
  in.read("norm.input_mean", model.input_mean);
  in.read("norm.input_std", model.input_std);
  in.read("norm.output_mean", model.output_mean);
  in.read("norm.output_std", model.output_std);
  torch::serialize::InputArchive opt_in;
  in.read("optimizer", opt_in);
  optimizer.load(opt_in);
  in.read("epoch", ep);
  c10::IValue limb;  // absent from checkpoints written before the weights file recorded the limb
  if (in.try_read("limb", limb)) {
    const std::string problem = resumeLimbProblem(limb.toStringRef(), opt.data, episodes);
    if (!problem.empty()) throw std::runtime_error(problem);
  }
  torch::Tensor hist;
  in.read("history", hist);
  for (int64_t r = 0; r < hist.size(0); ++r) {
    torch::Tensor row = hist[r].contiguous();
    const double* a = row.data_ptr<double>();
    history.push_back({static_cast<int>(a[0]), a[1], a[2], a[3], a[4]});
  }
  return static_cast<int>(ep.toInt());
}

// The checkpoint: parameters, statistics, optimizer state, epoch, history, the dataset's limb (through a temporary
// file renamed when complete).
void writeCheckpoint(const std::string& checkpoint, const TrainOptions& opt, const Episodes& episodes,
                     const TorchModel& model, torch::optim::AdamW& optimizer, int epoch,
                     const std::vector<EpochRecord>& history) {
  torch::serialize::OutputArchive out;
  out.write("architecture", c10::IValue(architecture(model)));
  for (const auto& n : model.names) out.write("param." + n, model.params.at(n).detach());
  out.write("norm.input_mean", model.input_mean);
  out.write("norm.input_std", model.input_std);
  out.write("norm.output_mean", model.output_mean);
  out.write("norm.output_std", model.output_std);
  torch::serialize::OutputArchive opt_out;
  optimizer.save(opt_out);
  out.write("optimizer", opt_out);
  out.write("epoch", c10::IValue(static_cast<int64_t>(epoch)));
  out.write("limb", c10::IValue(episodes.limb_yaml));
  torch::Tensor hist = torch::empty({static_cast<int64_t>(history.size()), 5}, torch::kFloat64);
  for (size_t k = 0; k < history.size(); ++k) {
    const EpochRecord& h = history[k];
    hist[k] =
        torch::tensor({static_cast<double>(h.epoch), h.train_loss, h.test_loss, h.seconds, h.lr}, torch::kFloat64);
  }
  out.write("history", hist);
  kt_common::writeOutputFile(trainOutput(opt, checkpoint, true),
                             [&](const std::string& temporary) { out.save_to(temporary); });
}

// Epoch 0: the test loss before training.
EpochRecord initialRecord(const TrainConfig& c, const TorchModel& model, const Split& test, const Progress& say) {
  EpochRecord r;
  r.epoch = 0;
  r.train_loss = std::numeric_limits<double>::quiet_NaN();
  const TestLoss t = evaluateTest(c, model, test);
  r.test_loss = t.loss;
  char line[200];
  std::snprintf(line, sizeof line, "epoch %d/%d  test %.6f  (before training)", 0, c.epochs, r.test_loss);
  say(line + mseNote(c, t));
  return r;
}

// One epoch: the batches in this epoch's shuffled order, the learning rate per optimiser step, then the test loss.
EpochRecord trainEpoch(const TrainConfig& c, TorchModel& model, torch::optim::AdamW& optimizer, const Splits& data,
                       int epoch, const Progress& say) {
  const int64_t n_train = data.train.x.size(0);
  const int64_t batches = (n_train + c.batch_size - 1) / c.batch_size;
  const int64_t total_steps = batches * std::max(1, c.epochs);
  const auto t0 = std::chrono::steady_clock::now();
  torch::Tensor order = torch::tensor(shuffledOrder(n_train, c.seed, epoch), torch::kInt64);
  double sum = 0.0, lr = c.lr;
  for (int64_t b = 0; b < batches; ++b) {
    const int64_t s = b * c.batch_size, len = std::min<int64_t>(c.batch_size, n_train - s);
    torch::Tensor idx = order.narrow(0, s, len);
    torch::Tensor x = model.normaliseInputs(data.train.x.index_select(0, idx));
    torch::Tensor y = model.normaliseTargets(data.train.y.index_select(0, idx));
    lr = lrAt(c, (epoch - 1) * batches + b, total_steps);
    for (auto& group : optimizer.param_groups()) static_cast<torch::optim::AdamWOptions&>(group.options()).lr(lr);
    optimizer.zero_grad();
    torch::Tensor batch_loss = tensionLoss(model.forward(x), y, c.loss_pair_weight, c.loss_common_weight);
    batch_loss.backward();
    if (c.grad_clip > 0) torch::nn::utils::clip_grad_norm_(model.parameters(), c.grad_clip);
    optimizer.step();
    sum += batch_loss.item<double>() * len;
  }
  const auto t1 = std::chrono::steady_clock::now();
  EpochRecord r;
  r.epoch = epoch;
  r.train_loss = sum / static_cast<double>(n_train);
  const TestLoss test = evaluateTest(c, model, data.test);
  r.test_loss = test.loss;
  const double train_seconds = std::chrono::duration<double>(t1 - t0).count();
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.lr = lr;
  char line[200];
  std::snprintf(line, sizeof line, "epoch %d/%d  train %.6f  test %.6f  lr %.3g  time %.2f s (training %.2f s)", epoch,
                c.epochs, r.train_loss, r.test_loss, lr, r.seconds, train_seconds);
  say(line + mseNote(c, test));
  return r;
}

std::string sizesLine(const TrainConfig& c, const TorchModel& model, const Splits& data) {
  const int64_t n_train = data.train.x.size(0), batches = (n_train + c.batch_size - 1) / c.batch_size;
  std::ostringstream o;
  o << "model " << c.model << ": " << model.parameterCount() << " parameters; train " << n_train << " x "
    << (c.model == "ffnn" ? std::string("samples") : std::to_string(data.train.x.size(1)) + "-step sequences")
    << ", test " << data.test.x.size(0) << "; " << batches << " batches of " << c.batch_size << " per epoch";
  return o.str();
}

}  // namespace

std::vector<std::string> trainOutputPaths(const TrainOptions& options) {
  return {options.out_dir + "/checkpoint.pt", options.out_dir + "/loss_history.csv",
          options.out_dir + "/loss_history.png", weightsPath(options)};
}

kt_common::OutputTarget trainOutput(const TrainOptions& options, const std::string& path, bool replace) {
  kt_common::OutputTarget target{path, replace, {options.data, options.config_path}, true, trainOutputPaths(options)};
  // The others: `path` itself once (--weights DIR/loss_history.csv leaves that name in twice, and is refused).
  std::vector<std::string>& others = target.other_outputs;
  if (const auto self = std::find(others.begin(), others.end(), path); self != others.end()) others.erase(self);
  return target;
}

std::vector<std::string> loadedBlasLibraries() {
  std::ifstream maps("/proc/self/maps");
  std::set<std::string> found;
  std::string line;
  while (std::getline(maps, line)) {
    const auto slash = line.find('/');
    if (slash == std::string::npos) continue;
    const std::string path = line.substr(slash);
    const std::string base = path.substr(path.rfind('/') + 1);
    if (base.find("blas") != std::string::npos || base.find("lapack") != std::string::npos ||
        base.find("mkl") != std::string::npos)
      found.insert(path);
  }
  return {found.begin(), found.end()};
}

std::vector<EpochRecord> runTraining(const TrainOptions& opt) {
  const TrainConfig& c = opt.config;
  const Progress say{opt.quiet};
  torch::set_num_threads(c.threads);
  torch::manual_seed(c.seed);  // before the model's initialisation
  say(threadsLine());
  say(describe(c));
  const std::string checkpoint = opt.out_dir + "/checkpoint.pt", history_csv = opt.out_dir + "/loss_history.csv";
  const std::string history_png = opt.out_dir + "/loss_history.png", weights_path = weightsPath(opt);

  const Episodes episodes = readEpisodes(opt.data);
  const std::map<std::string, std::string> metadata = trainingMetadata(c, opt.data, episodes);
  const ModelKind kind = modelKind(c);
  const Splits data = buildSplits(c, kind, episodes, opt.data);
  TorchModel model = buildModel(c, kind, data.train);
  const std::unique_ptr<torch::optim::AdamW> optimizer = makeOptimizer(c, model);
  say(sizesLine(c, model, data));

  std::vector<EpochRecord> history;
  int start_epoch = 1;
  if (opt.resume) {
    start_epoch = readCheckpoint(checkpoint, opt, episodes, model, *optimizer, history) + 1;
    say("resumed from " + checkpoint + " after epoch " + std::to_string(start_epoch - 1));
  } else {
    history.push_back(initialRecord(c, model, data.test, say));
    writeHistory(opt, history_csv, history);
  }
  for (int epoch = start_epoch, run_epochs = 0; epoch <= c.epochs; ++epoch, ++run_epochs) {
    if (opt.max_epochs_this_run > 0 && run_epochs >= opt.max_epochs_this_run) break;
    history.push_back(trainEpoch(c, model, *optimizer, data, epoch, say));
    writeCheckpoint(checkpoint, opt, episodes, model, *optimizer, epoch, history);
    writeHistory(opt, history_csv, history);
  }

  WeightsFile weights = model.toWeights();  // toWeights validates against expectedTensors()
  weights.metadata = metadata;
  kt_common::writeOutputBytes(trainOutput(opt, weights_path, true), encodeWeights(weights, weights_path));
  writeHistory(opt, history_csv, history);
  drawHistory(opt, history_csv, history_png);
  say("wrote " + weights_path + ", " + history_csv + ", " + history_png + ", " + checkpoint);
  return history;
}

}  // namespace trainer
}  // namespace kt_inverse
